// slumpMuIFoam: pressure corrector (p_rgh form)
//
// PIMPLE { consistent yes; } selects the SIMPLEC form of the corrector.  Why:
// in the granular phase the momentum matrix is dominated by the mu(I)
// viscosity (eta/dx^2 is 10 to 10^5 times rho/deltaT), so its diagonal A is
// nearly cancelled by its neighbours.  The PISO corrector U = HbyA - grad(p)/A
// then moves each cell as if its neighbours stayed put: the pressure
// correction it gets is 10 to 10^5 times too small and the corrector
// converges only over many sweeps.  SIMPLEC assumes instead that the
// neighbours move with the cell, (A - H1) U' = -grad(p'): for a viscous row
// A - H1 is the row's inertia rho/deltaT plus its wall terms, and the
// corrector becomes the inviscid projection of an incremental
// pressure-correction scheme, whose stability does not depend on the
// viscosity.  Gravity and the body force keep the coefficient 1/A, as the
// derivation gives; at rest with p* = p the flux balance is the one of the
// PISO form, so hydrostatics is unchanged.
{
    volScalarField rAU("rAU", 1.0/UEqn.A());
    surfaceScalarField rAUf("rAUf", fvc::interpolate(rAU));
    volVectorField HbyA(constrainHbyA(rAU*UEqn.H(), U, p_rgh));
    surfaceScalarField phiHbyA
    (
        "phiHbyA",
        fvc::flux(HbyA)
      + fvc::interpolate(rho*rAU)*fvc::ddtCorr(U, phi)
    );

    if (p_rgh.needReference())
    {
        adjustPhi(phiHbyA, U, p_rgh);
    }

    // Gravity through the density gradient, plus the explicit body force
    #include "gravityForceFlux.H"
    const surfaceScalarField phig(gravityForcef*rAUf);

    phiHbyA += phig;

    // The pressure equation's coefficient: 1/A (PISO) or 1/(A - H1) (SIMPLEC).
    // A - H1 is floored at half the row's inertia rho/deltaT, which it equals
    // up to wall terms (positive) and the convective row sum (small).  The
    // SIMPLEC fields exist only in that mode.
    surfaceScalarField rAtUf("rAtUf", rAUf);
    autoPtr<volScalarField> rAtUPtr;
    autoPtr<volScalarField> p_rghStarPtr;
    if (pimple.consistent())
    {
        rAtUPtr.reset
        (
            new volScalarField
            (
                "rAtU",
                1.0/max(1.0/rAU - UEqn.H1(), 0.5*rho/runTime.deltaT())
            )
        );
        rAtUf = fvc::interpolate(rAtUPtr());

        // The predictor's pressure p* enters with (1/A - 1/(A - H1))
        p_rghStarPtr.reset(new volScalarField("p_rghStar", p_rgh));
        phiHbyA += (rAtUf - rAUf)*fvc::snGrad(p_rgh)*mesh.magSf();
    }

    constrainPressure(p_rgh, U, phiHbyA, rAtUf);

    while (pimple.correctNonOrthogonal())
    {
        fvScalarMatrix p_rghEqn
        (
            fvm::laplacian(rAtUf, p_rgh) == fvc::div(phiHbyA)
        );

        p_rghEqn.setReference(pRefCell, getRefCellValue(p_rgh, pRefCell));

        p_rghEqn.solve(mesh.solver(p_rgh.select(pimple.finalInnerIter())));

        if (pimple.finalNonOrthogonalIter())
        {
            phi = phiHbyA - p_rghEqn.flux();

            p_rgh.relax();

            if (pimple.consistent())
            {
                // U = HbyA + (1/A - 1/(A - H1)) (-grad p*) + G/A - grad(p)/(A - H1):
                // cell coefficients times forces reconstructed from the faces,
                // as in the PISO form (1/A jumps by decades at the surface)
                const volScalarField& rAtU = rAtUPtr();
                U = HbyA
                  + (rAtU - rAU)*fvc::reconstruct(fvc::snGrad(p_rghStarPtr())*mesh.magSf())
                  + rAU*fvc::reconstruct(phig/rAUf)
                  - rAtU*fvc::reconstruct(p_rghEqn.flux()/rAtUf);
            }
            else
            {
                U = HbyA + rAU*fvc::reconstruct((phig - p_rghEqn.flux())/rAUf);
            }
            U.correctBoundaryConditions();
        }
    }

    #include "continuityErrs.H"

    #include "pRefCorrect.H"
}
