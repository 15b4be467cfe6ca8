// slumpMuIFoam, slumpMixtureFoam: PIMPLE { hydrostaticStart yes; }: p_rgh at
// the start from the balance of pressure and gravity at the faces at rest,
//     div((1/rho)_f (grad(p_rgh) + ghf grad(rho) - rhoBody_f a)) = 0,
// the projection's equation with U = 0.  Why: the incremental projection
// (pEqnProjection.H) corrects the predictor by the pressure's increment over
// a step; from p_rgh = 0 the first increment is the whole weight, and its
// splitting error (the predictor met it through the viscosity, the
// projection through deltaT/rho) leaves a cell velocity that no later step
// removes but viscous decay.  PISO's correctors converge within the first
// step and do not need it.  In a layer uniform sideways this is the
// hydrostatic p_rgh, and the contact pressure below is the buoyant weight from
// the first step; in a collapse it is the potential-flow pressure of the
// column at rest.
//
// Only from a mixture at rest (a restart with U != 0 keeps its own p_rgh).  The
// meshes are orthogonal blocks: one solve, no non-orthogonal correctors.
const bool hydrostaticStart
(
    pimple.dict().lookupOrDefault<Switch>("hydrostaticStart", false)
);
if (hydrostaticStart && gMax(mag(U)().primitiveField()) > 0)
{
    Info<< "hydrostaticStart: skipped, U is not at rest at t = "
        << runTime.timeName() << endl;
}
else if (hydrostaticStart)
{
    const surfaceScalarField rAUf("rAUf", fvc::interpolate(1.0/rho));
    #include "gravityForceFlux.H"
    const surfaceScalarField phig("phig", rAUf*gravityForcef);
    constrainPressure(p_rgh, U, phig, rAUf);

    fvScalarMatrix p_rghEqn
    (
        fvm::laplacian(rAUf, p_rgh) == fvc::div(phig)
    );
    p_rghEqn.setReference(pRefCell, getRefCellValue(p_rgh, pRefCell));
    p_rghEqn.solve(mesh.solver(p_rgh.select(true)));

    #include "pRefCorrect.H"

    Info<< "hydrostaticStart: p_rgh from "
        << gMin(p_rgh.primitiveField()) << " to "
        << gMax(p_rgh.primitiveField()) << " Pa" << endl;
}
