/*---------------------------------------------------------------------------*\
    slumplab: slumpCfdDemFoam

Class
    Foam::cfdDemCoupling

Description
    One rank's share of the CFD-DEM coupling: LIGGGHTS (same process, own
    communicator), the void fraction and drag models, and the transfers.

    Per fluid time step (see slumpCfdDemFoam.C):
      1. evolveDem: LIGGGHTS runs couplingInterval steps with the forces of
         the last exchange (implicit Ksl (u_f - v) + explicit part),
      2. voidFraction: push x, v, r; spread the grain volumes (eps^{n+1}),
      3. dragCoefficients: beta of every grain from eps^{n+1} and U^n; the
         cell fields Kf = sum w beta/(rho V), KfUs = sum w beta v/(rho V)
         for the semi-implicit sink -Kf U + KfUs of the fluid,
      4. (the fluid solve, in the application)
      5. grainForces: interpolate U^{n+1}, grad p, div tau to the grains;
         each grain's Ksl, u_f, explicit force are filled by the one rank
         whose cell holds its centre (zero elsewhere: LIGGGHTS sums the
         ranks), pulled; bookkeeping of volume and momentum is logged in
         postProcessing/coupling.dat.

    couplingProperties (constant/):
        liggghtsInput     in.liggghts;   // run before the first step
        couplingInterval  50;            // DEM steps per fluid step
        dragModel         DiFelice;      // DiFelice | Beetstra | Gidaspow
        voidFractionModel gaussian;      // gaussian | centre
        gaussianCoeffs    { smoothingLength 5e-3; cutOff 3; }
        epsMin            0.2;           // floor of eps seen by the fluid
        demEvents                        // optional: LIGGGHTS commands at times
        (
            { time 0.05; command "include in.release"; }
        );
        forces
        {
            pressureGradient true;  // -V grad(p_total): carries buoyancy
            viscous          true;  // V div(tau)
            buoyancy         false; // explicit -rho V g: only without
                                    // pressureGradient (never both)
        }

SourceFiles
    cfdDemCoupling.C

\*---------------------------------------------------------------------------*/

#ifndef cfdDemCoupling_H
#define cfdDemCoupling_H

#include <mpi.h>

#include "fvCFD.H"
#include "OFstream.H"
#include "liggghtsWrapper.H"
#include "dragModel.H"
#include "voidFractionModel.H"

namespace Foam
{

class cfdDemCoupling
{
    // Private data

        const fvMesh& mesh_;

        IOdictionary dict_;

        //- Whether this class called MPI_Init (serial OpenFOAM runs)
        bool ownMpi_;

        //- LIGGGHTS' communicator and ours for the grain reductions
        MPI_Comm demComm_;
        MPI_Comm cplComm_;

        autoPtr<liggghtsWrapper> dem_;
        autoPtr<dragModel> drag_;
        autoPtr<voidFractionModel> vf_;

        const scalar rho_;
        const scalar mu_;
        const vector g_;
        const label nDem_;
        const scalar epsMin_;

        //- Bed stabilisation factor c: Ke = c beta (1 - eps^2)/eps^2 (0: off)
        const scalar stabilisation_;

        //- Grain density [kg/m3] (for the cap of Ke at m/dt_DEM)
        const scalar grainDensity_;
        bool pressureGradient_;
        bool viscous_;
        bool buoyancy_;

        //- Grains (rows = tags) of the last push
        label nRows_;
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

        autoPtr<OFstream> log_;


    // Private Member Functions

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

        cfdDemCoupling(const cfdDemCoupling&) = delete;
        void operator=(const cfdDemCoupling&) = delete;


public:

    // Constructors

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

        //- Run LIGGGHTS for one coupling interval
        void evolveDem();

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

        void addFluidTime(const scalar t) { tFluid_ += t; }

        //- Print where the wall time went
        void report() const;
};


} // End namespace Foam

#endif

// ************************************************************************* //
