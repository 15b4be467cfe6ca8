// slumpMixtureFoam: the solid fraction carried by the grains' flux
// phi + (k/etaF) snGrad(pe) |Sf| (us = U + (k/etaF) grad pe), bounded in
// [0, phiMax] by MULES; then the mixture density and its mass flux
{
    const surfaceScalarField phiUs(grainFlux());

    alphaPhiS = fvc::flux(phiUs, alphaS, "div(phiUs,alpha)");

    // Compression of the pile's surface (cAlpha > 0): interFoam's
    // counter-gradient flux on a = phi/phiMax, only on faces with a side
    // below phiContact.  Without it the advection smears the surface over
    // cells below phiContact, which have no contacts and no friction: they
    // slide off the pile as a suspension (measured at 20 cells across: a
    // quarter of a dense pile's grains within 3 s, with K = 0 as with K > 0).
    // Inside the pile (both sides in contact) nothing is added, so compaction
    // and dilatancy are left alone.
    if (cAlpha > 0)
    {
        const volScalarField a1("a1", alphaS/phiMax);
        const volScalarField a2("a2", 1.0 - a1);
        const surfaceVectorField gradAf(fvc::interpolate(fvc::grad(a1)));
        const surfaceScalarField nHatf
        (
            (gradAf/(mag(gradAf) + deltaN)) & mesh.Sf()
        );
        const surfaceScalarField surfaceFaces
        (
            pos(0.75 - fvc::interpolate(contact))
        );
        surfaceScalarField phic(mag(phiUs/mesh.magSf()));
        phic = min(cAlpha*phic, max(phic));
        const surfaceScalarField phir(surfaceFaces*phic*nHatf);

        alphaPhiS += phiMax*fvc::flux
        (
            -fvc::flux(-phir, a2, "div(phirb,alpha)"),
            a1,
            "div(phirb,alpha)"
        );
    }

    const scalarField upper(mesh.nCells(), phiMax);
    const scalarField lower(mesh.nCells(), 0.0);
    MULES::explicitSolve
    (
        geometricOneField(),
        alphaS,
        phiUs,
        alphaPhiS,
        upper,
        lower
    );

    rhoPhi = rhoF*phi + (rhoS - rhoF)*alphaPhiS;
    rho == rhoF + alphaS*(rhoS - rhoF);
    rhoBody == rho - rhoF;
    contact = pos(alphaS - phiContact);

    #include "updatePermeability.H"

    Info<< "Solid volume = " << fvc::domainIntegrate(alphaS).value()
        << "  Min(alpha.solid) = " << gMin(alphaS.primitiveField())
        << "  Max(alpha.solid) = " << gMax(alphaS.primitiveField())
        << endl;
}
