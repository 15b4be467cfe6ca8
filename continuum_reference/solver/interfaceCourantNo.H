// slumpMuIFoam: Courant number in the interface cells only (0.01 < alpha < 0.99),
// the number that bounds the explicit MULES advection of alpha.granular.
// maxAlphaCo (controlDict, default maxCo) limits it separately from maxCo.
scalar alphaCoNum = 0;
{
    const scalar maxAlphaCoRead =
        runTime.controlDict().lookupOrDefault<scalar>("maxAlphaCo", maxCo);
    maxAlphaCo = maxAlphaCoRead;

    if (mesh.nInternalFaces())
    {
        const scalarField sumPhi
        (
            pos0(alpha1 - 0.01)*pos0(0.99 - alpha1)
           *fvc::surfaceSum(mag(phi))().primitiveField()
        );

        alphaCoNum = 0.5*gMax(sumPhi/mesh.V().field())*runTime.deltaTValue();
    }

    Info<< "Interface Courant Number max: " << alphaCoNum << endl;
}
