// slumpMuIFoam: Courant numbers of the granular cells (alpha >= 0.01, the
// pile and its interface) and of the ambient cells (alpha < 0.01).
//
// Why two: the ambient (air) is light and nearly inviscid, so the pile drives
// it, and spurious interface forces push it, to 2-10 times the grains' speed
// (1.4 m/s over a 0.6 m/s front; 0.25 m/s over a pile at rest).  A Courant
// limit over all cells then sets the step by the air, whose inertia and
// stress are below 0.1 % of the grains'.  maxAmbientCo (controlDict, default
// maxCo) limits the ambient cells separately; with the default the step is
// OpenFOAM's, since max(granular, ambient) is the Courant number of all cells.
scalar granularCoNum = 0;
scalar ambientCoNum = 0;
scalar maxAmbientCo = maxCo;
{
    maxAmbientCo =
        runTime.controlDict().lookupOrDefault<scalar>("maxAmbientCo", maxCo);

    if (mesh.nInternalFaces())
    {
        const scalarField sumPhi
        (
            fvc::surfaceSum(mag(phi))().primitiveField()/mesh.V().field()
        );
        const scalarField isGranular(pos0(alpha1.primitiveField() - 0.01));

        granularCoNum =
            0.5*gMax(isGranular*sumPhi)*runTime.deltaTValue();
        ambientCoNum =
            0.5*gMax((1.0 - isGranular)*sumPhi)*runTime.deltaTValue();
    }

    Info<< "Granular Courant Number max: " << granularCoNum
        << "  ambient: " << ambientCoNum << endl;
}
