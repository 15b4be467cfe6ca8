/*---------------------------------------------------------------------------*\
    slumplab: slumpFoamSmoke

    Smoke test for building against Debian's OpenFOAM v1912: compiled with
    wmake against the headers of Debian's source package, linked to Debian's
    installed libraries.  Reads a mesh, builds a volScalarField and prints the
    total cell volume (serial: sum; parallel: gSum over all processors), which
    must equal the volume of the meshed box.

    It also reports whether MPI is initialised: a serial OpenFOAM run does not
    call MPI_Init, so code that talks to MPI directly (e.g. DEM coupling) must
    check MPI_Initialized itself.
\*---------------------------------------------------------------------------*/

#include <mpi.h>

#include "fvCFD.H"
#include "IOmanip.H"

int main(int argc, char *argv[])
{
    argList::noFunctionObjects();

    #include "setRootCase.H"
    #include "createTime.H"
    #include "createMesh.H"

    // A cell-centred field holding each cell's volume
    volScalarField cellVolume
    (
        IOobject
        (
            "cellVolume",
            runTime.timeName(),
            mesh,
            IOobject::NO_READ,
            IOobject::NO_WRITE
        ),
        mesh,
        dimensionedScalar(dimVolume, Zero),
        zeroGradientFvPatchScalarField::typeName
    );
    cellVolume.primitiveFieldRef() = mesh.V().field();
    cellVolume.correctBoundaryConditions();

    const scalar localVolume = sum(cellVolume.primitiveField());
    const scalar totalVolume = gSum(cellVolume.primitiveField());
    const label totalCells = returnReduce(mesh.nCells(), sumOp<label>());

    int mpiInitialised = 0;
    MPI_Initialized(&mpiInitialised);

    Pout<< "slumpSmoke localCells " << mesh.nCells()
        << " localVolume " << localVolume << endl;

    // Full precision for the check against the box volume
    Info<< setprecision(17)
        << "slumpSmoke nProcs " << Pstream::nProcs() << nl
        << "slumpSmoke parRun " << Pstream::parRun() << nl
        << "slumpSmoke mpiInitialised " << mpiInitialised << nl
        << "slumpSmoke nCells " << totalCells << nl
        << "slumpSmoke totalVolume " << totalVolume << nl
        << endl;

    Info<< "End" << endl;

    return 0;
}
