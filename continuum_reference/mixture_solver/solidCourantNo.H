// slumpMixtureFoam: Courant number of the grains' own velocity us = U - q
// (the explicit MULES advection of alpha.solid needs it below 1).  Counted on
// the faces that carry grains: a face whose two cells both hold less than
// solidCourantAlpha is left out (0, the default, counts every face).  Why:
// between two cells without grains the drift is that of grains that are not
// there (in the clear liquid the penalty holds pe = sigmaBar and k is the
// liquid's), and counting it set the step of the dense pile on 40 cells across
// at 10-20 times below the mixture's Courant limit for its first second
scalar solidCoNum = 0;
{
    const surfaceScalarField phiUs(grainFlux());
    surfaceScalarField magPhiUs(mag(phiUs));
    if (solidCourantAlpha > 0)
    {
        const labelUList& own = mesh.owner();
        const labelUList& nei = mesh.neighbour();
        scalarField& inner = magPhiUs.primitiveFieldRef();
        forAll(inner, facei)
        {
            if (max(alphaS[own[facei]], alphaS[nei[facei]]) < solidCourantAlpha)
            {
                inner[facei] = 0;
            }
        }
        forAll(magPhiUs.boundaryField(), patchi)
        {
            const fvPatchScalarField& ap = alphaS.boundaryField()[patchi];
            const scalarField aIn(ap.patchInternalField());
            const scalarField aOut(ap.coupled() ? ap.patchNeighbourField()() : aIn);
            fvsPatchScalarField& pf = magPhiUs.boundaryFieldRef()[patchi];
            forAll(pf, i)
            {
                if (max(aIn[i], aOut[i]) < solidCourantAlpha)
                {
                    pf[i] = 0;
                }
            }
        }
    }
    solidCoNum =
        0.5*gMax(fvc::surfaceSum(magPhiUs)().primitiveField()/mesh.V().field())
       *runTime.deltaTValue();
    Info<< "Solid Courant Number max: " << solidCoNum << endl;
}
