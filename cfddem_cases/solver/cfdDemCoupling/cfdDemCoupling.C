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
    fluidAcceleration_
    (
        dict_.getOrDefault<vector>("fluidAcceleration", Zero)
    ),
    nDem_(dict_.get<label>("couplingInterval")),
    epsMin_(dict_.getOrDefault<scalar>("epsMin", 0.2)),
    meanSlip_(dict_.getOrDefault<word>("dragSlip", "grain") == "mean"),
    debiased_(dict_.getOrDefault<word>("dragSlip", "grain") == "debiased"),
    debiasPasses_(dict_.getOrDefault<label>("debiasPasses", 1)),
    slipBias_(),
    boyerViscosity_
    (
        dict_.getOrDefault<word>("suspensionViscosity", "none") == "Boyer"
    ),
    boyerPhiMax_
    (
        dict_.optionalSubDict("BoyerCoeffs").getOrDefault<scalar>("phiMax", 0.585)
    ),
    boyerCoefficient_
    (
        dict_.optionalSubDict("BoyerCoeffs")
            .getOrDefault<scalar>("coefficient", 2.5)
    ),
    boyerMaxFactor_
    (
        dict_.optionalSubDict("BoyerCoeffs")
            .getOrDefault<scalar>("maxFactor", 500)
    ),
    forces_(),
    stabilisationReaction_
    (
        dict_.getOrDefault<Switch>("bedStabilisationReaction", false)
    ),
    stabKe_(),
    stabV_(),
    stabX_(),
    span_(boundBox(mesh.points(), true).span()),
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
    checkSettings();
    selectForceModels();
    readDemEvents();
    startMpi();
    createDem();
    openLog();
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

void Foam::cfdDemCoupling::checkSettings() const
{
    if (nDem_ < 1 || epsMin_ <= 0 || epsMin_ >= 1)
    {
        FatalIOErrorInFunction(dict_)
            << "couplingInterval must be >= 1 and epsMin in (0, 1); got "
            << nDem_ << " and " << epsMin_
            << exit(FatalIOError);
    }

    // Entries of the earlier format would be ignored without a word
    for (const char* key : {"forces", "bedStabilisation"})
    {
        if (dict_.found(key, keyType::LITERAL))
        {
            FatalIOErrorInFunction(dict_)
                << "entry " << key << " is no longer read: list the forces"
                << " in forceModels (e.g. forceModels (pressureGradient"
                << " viscousStress bedStabilisation);) with their"
                << " coefficients in <model>Coeffs"
                << exit(FatalIOError);
        }
    }

    const word slip(dict_.getOrDefault<word>("dragSlip", "grain"));
    const word susp(dict_.getOrDefault<word>("suspensionViscosity", "none"));
    if (susp != "none" && susp != "Boyer")
    {
        FatalIOErrorInFunction(dict_)
            << "suspensionViscosity must be none or Boyer; got " << susp
            << exit(FatalIOError);
    }
    if (boyerViscosity_)
    {
        if
        (
            boyerPhiMax_ <= 0.3 || boyerPhiMax_ >= 0.74
         || boyerCoefficient_ < 0 || boyerMaxFactor_ < 1
        )
        {
            FatalIOErrorInFunction(dict_)
                << "BoyerCoeffs: phiMax in (0.3, 0.74), coefficient >= 0 and"
                << " maxFactor >= 1; got " << boyerPhiMax_ << ' '
                << boyerCoefficient_ << ' ' << boyerMaxFactor_
                << exit(FatalIOError);
        }
        Info<< "suspension viscosity Boyer: nu (1 + " << boyerCoefficient_
            << " phi_m phi/(phi_m - phi)), phi_m " << boyerPhiMax_
            << ", at most " << boyerMaxFactor_ << " nu" << endl;
    }
    if (debiasPasses_ < 1 || debiasPasses_ > 20)
    {
        FatalIOErrorInFunction(dict_)
            << "debiasPasses must be in [1, 20]; got " << debiasPasses_
            << exit(FatalIOError);
    }
    if (slip != "grain" && slip != "mean" && slip != "debiased")
    {
        FatalIOErrorInFunction(dict_)
            << "dragSlip must be grain, mean or debiased; got " << slip
            << exit(FatalIOError);
    }
}


void Foam::cfdDemCoupling::selectForceModels()
{
    const wordList names(dict_.get<wordList>("forceModels"));

    forces_.setSize(names.size());
    label nBuoyant = 0;
    forAll(names, i)
    {
        if (names.find(names[i]) != i)
        {
            FatalIOErrorInFunction(dict_)
                << "forceModels lists " << names[i] << " twice"
                << exit(FatalIOError);
        }
        // The grains see the total pressure p_t = rho (p + (g - a).x): its
        // uniform part balances g - a, not g, when a mean gradient is imposed
        forces_.set
        (
            i,
            couplingForce::New
            (
                names[i], dict_, rho_, g_ - fluidAcceleration_
            )
        );
        if (forces_[i].buoyant())
        {
            ++nBuoyant;
        }
    }

    if (nBuoyant > 1)
    {
        FatalIOErrorInFunction(dict_)
            << "forceModels " << names << ": more than one model gives the"
            << " grains their buoyancy (pressureGradient uses the total"
            << " pressure, which carries it): select one of them"
            << exit(FatalIOError);
    }
}


void Foam::cfdDemCoupling::readDemEvents()
{
    if (!dict_.found("demEvents"))
    {
        return;
    }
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


void Foam::cfdDemCoupling::startMpi()
{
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
}


void Foam::cfdDemCoupling::createDem()
{
    const fileName casePath(mesh_.time().globalPath());
    const fileName input
    (
        casePath/dict_.getOrDefault<word>("liggghtsInput", "in.liggghts")
    );

    // LIGGGHTS reads files relative to the working directory: run in the
    // case folder (the application checks)
    Info<< "Creating LIGGGHTS from " << input << endl;
    dem_.reset(new liggghtsWrapper(demComm_, input, casePath/"log.liggghts"));

    if (mag(fluidAcceleration_) > 0)
    {
        Info<< "Imposed fluid acceleration (mean pressure gradient / rho) "
            << fluidAcceleration_ << " m/s^2" << endl;
    }
    Info<< "LIGGGHTS: " << dem_->nGrains() << " grains, DEM time step "
        << dem_->timeStep() << " s, " << nDem_ << " DEM steps per fluid step"
        << nl << "Forces on grains: drag (implicit Ksl)";
    for (const couplingForce& force : forces_)
    {
        Info<< ", " << force.type();
    }
    Info<< endl;
}


void Foam::cfdDemCoupling::openLog()
{
    if (!Pstream::master())
    {
        return;
    }
    const fileName dir(mesh_.time().globalPath()/"postProcessing");
    mkDir(dir);
    log_.reset(new OFstream(dir/"coupling.dat"));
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


std::vector<double> Foam::cfdDemCoupling::fluidAtGrains
(
    const volVectorField& U,
    const volVectorField& gradp,
    const vectorField& Us
) const
{
    const dimensionedScalar nu("nu", dimViscosity, mu_/rho_);
    const volVectorField divTau
    (
        fvc::laplacian(nu, U) + fvc::div(nu*dev2(T(fvc::grad(U))))
    );

    UPtrList<const scalarField> sf(0);
    UPtrList<const vectorField> vfs(needsUs() ? 4 : 3);
    vfs.set(0, &U.primitiveField());
    vfs.set(1, &gradp.primitiveField());
    vfs.set(2, &divTau.primitiveField());
    if (needsUs())
    {
        vfs.set(3, &Us);
    }
    return toGrains(sf, vfs);
}


Foam::couplingForce::grainState Foam::cfdDemCoupling::stateOf
(
    const label q,
    const double* fluid
) const
{
    const double* vq = dem_->v()[q];

    couplingForce::grainState grain;
    grain.volume = volume(q);
    grain.beta = beta_[q];
    grain.eps = epsGrain_[q];
    grain.v = vector(vq[0], vq[1], vq[2]);
    grain.Uf = vector(fluid[0], fluid[1], fluid[2]);
    grain.gradp = vector(fluid[3], fluid[4], fluid[5]);
    grain.divTau = vector(fluid[6], fluid[7], fluid[8]);
    grain.Us =
        needsUs() ? vector(fluid[9], fluid[10], fluid[11]) : grain.Uf;
    grain.dtDem = dem_->timeStep();
    return grain;
}


Foam::vector Foam::cfdDemCoupling::explicitForce
(
    const couplingForce::grainState& grain
) const
{
    vector f(Zero);
    for (const couplingForce& force : forces_)
    {
        f += force.explicitForce(grain);
    }
    return f;
}


Foam::scalar Foam::cfdDemCoupling::implicitCoefficient
(
    const couplingForce::grainState& grain
) const
{
    scalar K = 0;
    for (const couplingForce& force : forces_)
    {
        K += force.implicitCoefficient(grain);
    }
    return K;
}


bool Foam::cfdDemCoupling::nonFinite
(
    const label q,
    const couplingForce::grainState& grain,
    const vector& f
) const
{
    const double* xq = dem_->x()[q];
    const vector& v = grain.v;
    return
        !std::isfinite(xq[0] + xq[1] + xq[2])
     || !std::isfinite(v.x() + v.y() + v.z())
     || !std::isfinite(grain.beta + f.x() + f.y() + f.z());
}


void Foam::cfdDemCoupling::setPullRow
(
    const label q,
    const couplingForce::grainState& grain,
    const vector& f
)
{
    // LIGGGHTS applies Ksl (uf - v): with Ksl = beta + Ke and
    // uf = (beta U_f + Ke v_x)/Ksl that is beta (U_f - v) + Ke (v_x - v)
    const scalar Ke = implicitCoefficient(grain);
    const scalar Kt = grain.beta + Ke;
    // The velocity the drag pulls towards: the fluid's (dragSlip grain), or,
    // on the mean slip (dragSlip mean), the grain's own velocity at this
    // exchange plus the slip of the fluid against the local mean of the
    // grains, so that a grain's deviation from its neighbours is not dragged
    // On the debiased slip, the grain's own slip less the kernel's bias D
    // of its deviation from its neighbours (computeSlipBias)
    vector uTarget(grain.Uf);
    if (meanSlip_)
    {
        uTarget = grain.v + grain.Uf - grain.Us;
    }
    else if (debiased_)
    {
        const double* D = &slipBias_[3*q];
        uTarget -= vector(D[0], D[1], D[2]);
    }

    dem_->Ksl()[q][0] = Kt;
    double* uf = dem_->uf()[q];
    double* fe = dem_->fExpl()[q];
    for (direction j = 0; j < 3; ++j)
    {
        uf[j] =
            Kt > 0
          ? (grain.beta*uTarget[j] + Ke*grain.v[j])/Kt
          : uTarget[j];
        fe[j] = f[j];
    }
}


void Foam::cfdDemCoupling::assembleGrainForces
(
    const std::vector<double>& fluid,
    std::vector<double>& owned,
    exchangeTally& tally
)
{
    const double* const* r = dem_->r();
    const labelList& centre = vf_->centreCell();

    if (stabilisationReaction_)
    {
        stabKe_.assign(nRows_, 0.0);
        stabV_.assign(3*nRows_, 0.0);
        stabX_.assign(3*nRows_, 0.0);
    }

    dem_->clearPull();
    for (label q = 0; q < nRows_; ++q)
    {
        if (r[q][0] <= 0) continue;
        ++tally.nPresent;

        const couplingForce::grainState grain(stateOf(q, &fluid[nFluidCols()*q]));
        const vector f(explicitForce(grain));

        if (stabilisationReaction_)
        {
            const double* xq = dem_->x()[q];
            stabKe_[q] = implicitCoefficient(grain);
            for (direction j = 0; j < 3; ++j)
            {
                stabV_[3*q + j] = grain.v[j];
                stabX_[3*q + j] = xq[j];
            }
        }

        tally.dragScale += grain.beta*mag(grain.Uf - grain.v);
        tally.pgradGrains -= grain.volume*rho_*grain.gradp;
        if (nonFinite(q, grain, f))
        {
            ++tally.nonFinite;
        }

        // Exactly one rank (the one holding the centre cell) hands the
        // grain's data to LIGGGHTS, which sums over ranks
        if (centre[q] >= 0)
        {
            owned[q] = 1;
            setPullRow(q, grain, f);
        }
    }
}


Foam::label Foam::cfdDemCoupling::checkOwnership
(
    std::vector<double>& owned
) const
{
    sumAll(owned);

    const double* const* x = dem_->x();
    const double* const* r = dem_->r();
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
    return nOwned;
}


Foam::label Foam::cfdDemCoupling::nonFiniteCells
(
    const volVectorField& U,
    const volScalarField& p,
    const volScalarField& eps
) const
{
    label n = 0;
    forAll(U, c)
    {
        if
        (
            !std::isfinite(mag(U[c])) || !std::isfinite(p[c])
         || !std::isfinite(eps[c])
        )
        {
            ++n;
        }
    }
    reduce(n, sumOp<label>());
    return n;
}


void Foam::cfdDemCoupling::writeBalance
(
    const volVectorField& U,
    const volScalarField& eps,
    const volScalarField& Kf,
    const volVectorField& KfUs,
    const volVectorField& gradp,
    const exchangeTally& tally
)
{
    // What LIGGGHTS applies now vs what the fluid gives up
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
    const double* const* r = dem_->r();
    scalar volGrains = 0;
    for (label q = 0; q < nRows_; ++q)
    {
        if (r[q][0] > 0) volGrains += volume(q);
    }

    // Reductions on every rank, before the master writes
    const scalar epsLo = gMin(eps.primitiveField());
    const scalar epsHi = gMax(eps.primitiveField());
    const double nGrains = dem_->nGrains();

    if (log_.valid())
    {
        OFstream& os = log_();
        os  << mesh_.time().value() << ' ' << nGrains << ' '
            << tally.nPresent << ' ' << tally.nOwned << ' '
            << epsLo << ' ' << epsHi << ' ' << nClipped_ << ' '
            << volGrains << ' ' << volSolid << ' ' << volFluid << ' '
            << volCells << ' '
            << fImpl[0] << ' ' << fImpl[1] << ' ' << fImpl[2] << ' '
            << taken.x() << ' ' << taken.y() << ' ' << taken.z() << ' '
            << tally.dragScale << ' '
            << fExpl[0] << ' ' << fExpl[1] << ' ' << fExpl[2] << ' '
            << tally.pgradGrains.x() << ' ' << tally.pgradGrains.y() << ' '
            << tally.pgradGrains.z() << ' '
            << pgradCells.x() << ' ' << pgradCells.y() << ' '
            << pgradCells.z() << ' '
            << tally.nonFinite << endl;
    }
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


void Foam::cfdDemCoupling::stabilisationReaction(volVectorField& fR) const
{
    vectorField& f = fR.primitiveFieldRef();
    f = Zero;
    if (stabilisationReaction_)
    {
        const double dt = couplingTimeStep();
        const double* const* x = dem_->x();
        const double* const* r = dem_->r();
        const labelList& off = vf_->offsets();
        const labelUList& cells = vf_->cells();
        const scalarUList& w = vf_->weights();
        const scalarField& V = mesh_.V().field();
        // Rows of the last exchange that are still there (deleted grains
        // and new rows carry no impulse)
        const label n = min(nRows_, label(stabKe_.size()));
        for (label p = 0; p < n; ++p)
        {
            const scalar Ke = stabKe_[p];
            if (Ke <= 0 || r[p][0] <= 0) continue;
            // The fluid's impulse K_e (dx - v_x dt), dx by the minimum image
            // (no grain crosses half the domain in one interval)
            vector I(Zero);
            for (direction j = 0; j < 3; ++j)
            {
                scalar dx = x[p][j] - stabX_[3*p + j];
                if (span_[j] > 0)
                {
                    dx -= span_[j]*std::round(dx/span_[j]);
                }
                I[j] = Ke*(dx - stabV_[3*p + j]*dt);
            }
            for (label k = off[p]; k < off[p + 1]; ++k)
            {
                const label c = cells[k];
                f[c] += w[k]*I/(rho_*V[c]*dt);
            }
        }
    }
    fR.correctBoundaryConditions();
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
    // The drag-weighted mean velocity of the grains per cell, KfUs/Kf (the
    // fluid's own velocity where no grain is, so that the mean slip is zero)
    vectorField Us(needsUs() ? U.primitiveField() : vectorField());
    if (needsUs())
    {
        forAll(Us, c)
        {
            if (Kf[c] > VSMALL) Us[c] = KfUs[c]/Kf[c];
        }
    }
    const std::vector<double> fluid = fluidAtGrains(U, gradp, Us);
    if (debiased_)
    {
        computeSlipBias(fluid, Kf);
    }

    exchangeTally tally;
    std::vector<double> owned(nRows_, 0.0);
    assembleGrainForces(fluid, owned, tally);
    tally.nOwned = checkOwnership(owned);
    dem_->pull();

    tally.nonFinite += nonFiniteCells(U, p, eps);
    writeBalance(U, eps, Kf, KfUs, gradp, tally);
    tCouple_ += wallNow() - t0;
}


void Foam::cfdDemCoupling::computeSlipBias
(
    const std::vector<double>& fluid,
    const volScalarField& Kf
)
{
    // A grain's deviation from the kernel mean of its neighbours, e = Us - v,
    // is biased by the kernel in a sheared bed: by sigma^2 v'' in the bulk
    // and by about sigma dv/dz at a free surface.  The drag on it carries a
    // stress n beta sigma^2 gamma_dot, a viscosity of the kernel
    // (docs/immersed-closures.md, finding 10).  Its own drag-weighted kernel
    // mean D, interpolated back, is that bias to O(sigma^4); the drag on the
    // grain's own slip less D keeps the damping of each grain's motion about
    // its neighbours and drops the bias.  sum_g beta_g D_g = sum_g beta_g e_g
    // = 0 exactly (Us is the same weighted mean), so the correction moves
    // momentum between grains within a kernel and gives the fluid none.
    const label nCols = nFluidCols();
    const double* const* v = dem_->v();
    const double* const* r = dem_->r();
    const labelList& off = vf_->offsets();
    const labelUList& cells = vf_->cells();
    const scalarUList& w = vf_->weights();
    const scalarField& V = mesh_.V().field();

    // The residual deviation of each grain, less the bias found so far: each
    // pass takes out the kernel mean of what is left, a mode of the layer
    // by its factor 1 - S (S the kernel's smoothing of it): about 0.5 for
    // a layer 4 sigma deep, 0.15 for 8 sigma (finding 11)
    std::vector<double> res(3*nRows_, 0.0);
    for (label p = 0; p < nRows_; ++p)
    {
        if (r[p][0] <= 0) continue;
        const double* a = &fluid[nCols*p];
        for (direction j = 0; j < 3; ++j)
        {
            res[3*p + j] = a[9 + j] - v[p][j];
        }
    }
    slipBias_.assign(3*nRows_, 0.0);

    UPtrList<const scalarField> sf(0);
    UPtrList<const vectorField> vfs(1);
    vectorField D(mesh_.nCells(), Zero);
    vfs.set(0, &D);
    for (label pass = 0; pass < debiasPasses_; ++pass)
    {
        D = Zero;
        for (label p = 0; p < nRows_; ++p)
        {
            if (r[p][0] <= 0) continue;
            const vector e(res[3*p], res[3*p + 1], res[3*p + 2]);
            for (label k = off[p]; k < off[p + 1]; ++k)
            {
                const label c = cells[k];
                D[c] += (w[k]*beta_[p]/(rho_*V[c]))*e;
            }
        }
        forAll(D, c)
        {
            D[c] = Kf[c] > VSMALL ? vector(D[c]/Kf[c]) : vector(Zero);
        }
        const std::vector<double> Dg = toGrains(sf, vfs);
        for (std::size_t i = 0; i < res.size(); ++i)
        {
            slipBias_[i] += Dg[i];
            res[i] -= Dg[i];
        }
    }
}


void Foam::cfdDemCoupling::liquidViscosity
(
    const volScalarField& eps,
    const dimensionedScalar& nu,
    volScalarField& nuEps
) const
{
    if (!boyerViscosity_)
    {
        nuEps = eps*nu;
        return;
    }
    // In a dense viscous bed the liquid is slaved to the grains (the
    // drag-weighted kernel mean of their velocities: docs/immersed-
    // closures.md, finding 10), so a stress given to it is a stress on the
    // grains' velocity field.  Boyer et al. 2011's hydrodynamic part,
    // eta gamma_dot (1 + 2.5 phi_m J^-1/2), on their branch
    // phi = phi_m/(1 + J^1/2) is eta gamma_dot (1 + 2.5 phi_m phi/(phi_m -
    // phi)): a viscosity of phi alone, the mixture's, which replaces the
    // liquid's own eps eta (the "1" is the liquid)
    const scalar pm = boyerPhiMax_;
    const scalar c = boyerCoefficient_;
    const scalar fMax = boyerMaxFactor_;
    scalarField& nf = nuEps.primitiveFieldRef();
    forAll(nf, i)
    {
        const scalar phi = max(1 - eps[i], scalar(0));
        const scalar gap = pm - phi;
        nf[i] = nu.value()*(gap > 0 ? min(1 + c*pm*phi/gap, fMax) : fMax);
    }
    nuEps.correctBoundaryConditions();
}


void Foam::cfdDemCoupling::report() const
{
    Info<< "slumpCfdDem timing dem " << tDem_ << " coupling " << tCouple_
        << " fluid " << tFluid_ << endl;
}


// ************************************************************************* //
