// slumplab: gravity through the density gradient plus the explicit body force,
// at the faces (a force per face, [N]) - the force the pressure correctors
// (pEqn.H, pEqnProjection.H) and the hydrostatic start
// (hydrostaticStart.H) balance p_rgh against
const surfaceScalarField gravityForcef
(
    "gravityForcef",
    - ghf*fvc::snGrad(rho)*mesh.magSf()
  + fvc::interpolate(rhoBody)*(bodyAcceleration & mesh.Sf())
);
