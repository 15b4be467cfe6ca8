// slumpMixtureFoam: Courant number of the grains' own velocity us = U - q
// (the explicit MULES advection of alpha.solid needs it below 1)
scalar solidCoNum = 0;
{
    const surfaceScalarField phiUs(grainFlux());
    solidCoNum =
        0.5*gMax(fvc::surfaceSum(mag(phiUs))().primitiveField()/mesh.V().field())
       *runTime.deltaTValue();
    Info<< "Solid Courant Number max: " << solidCoNum << endl;
}
