// Fluid momentum (set II of Zhou et al. 2010, kinematic, hydrostatic part
// of the pressure taken out):
//   d(eps U)/dt + div(eps phi U) - div(nuEps (grad U + grad U^T))
//     = -eps grad p + eps a - Kf U + KfUs
// with nuEps = eps nu (or a suspension viscosity: suspensionViscosity in
// couplingProperties), the drag sink -Kf U implicit (semi-implicit momentum exchange) and
// eps a the imposed mean pressure gradient (fluidAcceleration), and
// bedReaction the reaction of the grains' bed stabilisation over the last
// interval (zero without it).  eps a is a
// source of UEqn, not of the predictor's right-hand side only, so that it
// is part of UEqn.H() and so of the flux the pressure equation corrects.

fvVectorMatrix UEqn
(
    fvm::ddt(eps, U)
  + fvm::div(epsPhi, U)
  - fvm::laplacian(nuEps, U)
  - fvc::div(nuEps*dev2(T(fvc::grad(U))))
  + fvm::Sp(Kf, U)
 ==
    KfUs + eps*fluidAcceleration + bedReaction
);

UEqn.relax();

if (piso.momentumPredictor())
{
    solve(UEqn == -eps*fvc::grad(p));
}
