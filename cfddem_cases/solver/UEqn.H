// Fluid momentum (set II of Zhou et al. 2010, kinematic, hydrostatic part
// of the pressure taken out):
//   d(eps U)/dt + div(eps phi U) - div(eps nu (grad U + grad U^T))
//     = -eps grad p - Kf U + KfUs
// with the drag sink -Kf U implicit (semi-implicit momentum exchange).

fvVectorMatrix UEqn
(
    fvm::ddt(eps, U)
  + fvm::div(epsPhi, U)
  - fvm::laplacian(eps*nu, U)
  - fvc::div(eps*nu*dev2(T(fvc::grad(U))))
  + fvm::Sp(Kf, U)
 ==
    KfUs
);

UEqn.relax();

if (piso.momentumPredictor())
{
    solve(UEqn == -eps*fvc::grad(p));
}
