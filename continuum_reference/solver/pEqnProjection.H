// slumpMuIFoam, slumpMixtureFoam: incremental pressure-correction projection (PIMPLE
// { projection yes; nCorrectors 1; }), after the momentum predictor.
//
// Why: in the granular phase the momentum matrix is dominated by the mu(I)
// viscosity (eta/dx^2 is 10 to 10^5 times rho/deltaT).  The PISO corrector's
// coefficient 1/A is then the viscous compliance dx^2/eta: it removes a
// divergence with a pressure far too large for smooth modes, which the
// further correctors must take back (3 outer x 6 correctors per step).  Here
// the predictor U* is implicit in the whole viscosity, and the projection uses
// the inertial compliance deltaT/rho, whose stability does not depend on the
// viscosity (the incremental pressure-correction scheme; Guermond, Minev &
// Shen 2006, Comput. Methods Appl. Mech. Engrg. 195):
//     U = U* - (deltaT/rho) grad(p_rgh - p_rgh*),  div(U) = 0.
// Gravity through the density gradient and the body force enter at the faces
// as in pEqn.H, so a hydrostatic state is a fixed point.  With one outer
// corrector the viscosity lags by a step, as in PISO.
{
    // The inertial compliance deltaT/rho at the cells and faces
    const volScalarField rAU("rAU", runTime.deltaT()/rho);
    const surfaceScalarField rAUf("rAUf", fvc::interpolate(rAU));

    // Gravity and the body force at the faces; with the predictor's pressure
    // p_rgh* they are the force the predictor was solved with
    #include "gravityForceFlux.H"
    const surfaceScalarField& phig = gravityForcef;

    // U* less (deltaT/rho) times the predictor's force (reconstructed from the
    // faces, as the predictor had it); the new force is added back at the faces.
    // The predictor answered that force through the viscous operator, not
    // deltaT/rho: a splitting error that vanishes at steady state and grows
    // with eta deltaT/(rho dx^2)
    volVectorField HbyA
    (
        constrainHbyA
        (
            U - rAU*fvc::reconstruct(phig - fvc::snGrad(p_rgh)*mesh.magSf()),
            U,
            p_rgh
        )
    );
    surfaceScalarField phiHbyA
    (
        "phiHbyA",
        fvc::flux(HbyA)
      + fvc::interpolate(rho*rAU)*fvc::ddtCorr(U, phi)
      + rAUf*phig
    );

    if (p_rgh.needReference())
    {
        adjustPhi(phiHbyA, U, p_rgh);
    }

    constrainPressure(p_rgh, U, phiHbyA, rAUf);

    while (pimple.correctNonOrthogonal())
    {
        fvScalarMatrix p_rghEqn
        (
            fvm::laplacian(rAUf, p_rgh) == fvc::div(phiHbyA)
        );

        p_rghEqn.setReference(pRefCell, getRefCellValue(p_rgh, pRefCell));

        p_rghEqn.solve(mesh.solver(p_rgh.select(pimple.finalInnerIter())));

        if (pimple.finalNonOrthogonalIter())
        {
            phi = phiHbyA - p_rghEqn.flux();

            U = HbyA + rAU*fvc::reconstruct((rAUf*phig - p_rghEqn.flux())/rAUf);
            U.correctBoundaryConditions();
        }
    }

    #include "continuityErrs.H"

    #include "pRefCorrect.H"
}
