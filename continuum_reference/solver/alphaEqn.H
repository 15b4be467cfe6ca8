// slumpMuIFoam: advection of alpha.granular by MULES with interface
// compression (compression velocity along the interface normal)
{
    const dictionary& alphaControls = mesh.solverDict(alpha1.name());
    const scalar cAlpha(alphaControls.lookupOrDefault<scalar>("cAlpha", 1));

    const word alphaScheme("div(phi,alpha)");
    const word alpharScheme("div(phirb,alpha)");

    // Interface normal at the faces; deltaN keeps it finite where
    // grad(alpha) = 0
    const dimensionedScalar deltaN
    (
        "deltaN", 1e-8/cbrt(average(mesh.V()))
    );
    const surfaceVectorField gradAlphaf(fvc::interpolate(fvc::grad(alpha1)));
    const surfaceScalarField nHatf
    (
        (gradAlphaf/(mag(gradAlphaf) + deltaN)) & mesh.Sf()
    );

    surfaceScalarField phic(cAlpha*mag(phi/mesh.magSf()));
    // No compression through boundaries
    surfaceScalarField::Boundary& phicBf = phic.boundaryFieldRef();
    forAll(phicBf, patchi)
    {
        if (!phicBf[patchi].coupled())
        {
            phicBf[patchi] == 0;
        }
    }
    const surfaceScalarField phir(phic*nHatf);

    alphaPhi =
        fvc::flux(phi, alpha1, alphaScheme)
      + fvc::flux(-fvc::flux(-phir, alpha2, alpharScheme), alpha1, alpharScheme);

    MULES::explicitSolve
    (
        geometricOneField(),
        alpha1,
        phi,
        alphaPhi,
        oneField(),
        zeroField()
    );

    alpha2 = 1.0 - alpha1;

    rhoPhi = alphaPhi*(rho1 - rho2) + phi*rho2;
    rho == alpha1*rho1 + alpha2*rho2;

    Info<< "Phase granular volume fraction = "
        << alpha1.weightedAverage(mesh.Vsc()).value()
        << "  Min(alpha.granular) = " << gMin(alpha1.primitiveField())
        << "  Max(alpha.granular) = " << gMax(alpha1.primitiveField())
        << endl;
}
