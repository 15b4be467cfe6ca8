/*---------------------------------------------------------------------------*\
    slumplab: slumpCfdDemFoam
\*---------------------------------------------------------------------------*/

#include "cfdDemCoupling.H"
#include "IOmanip.H"
#include "fvc.H"

#include <chrono>

namespace
{

double wallNow()
{
    using namespace std::chrono;
    return duration<double>(steady_clock::now().time_since_epoch()).count();
}

} // End anonymous namespace


// * * * * * * * * * * * * * * * * Constructors  * * * * * * * * * * * * * * //

Foam::cfdDemCoupling::cfdDemCoupling
(
    const fvMesh& mesh,
    const dimensionedScalar& rho,
    const dimensionedScalar& nu,
    const vector& g
)
:
    mesh_(mesh),
    dict_
    (
        IOobject
        (
            "couplingProperties",
            mesh.time().constant(),
            mesh,
            IOobject::MUST_READ_IF_MODIFIED,
            IOobject::NO_WRITE
        )
    ),
    ownMpi_(false),
    demComm_(MPI_COMM_NULL),
    cplComm_(MPI_COMM_NULL),
    dem_(),
    drag_(dragModel::New(dict_)),
    vf_(voidFractionModel::New(dict_, mesh)),
    rho_(rho.value()),
    mu_(rho.value()*nu.value()),
    g_(g),
    nDem_(dict_.get<label>("couplingInterval")),
    epsMin_(dict_.getOrDefault<scalar>("epsMin", 0.2)),
    stabilisation_(dict_.getOrDefault<scalar>("bedStabilisation", 0)),
    grainDensity_(dict_.getOrDefault<scalar>("grainDensity", 0)),
    pressureGradient_(true),
    viscous_(true),
    buoyancy_(false),
    nRows_(0),
    beta_(),
    epsGrain_(),
    solidVolume_(mesh.nCells(), Zero),
    nClipped_(0),
    demStarted_(false),
    eventTimes_(),
    eventCommands_(),
    eventDone_(),
    tDem_(0),
    tCouple_(0),
    tFluid_(0),
    log_()
{
    const dictionary& forces = dict_.subOrEmptyDict("forces");
    pressureGradient_ = forces.getOrDefault<bool>("pressureGradient", true);
    viscous_ = forces.getOrDefault<bool>("viscous", true);
    buoyancy_ = forces.getOrDefault<bool>("buoyancy", false);
    if (pressureGradient_ && buoyancy_)
    {
        FatalIOErrorInFunction(dict_)
            << "forces: buoyancy is part of the pressure-gradient force"
            << " (total pressure); switch one of them off, never both on"
            << exit(FatalIOError);
    }
    if (stabilisation_ > 0 && grainDensity_ <= 0)
    {
        FatalIOErrorInFunction(dict_)
            << "bedStabilisation > 0 needs grainDensity > 0 (the cap of the"
            << " implicit coefficient at m/dt_DEM)"
            << exit(FatalIOError);
    }
    if (nDem_ < 1 || epsMin_ <= 0 || epsMin_ >= 1 || stabilisation_ < 0)
    {
        FatalIOErrorInFunction(dict_)
            << "couplingInterval must be >= 1, epsMin in (0, 1) and"
            << " bedStabilisation >= 0"
            << exit(FatalIOError);
    }

    if (dict_.found("demEvents"))
    {
        const List<dictionary> events(dict_.lookup("demEvents"));
        eventTimes_.setSize(events.size());
        eventCommands_.setSize(events.size());
        eventDone_.setSize(events.size(), false);
        forAll(events, i)
        {
            eventTimes_[i] = events[i].get<scalar>("time");
            eventCommands_[i] = events[i].get<string>("command");
        }
    }

    // A serial OpenFOAM run does not initialise MPI; LIGGGHTS needs it
    int up = 0;
    MPI_Initialized(&up);
    if (!up)
    {
        MPI_Init(nullptr, nullptr);
        ownMpi_ = true;
    }
    MPI_Comm_dup(MPI_COMM_WORLD, &demComm_);
    MPI_Comm_dup(MPI_COMM_WORLD, &cplComm_);

    const fileName input
    (
        mesh.time().globalPath()/dict_.getOrDefault<word>("liggghtsInput", "in.liggghts")
    );
    // LIGGGHTS reads files relative to the working directory: run in the
    // case folder (the application checks)
    Info<< "Creating LIGGGHTS from " << input << endl;
    dem_.reset
    (
        new liggghtsWrapper
        (
            demComm_,
            input,
            mesh.time().globalPath()/"log.liggghts"
        )
    );

    const scalar dtDem = dem_->timeStep();
    Info<< "LIGGGHTS: " << dem_->nGrains() << " grains, DEM time step "
        << dtDem << " s, " << nDem_ << " DEM steps per fluid step" << nl
        << "Forces on grains: drag (implicit Ksl)"
        << (pressureGradient_ ? ", pressure gradient (total p: buoyancy)" : "")
        << (viscous_ ? ", div(tau)" : "")
        << (buoyancy_ ? ", explicit buoyancy" : "") << endl;

    if (Pstream::master())
    {
        mkDir(mesh.time().globalPath()/"postProcessing");
        log_.reset(new OFstream(mesh.time().globalPath()/"postProcessing"/"coupling.dat"));
        log_() << "# time nGrains nPresent nOwned epsMin epsMax nClipped"
            << " volGrains volSolidCells volFluid volCells"
            << " dragGrains_x dragGrains_y dragGrains_z"
            << " takenFluid_x takenFluid_y takenFluid_z dragScale"
            << " explGrains_x explGrains_y explGrains_z"
            << " pgradGrains_x pgradGrains_y pgradGrains_z"
            << " pgradCells_x pgradCells_y pgradCells_z"
            << " nonFinite" << nl;
        log_().precision(17);
    }
}


// * * * * * * * * * * * * * * * * Destructor  * * * * * * * * * * * * * * * //

Foam::cfdDemCoupling::~cfdDemCoupling()
{
    dem_.clear();
    if (demComm_ != MPI_COMM_NULL) MPI_Comm_free(&demComm_);
    if (cplComm_ != MPI_COMM_NULL) MPI_Comm_free(&cplComm_);
    if (ownMpi_)
    {
        MPI_Finalize();
    }
}


// * * * * * * * * * * * * * * Private Member Functions  * * * * * * * * * * //

void Foam::cfdDemCoupling::sumAll(std::vector<double>& buf) const
{
    if (Pstream::parRun() && !buf.empty())
    {
        MPI_Allreduce
        (
            MPI_IN_PLACE, buf.data(), int(buf.size()), MPI_DOUBLE, MPI_SUM,
            cplComm_
        );
    }
}


std::vector<double> Foam::cfdDemCoupling::toGrains
(
    const UPtrList<const scalarField>& sf,
    const UPtrList<const vectorField>& vf
) const
{
    const label nCols = sf.size() + 3*vf.size();
    // Pack the cell values contiguously (cell-major): the loop over the
    // grains' kernel entries then reads one short row per entry
    const label nCells = mesh_.nCells();
    std::vector<double> packed(nCells*nCols);
    for (label c = 0; c < nCells; ++c)
    {
        double* dst = &packed[c*nCols];
        label col = 0;
        forAll(sf, i)
        {
            dst[col++] = sf[i][c];
        }
        forAll(vf, i)
        {
            const vector& v = vf[i][c];
            dst[col++] = v.x();
            dst[col++] = v.y();
            dst[col++] = v.z();
        }
    }
    std::vector<double> out(nRows_*nCols, 0.0);
    const labelList& off = vf_->offsets();
    const label* cells = vf_->cells().cdata();
    const scalar* w = vf_->weights().cdata();
    for (label p = 0; p < nRows_; ++p)
    {
        double* row = &out[p*nCols];
        for (label k = off[p]; k < off[p + 1]; ++k)
        {
            const double* src = &packed[cells[k]*nCols];
            const double wk = w[k];
            for (label j = 0; j < nCols; ++j)
            {
                row[j] += wk*src[j];
            }
        }
    }
    // Kernels reach across processors: sum the partial interpolations
    sumAll(out);
    return out;
}


Foam::scalar Foam::cfdDemCoupling::volume(label p) const
{
    const scalar r = dem_->r()[p][0];
    return 4.0/3.0*constant::mathematical::pi*r*r*r;
}


// * * * * * * * * * * * * * * * Member Functions  * * * * * * * * * * * * * //

Foam::scalar Foam::cfdDemCoupling::couplingTimeStep() const
{
    return nDem_*dem_->timeStep();
}


void Foam::cfdDemCoupling::evolveDem()
{
    const double t0 = wallNow();
    // Events due at the start of this interval (t - deltaT)
    const scalar tStart =
        mesh_.time().value() - mesh_.time().deltaTValue()
      + 1e-9*mesh_.time().deltaTValue();
    forAll(eventTimes_, i)
    {
        if (!eventDone_[i] && tStart >= eventTimes_[i])
        {
            Info<< "LIGGGHTS event at t = " << tStart << ": " << eventCommands_[i]
                << endl;
            dem_->command(eventCommands_[i]);
            eventDone_[i] = true;
            // new fixes or dumps need LIGGGHTS' setup: the next run is "pre yes"
            demStarted_ = false;
        }
    }
    // The first run sets LIGGGHTS up (neighbour lists, fixes); later runs
    // continue where the last one stopped
    dem_->command
    (
        "run " + std::to_string(nDem_) + (demStarted_ ? " pre no post no" : "")
    );
    demStarted_ = true;
    tDem_ += wallNow() - t0;
}


void Foam::cfdDemCoupling::voidFraction(volScalarField& eps)
{
    const double t0 = wallNow();
    dem_->push();
    nRows_ = dem_->tagMax();
    vf_->update(dem_->x(), dem_->r(), nRows_);

    solidVolume_ = 0;
    const labelList& off = vf_->offsets();
    const labelUList& cells = vf_->cells();
    const scalarUList& w = vf_->weights();
    for (label p = 0; p < nRows_; ++p)
    {
        const scalar Vp = volume(p);
        for (label k = off[p]; k < off[p + 1]; ++k)
        {
            solidVolume_[cells[k]] += w[k]*Vp;
        }
    }

    scalarField& e = eps.primitiveFieldRef();
    nClipped_ = 0;
    forAll(e, c)
    {
        e[c] = 1.0 - solidVolume_[c]/mesh_.V()[c];
        if (e[c] < epsMin_)
        {
            e[c] = epsMin_;
            ++nClipped_;
        }
    }
    reduce(nClipped_, sumOp<label>());
    eps.correctBoundaryConditions();
    tCouple_ += wallNow() - t0;
}


void Foam::cfdDemCoupling::dragCoefficients
(
    const volVectorField& U,
    const volScalarField& eps,
    volScalarField& Kf,
    volVectorField& KfUs
)
{
    const double t0 = wallNow();
    UPtrList<const scalarField> sf(1);
    sf.set(0, &eps.primitiveField());
    UPtrList<const vectorField> vfs(1);
    vfs.set(0, &U.primitiveField());
    const std::vector<double> at = toGrains(sf, vfs);

    const double* const* v = dem_->v();
    const double* const* r = dem_->r();
    beta_.setSize(nRows_);
    epsGrain_.setSize(nRows_);
    for (label p = 0; p < nRows_; ++p)
    {
        beta_[p] = 0;
        epsGrain_[p] = 1;
        if (r[p][0] <= 0) continue;
        const double* a = &at[4*p];
        const scalar ep = min(max(a[0], epsMin_), 1.0);
        epsGrain_[p] = ep;
        const vector ur(a[1] - v[p][0], a[2] - v[p][1], a[3] - v[p][2]);
        beta_[p] = drag_->beta(ep, mag(ur), 2*r[p][0], rho_, mu_);
    }

    // Cell sinks of the fluid (kinematic: divided by rho), own cells only
    scalarField& K = Kf.primitiveFieldRef();
    vectorField& KU = KfUs.primitiveFieldRef();
    K = 0;
    KU = Zero;
    const labelList& off = vf_->offsets();
    const labelUList& cells = vf_->cells();
    const scalarUList& w = vf_->weights();
    const scalarField& V = mesh_.V().field();
    for (label p = 0; p < nRows_; ++p)
    {
        const vector vp(v[p][0], v[p][1], v[p][2]);
        for (label k = off[p]; k < off[p + 1]; ++k)
        {
            const label c = cells[k];
            const scalar b = w[k]*beta_[p]/(rho_*V[c]);
            K[c] += b;
            KU[c] += b*vp;
        }
    }
    Kf.correctBoundaryConditions();
    KfUs.correctBoundaryConditions();
    tCouple_ += wallNow() - t0;
}


void Foam::cfdDemCoupling::grainForces
(
    const volVectorField& U,
    const volScalarField& p,
    const volScalarField& eps,
    const volScalarField& Kf,
    const volVectorField& KfUs
)
{
    const double t0 = wallNow();
    const volVectorField gradp(fvc::grad(p));
    const dimensionedScalar nu("nu", dimViscosity, mu_/rho_);
    const volVectorField divTau
    (
        fvc::laplacian(nu, U) + fvc::div(nu*dev2(T(fvc::grad(U))))
    );

    UPtrList<const scalarField> sf(0);
    UPtrList<const vectorField> vfs(3);
    vfs.set(0, &U.primitiveField());
    vfs.set(1, &gradp.primitiveField());
    vfs.set(2, &divTau.primitiveField());
    const std::vector<double> at = toGrains(sf, vfs);

    const double* const* x = dem_->x();
    const double* const* v = dem_->v();
    const double* const* r = dem_->r();
    const labelList& centre = vf_->centreCell();

    dem_->clearPull();
    double** Ksl = dem_->Ksl();
    double** uf = dem_->uf();
    double** fe = dem_->fExpl();

    std::vector<double> owned(nRows_, 0.0);
    label nPresent = 0;
    scalar dragScale = 0;
    vector pgradGrains(Zero);
    label nonFinite = 0;
    for (label q = 0; q < nRows_; ++q)
    {
        if (r[q][0] <= 0) continue;
        ++nPresent;
        const double* a = &at[9*q];
        const vector ufq(a[0], a[1], a[2]);
        const vector gp(a[3], a[4], a[5]);
        const vector dt(a[6], a[7], a[8]);
        const vector vq(v[q][0], v[q][1], v[q][2]);
        const scalar Vp = volume(q);

        // total pressure p_t = rho (p + g.x): -V grad p_t carries buoyancy
        vector f(Zero);
        if (pressureGradient_) f -= Vp*rho_*(gp + g_);
        if (viscous_) f += Vp*rho_*dt;
        if (buoyancy_) f -= Vp*rho_*g_;

        dragScale += beta_[q]*mag(ufq - vq);
        pgradGrains -= Vp*rho_*gp;
        if
        (
            !std::isfinite(x[q][0] + x[q][1] + x[q][2])
         || !std::isfinite(vq.x() + vq.y() + vq.z())
         || !std::isfinite(beta_[q] + f.x() + f.y() + f.z())
        )
        {
            ++nonFinite;
        }

        // Exactly one rank (the one holding the centre cell) hands the
        // grain's data to LIGGGHTS, which sums over ranks
        // Bed stabilisation (a deferred correction): in a bed the fluid's
        // velocity and pressure follow the grains' own motion, a collective
        // drag of about beta (1 - eps^2)/eps^2 per grain (1D bed on a closed
        // base) that the explicit coupling lags by one fluid step.  It is
        // made implicit as Ke (v_x - v), v_x the velocity at this exchange:
        // zero at the exchange and in steady flow, it removes the lag's
        // instability above ~0.36 eps tau.  LIGGGHTS applies
        // Ksl (uf - v) with Ksl = beta + Ke, uf = (beta uf + Ke v_x)/Ksl.
        // LIGGGHTS applies Ksl (uf - v) explicitly at every DEM step, stable
        // for Ksl dt/m < 2: Ke is capped so that Ksl stays below m/dt
        const scalar e2 = sqr(epsGrain_[q]);
        scalar Ke = stabilisation_*beta_[q]*(1 - e2)/e2;
        if (Ke > 0)
        {
            const scalar KMax = grainDensity_*Vp/dem_->timeStep();
            Ke = min(Ke, max(KMax - beta_[q], scalar(0)));
        }
        if (centre[q] >= 0)
        {
            owned[q] = 1;
            const scalar Kt = beta_[q] + Ke;
            Ksl[q][0] = Kt;
            for (direction j = 0; j < 3; ++j)
            {
                uf[q][j] = Kt > 0 ? (beta_[q]*ufq[j] + Ke*vq[j])/Kt : ufq[j];
                fe[q][j] = f[j];
            }
        }
    }
    sumAll(owned);
    label nOwned = 0;
    for (label q = 0; q < nRows_; ++q)
    {
        if (r[q][0] > 0 && owned[q] != 1)
        {
            FatalErrorInFunction
                << "grain with tag " << q + 1 << " at (" << x[q][0] << ' '
                << x[q][1] << ' ' << x[q][2] << ") is owned by " << owned[q]
                << " ranks, not one" << exit(FatalError);
        }
        if (owned[q] == 1) ++nOwned;
    }

    dem_->pull();

    // Bookkeeping: what LIGGGHTS applies now vs what the fluid gives up
    double fImpl[3], fExpl[3];
    dem_->appliedForce(fImpl, fExpl);

    const scalarField& V = mesh_.V().field();
    const vector taken = gSum
    (
        rho_*V*(Kf.primitiveField()*U.primitiveField() - KfUs.primitiveField())
    );
    const vector pgradCells = -rho_*gSum(solidVolume_*gradp.primitiveField());
    const scalar volSolid = gSum(solidVolume_);
    const scalar volFluid = gSum(eps.primitiveField()*V);
    const scalar volCells = gSum(V);
    scalar volGrains = 0;
    for (label q = 0; q < nRows_; ++q)
    {
        if (r[q][0] > 0) volGrains += volume(q);
    }

    label nonFiniteFluid = 0;
    forAll(U, c)
    {
        if
        (
            !std::isfinite(mag(U[c])) || !std::isfinite(p[c])
         || !std::isfinite(eps[c])
        )
        {
            ++nonFiniteFluid;
        }
    }
    reduce(nonFiniteFluid, sumOp<label>());

    // Reductions on every rank, before the master writes
    const scalar epsLo = gMin(eps.primitiveField());
    const scalar epsHi = gMax(eps.primitiveField());
    const double nGrains = dem_->nGrains();

    if (log_.valid())
    {
        OFstream& os = log_();
        os  << mesh_.time().value() << ' ' << nGrains << ' '
            << nPresent << ' ' << nOwned << ' '
            << epsLo << ' ' << epsHi << ' ' << nClipped_ << ' '
            << volGrains << ' ' << volSolid << ' ' << volFluid << ' '
            << volCells << ' '
            << fImpl[0] << ' ' << fImpl[1] << ' ' << fImpl[2] << ' '
            << taken.x() << ' ' << taken.y() << ' ' << taken.z() << ' '
            << dragScale << ' '
            << fExpl[0] << ' ' << fExpl[1] << ' ' << fExpl[2] << ' '
            << pgradGrains.x() << ' ' << pgradGrains.y() << ' '
            << pgradGrains.z() << ' '
            << pgradCells.x() << ' ' << pgradCells.y() << ' '
            << pgradCells.z() << ' '
            << nonFinite + nonFiniteFluid << endl;
    }
    tCouple_ += wallNow() - t0;
}


void Foam::cfdDemCoupling::report() const
{
    Info<< "slumpCfdDem timing dem " << tDem_ << " coupling " << tCouple_
        << " fluid " << tFluid_ << endl;
}


// ************************************************************************* //
