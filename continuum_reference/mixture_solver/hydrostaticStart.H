// slumpMixtureFoam: PIMPLE { hydrostaticStart yes; }: p_rgh at the start from
// the balance of pressure and gravity at the faces with the mixture at rest,
//     div((1/rho)_f (grad(p_rgh) + ghf grad(rho) - rhoBody_f a)) = 0,
// the projection's equation with U = 0.  Why: the incremental projection
// (pEqnProjection.H) corrects the predictor by the pressure's increment over
// a step; from p_rgh = 0 the first increment is the whole weight, and its
// splitting error (the predictor met it through the viscosity, the
// projection through deltaT/rho) leaves a cell velocity that no later step
// removes but viscous decay.  PISO's correctors converge within the first
// step and do not need it.  The contact pressure below is then the buoyant
// weight from the first step.
if (pimple.dict().lookupOrDefault<Switch>("hydrostaticStart", false))
{
    const surfaceScalarField rAUf("rAUf", fvc::interpolate(1.0/rho));
    const surfaceScalarField phig
    (
        "phig",
        rAUf
       *(
          - ghf*fvc::snGrad(rho)*mesh.magSf()
          + fvc::interpolate(rhoBody)*(bodyAcceleration & mesh.Sf())
        )
    );
    constrainPressure(p_rgh, U, phig, rAUf);

    fvScalarMatrix p_rghEqn
    (
        fvm::laplacian(rAUf, p_rgh) == fvc::div(phig)
    );
    p_rghEqn.setReference(pRefCell, getRefCellValue(p_rgh, pRefCell));
    p_rghEqn.solve(mesh.solver(p_rgh.select(true)));

    #include "pRefCorrect.H"

    Info<< "slumpMixtureFoam hydrostaticStart: p_rgh from "
        << gMin(p_rgh.primitiveField()) << " to "
        << gMax(p_rgh.primitiveField()) << " Pa" << endl;
}
