/*---------------------------------------------------------------------------*\
    slumplab: slumpCfdDemFoam

Class
    Foam::cfdDemCoupling

Description
    One rank's share of the CFD-DEM coupling: LIGGGHTS (same process, own
    communicator), the void fraction, drag and coupling-force models, and
    the transfers.

    Per fluid time step (see slumpCfdDemFoam.C):
      1. evolveDem: LIGGGHTS runs couplingInterval steps with the forces of
         the last exchange (implicit Ksl (u_f - v) + explicit part),
      2. voidFraction: push x, v, r; spread the grain volumes (eps^{n+1}),
      3. dragCoefficients: beta of every grain from eps^{n+1} and U^n; the
         cell fields Kf = sum w beta/(rho V), KfUs = sum w beta v/(rho V)
         for the semi-implicit sink -Kf U + KfUs of the fluid,
      4. (the fluid solve, in the application)
      5. grainForces: interpolate U^{n+1}, grad p, div tau to the grains;
         the coupling-force models give the explicit force and the implicit
         coefficients; each grain's Ksl, u_f, explicit force are filled by
         the one rank whose cell holds its centre (zero elsewhere: LIGGGHTS
         sums the ranks), pulled; bookkeeping of volume and momentum is
         logged in postProcessing/coupling.dat.

Usage
    constant/couplingProperties:
    \verbatim
    liggghtsInput     in.liggghts;
    couplingInterval  50;
    dragModel         DiFelice;
    voidFractionModel gaussian;
    gaussianCoeffs
    {
        smoothingLength 5e-3;
        cutOff          3;
    }
    epsMin            0.2;
    fluidAcceleration (0 0 0);
    forceModels
    (
        pressureGradient
        viscousStress
        bedStabilisation
    );
    bedStabilisationCoeffs
    {
        coefficient     1;
        grainDensity    2500;
    }
    demEvents
    (
        { time 0.05; command "include in.release"; }
    );
    \endverbatim

    \table
        Property          | Description                      | Required | Default
        liggghtsInput     | LIGGGHTS script run at the start | no  | in.liggghts
        couplingInterval  | DEM steps per fluid step (>= 1)  | yes      |
        dragModel         | see Foam::dragModel              | yes      |
        voidFractionModel | see Foam::voidFractionModel      | yes      |
        epsMin            | floor of eps seen by the fluid   | no       | 0.2
        fluidAcceleration | imposed mean pressure gradient a [m/s^2] | no | (0 0 0)
        forceModels       | see Foam::couplingForce          | yes      |
        bedStabilisationReaction | the fluid takes the reaction of bedStabilisation | no | no
        demEvents         | LIGGGHTS commands at fluid times | no       | ()
    \endtable

    fluidAcceleration a is a uniform mean pressure gradient imposed on top of
    the hydrostatic one, -grad p_t/rho = -grad p - g + a (e.g. to drive a flow
    through a periodic cell): the fluid gets the body force eps a, and the
    buoyant force model sees g - a instead of g, so that both phases feel
    the same gradient.

    The LIGGGHTS input and the include files of demEvents are read relative
    to the working directory: run in the case folder.

See also
    Foam::liggghtsWrapper
    Foam::dragModel
    Foam::voidFractionModel
    Foam::couplingForce

SourceFiles
    cfdDemCoupling.C

\*---------------------------------------------------------------------------*/

#ifndef cfdDemCoupling_H
#define cfdDemCoupling_H

#include <mpi.h>

#include "fvCFD.H"
#include "OFstream.H"
#include "PtrList.H"
#include "liggghtsWrapper.H"
#include "dragModel.H"
#include "voidFractionModel.H"
#include "couplingForce.H"

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

namespace Foam
{

/*---------------------------------------------------------------------------*\
                       Class cfdDemCoupling Declaration
\*---------------------------------------------------------------------------*/

class cfdDemCoupling
{
    // Private classes

        //- Tallies of one force exchange, for the log
        struct exchangeTally
        {
            //- Grains present (radius > 0) and those with an owner rank
            label nPresent = 0;
            label nOwned = 0;

            //- Grains with a non-finite position, velocity or force
            label nonFinite = 0;

            //- sum beta |u_f - v| over the grains [N]
            scalar dragScale = 0;

            //- -rho sum V grad p over the grains [N]
            vector pgradGrains = Zero;
        };


    // Private data

        //- The fluid mesh
        const fvMesh& mesh_;

        //- constant/couplingProperties
        IOdictionary dict_;

        //- Whether this class called MPI_Init (serial OpenFOAM runs)
        bool ownMpi_;

        //- LIGGGHTS' communicator and ours for the grain reductions
        MPI_Comm demComm_;
        MPI_Comm cplComm_;

        //- LIGGGHTS
        autoPtr<liggghtsWrapper> dem_;

        //- Drag coefficient of a grain
        autoPtr<dragModel> drag_;

        //- Kernel weights between grains and cells
        autoPtr<voidFractionModel> vf_;

        //- Fluid density [kg/m^3], dynamic viscosity [Pa s], gravity [m/s^2]
        const scalar rho_;
        const scalar mu_;
        const vector g_;

        //- Imposed uniform mean pressure gradient, as an acceleration a of
        //  the fluid [m/s^2]: p_t/rho = p + g.x - a.x
        const vector fluidAcceleration_;

        //- DEM steps per fluid step
        const label nDem_;

        //- Floor of the void fraction
        const scalar epsMin_;

        //- Drag on the mean slip (dragSlip mean): beta (U_f - Us) with Us
        //- the kernel average of the grains' velocity at the grain, not the
        //- grain's own velocity (dragSlip grain, the default)
        const bool meanSlip_;

        //- Drag on the grain's own slip less the kernel's bias of it
        //- (dragSlip debiased): beta (U_f - v - D), D the drag-weighted
        //- kernel mean of the grains' deviations Us - v, interpolated back
        const bool debiased_;

        //- Passes of the bias removal (debiasPasses, default 1): each takes
        //- out the kernel mean of the deviation left by the previous ones
        const label debiasPasses_;

        //- D of each grain row on the debiased slip, [nRows][3]
        std::vector<double> slipBias_;

        //- The liquid's viscosity in a bed (suspensionViscosity): none (the
        //- liquid's own, eps nu) or Boyer (Boyer, Guazzelli & Pouliquen
        //- 2011's hydrodynamic stress on their phi(J) branch)
        const bool boyerViscosity_;

        //- phi_m, the coefficient (2.5) and the cap of its factor
        const scalar boyerPhiMax_;
        const scalar boyerCoefficient_;
        const scalar boyerMaxFactor_;

        //- Fluid forces on the grains besides the drag
        PtrList<couplingForce> forces_;

        //- Whether the fluid takes the reaction of the implicit coupling
        //- forces (bedStabilisationReaction, default no): the grains got
        //- K_e (v_x dt - dx) over an interval, and the fluid step that closes
        //- it gets K_e (dx - v_x dt), so that the stabilisation only moves
        //- momentum between the phases
        const bool stabilisationReaction_;

        //- Per grain row at the last exchange: K_e, v_x and x [nRows][3]
        std::vector<double> stabKe_, stabV_, stabX_;

        //- Extent of the mesh (the periodic lengths for the minimum image)
        const vector span_;

        //- Grains (rows = tags) of the last push
        label nRows_;

        //- Drag coefficient of each grain
        scalarField beta_;

        //- Void fraction at each grain (the drag's, floored at epsMin)
        scalarField epsGrain_;

        //- Solid volume per cell of the last voidFraction
        scalarField solidVolume_;

        //- Cells whose eps was floored at epsMin, last step
        label nClipped_;

        //- Whether a DEM run has been done (first run does LIGGGHTS setup)
        bool demStarted_;

        //- LIGGGHTS commands to run once the fluid time reaches their time
        //  (e.g. removing a gate after the pore pressure has settled)
        List<scalar> eventTimes_;
        List<string> eventCommands_;
        boolList eventDone_;

        //- Wall time [s]: DEM, exchange + void fraction + forces, fluid
        scalar tDem_, tCouple_, tFluid_;

        //- postProcessing/coupling.dat (master only)
        autoPtr<OFstream> log_;


    // Private Member Functions

        //- Check couplingInterval and epsMin
        void checkSettings() const;

        //- Select the models of forceModels; at most one may be buoyant
        void selectForceModels();

        //- Read the optional demEvents list
        void readDemEvents();

        //- Initialise MPI if needed and duplicate the communicators
        void startMpi();

        //- Create LIGGGHTS on its communicator and run its input script
        void createDem();

        //- Open postProcessing/coupling.dat and write its header (master)
        void openLog();

        //- Sum a buffer over all ranks (in place)
        void sumAll(std::vector<double>& buf) const;

        //- Grain values of cell fields: sum_c w_pc f_c; fields packed in
        //  cols (1 or 3 per field), result [nRows][nCols]
        std::vector<double> toGrains
        (
            const UPtrList<const scalarField>& sf,
            const UPtrList<const vectorField>& vf
        ) const;

        //- Volume of grain row p
        scalar volume(label p) const;

        //- U, grad p, div tau and the grains' mean velocity Us at every
        //  grain, [nRows][nFluidCols]
        std::vector<double> fluidAtGrains
        (
            const volVectorField& U,
            const volVectorField& gradp,
            const vectorField& Us
        ) const;

        //- Columns per grain of fluidAtGrains: U, grad p, div tau, and Us
        //- only on the mean slip (the interpolation is the coupling's hot path)
        label nFluidCols() const
        {
            return needsUs() ? 12 : 9;
        }

        //- Whether the drag needs the grains' kernel-mean velocity Us
        bool needsUs() const
        {
            return meanSlip_ || debiased_;
        }

        //- slipBias_ from the interpolated fluid rows (Us at each grain)
        //  and the cells' drag coefficient Kf
        void computeSlipBias
        (
            const std::vector<double>& fluid,
            const volScalarField& Kf
        );

        //- What the force models see of grain row q (fluid: its row of
        //  fluidAtGrains)
        couplingForce::grainState stateOf
        (
            const label q,
            const double* fluid
        ) const;

        //- Sum of the models' explicit forces on a grain [N]
        vector explicitForce(const couplingForce::grainState& grain) const;

        //- Sum of the models' implicit coefficients of a grain [kg/s]
        scalar implicitCoefficient
        (
            const couplingForce::grainState& grain
        ) const;

        //- Whether a grain's position, velocity or force is not finite
        bool nonFinite
        (
            const label q,
            const couplingForce::grainState& grain,
            const vector& f
        ) const;

        //- Fill grain row q of the arrays pulled by LIGGGHTS: drag and
        //  implicit forces as Ksl (uf - v), explicit force f
        void setPullRow
        (
            const label q,
            const couplingForce::grainState& grain,
            const vector& f
        );

        //- Forces of all grains into the pull arrays; owned[q] = 1 on the
        //  rank that fills row q
        void assembleGrainForces
        (
            const std::vector<double>& fluid,
            std::vector<double>& owned,
            exchangeTally& tally
        );

        //- Check that every grain has exactly one owner rank; their number
        label checkOwnership(std::vector<double>& owned) const;

        //- Cells with a non-finite U, p or eps (all ranks)
        label nonFiniteCells
        (
            const volVectorField& U,
            const volScalarField& p,
            const volScalarField& eps
        ) const;

        //- Volume and momentum balance of the exchange into coupling.dat
        void writeBalance
        (
            const volVectorField& U,
            const volScalarField& eps,
            const volScalarField& Kf,
            const volVectorField& KfUs,
            const volVectorField& gradp,
            const exchangeTally& tally
        );

        //- No copy construct
        cfdDemCoupling(const cfdDemCoupling&) = delete;

        //- No copy assignment
        void operator=(const cfdDemCoupling&) = delete;


public:

    // Constructors

        //- Construct from the mesh, fluid density, kinematic viscosity and
        //- gravity; reads constant/couplingProperties and starts LIGGGHTS
        cfdDemCoupling
        (
            const fvMesh& mesh,
            const dimensionedScalar& rho,
            const dimensionedScalar& nu,
            const vector& g
        );


    //- Destructor: LIGGGHTS first, then (serial) MPI_Finalize
    ~cfdDemCoupling();


    // Member Functions

        //- DEM time step times the coupling interval [s]
        scalar couplingTimeStep() const;

        //- The liquid's viscous coefficient eps nu_eff [m^2/s] of the
        //  momentum equation's stress div(eps nu_eff grad U): eps nu, or on
        //  suspensionViscosity Boyer nu (1 + c phi_m phi/(phi_m - phi)),
        //  phi = 1 - eps, capped at nu maxFactor
        void liquidViscosity
        (
            const volScalarField& eps,
            const dimensionedScalar& nu,
            volScalarField& nuEps
        ) const;

        //- The imposed fluid acceleration a [m/s^2] (zero by default)
        const vector& fluidAcceleration() const
        {
            return fluidAcceleration_;
        }

        //- Run LIGGGHTS for one coupling interval
        void evolveDem();

        //- The fluid's share of the implicit coupling forces of the last
        //  interval (kinematic force per volume, after voidFraction): minus
        //  the impulse the grains received, K_e (v_x dt - dx), spread by
        //  the kernel and divided by rho V dt; zero when
        //  bedStabilisationReaction is off
        void stabilisationReaction(volVectorField& fR) const;

        //- Push the grains and set eps (floored at epsMin)
        void voidFraction(volScalarField& eps);

        //- Drag coefficients from eps and U; fluid sink fields
        void dragCoefficients
        (
            const volVectorField& U,
            const volScalarField& eps,
            volScalarField& Kf,
            volVectorField& KfUs
        );

        //- Forces on the grains from the solved fluid; pull; log
        void grainForces
        (
            const volVectorField& U,
            const volScalarField& p,
            const volScalarField& eps,
            const volScalarField& Kf,
            const volVectorField& KfUs
        );

        //- Add to the wall time of the fluid solve [s]
        void addFluidTime(const scalar t)
        {
            tFluid_ += t;
        }

        //- Print where the wall time went
        void report() const;
};


// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

} // End namespace Foam

#endif

// ************************************************************************* //
