/*---------------------------------------------------------------------------*\
    slumplab: slumpCfdDemFoam

Class
    Foam::liggghtsWrapper

Description
    LIGGGHTS in the same process, driven through library_cfd_coupling.h and
    the fixes couple/cfd (data style mpi) and couple/cfd/force/implicit.

    Only this class sees LIGGGHTS headers (they define macros and names that
    must not meet OpenFOAM's); its interface uses plain C++ types.

    Semantics of the data exchange (LIGGGHTS 3.8.0, cfd_datacoupling_mpi.h):
      - push (data_liggghts_to_of): every rank writes its own atoms into a
        zeroed array indexed by tag-1, then MPI_Allreduce(SUM): after a push
        every rank holds the global arrays of all grains.
      - pull (data_of_to_liggghts): the arrays handed over are summed over all
        ranks (MPI_Allreduce), then each rank copies the rows of its atoms.
        So the CFD side must fill each grain's row on exactly one rank (and
        zero elsewhere) for its force to be applied exactly once.
    Arrays are [tagMax][n], contiguous, from allocate_external_double.

SourceFiles
    liggghtsWrapper.C

\*---------------------------------------------------------------------------*/

#ifndef liggghtsWrapper_H
#define liggghtsWrapper_H

#include <mpi.h>
#include <string>

namespace Foam
{

class liggghtsWrapper
{
    // Private data

        //- The LAMMPS_NS::LAMMPS instance (opaque here)
        void* lmp_;

        //- Communicator of LIGGGHTS (a duplicate of MPI_COMM_WORLD)
        MPI_Comm comm_;

        //- Global per-grain arrays of the last push, [tagMax][3|1]
        double** x_;
        double** v_;
        double** r_;

        //- Arrays handed to LIGGGHTS by pull, [tagMax][1|3]
        double** Ksl_;
        double** uf_;
        double** fExpl_;

        //- Row count the arrays were allocated with
        int nAlloc_;


    // Private Member Functions

        void allocate();

        liggghtsWrapper(const liggghtsWrapper&) = delete;
        void operator=(const liggghtsWrapper&) = delete;


public:

    // Constructors

        //- Create LIGGGHTS on comm and execute the input script
        liggghtsWrapper
        (
            MPI_Comm comm,
            const std::string& inputFile,
            const std::string& logFile
        );


    //- Destructor
    ~liggghtsWrapper();


    // Member Functions

        //- Execute one LIGGGHTS command ("include <file>" runs the file)
        void command(const std::string& cmd);

        //- Largest grain tag (the row count of the exchange arrays)
        int tagMax() const;

        //- Number of grains in LIGGGHTS (all ranks)
        double nGrains() const;

        //- DEM time step [s]
        double timeStep() const;

        //- Get positions, velocities and radii of all grains (global)
        void push();

        const double* const* x() const { return x_; }
        const double* const* v() const { return v_; }
        const double* const* r() const { return r_; }

        //- Rows to fill before pull (zeroed by clearPull)
        double** Ksl() { return Ksl_; }
        double** uf() { return uf_; }
        double** fExpl() { return fExpl_; }

        //- Zero the pull arrays
        void clearPull();

        //- Hand Ksl, uf and dragforce (explicit force) to LIGGGHTS
        void pull();

        //- Force LIGGGHTS applies now, summed over its ranks from its own
        //  per-atom data: implicit Ksl (uf - v) and explicit dragforce
        void appliedForce(double implicitPart[3], double explicitPart[3]) const;
};


} // End namespace Foam

#endif

// ************************************************************************* //
