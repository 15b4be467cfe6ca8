// slumpMuIFoam: mu(I) viscosity from the latest velocity and pressure
{
    gammaDot = Foam::sqrt(scalar(2))*mag(symm(fvc::grad(U)));
    pGranular =
        max(p_rgh + (rho - rho2)*gh, dimensionedScalar(dimPressure, Zero));

    rheology->correct(gammaDot, pGranular, inertialNumber, etaGranular);

    const volScalarField alphac(min(max(alpha1, scalar(0)), scalar(1)));
    muEff = alphac*etaGranular + (1.0 - alphac)*muAmbient;
}
