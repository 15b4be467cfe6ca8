// Pressure: continuity with the void fraction's rate of change,
//   d(eps)/dt + div(eps U) = 0,
// which makes pore pressure when the packing dilates or compacts.
{
    volScalarField rAU(1.0/UEqn.A());
    surfaceScalarField rAUepsf("rAUepsf", fvc::interpolate(rAU*eps));
    volVectorField HbyA(constrainHbyA(rAU*UEqn.H(), U, p));

    surfaceScalarField phiHbyA
    (
        "phiHbyA",
        fvc::flux(HbyA) + rAUepsf*fvc::ddtCorr(U, phi)
    );

    if (p.needReference())
    {
        adjustPhi(phiHbyA, U, p);
    }

    while (piso.correctNonOrthogonal())
    {
        fvScalarMatrix pEqn
        (
            fvm::laplacian(epsf*rAUepsf, p)
         ==
            fvc::div(epsf*phiHbyA) + fvc::ddt(eps)
        );

        pEqn.setReference(pRefCell, pRefValue);

        pEqn.solve(mesh.solver(p.select(piso.finalInnerIter())));

        if (piso.finalNonOrthogonalIter())
        {
            phi = phiHbyA - pEqn.flux()/epsf;
        }
    }

    U = HbyA - rAU*eps*fvc::grad(p);
    U.correctBoundaryConditions();

    epsPhi = epsf*phi;

    // Continuity of the mixture: d(eps)/dt + div(eps phi)
    const volScalarField contErr(fvc::ddt(eps) + fvc::div(epsPhi));
    const scalar sumLocal =
        runTime.deltaTValue()*mag(contErr)().weightedAverage(mesh.V()).value();
    Info<< "continuity error: sum local = " << sumLocal << endl;
}
