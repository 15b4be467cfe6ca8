// slumpMixtureFoam: the contact pressure, the viscous number, the dilatancy
// angle and the mixture viscosity from the latest velocity and pressures
{
    const dimensionedScalar pSmall("pSmall", dimPressure, 1e-6);
    const dimensionedScalar gSmall("gSmall", dimless/dimTime, 1e-12);

    gammaDot = Foam::sqrt(scalar(2))*mag(symm(fvc::grad(U)));
    sigmaBar = p_rgh + (rho - rhoF)*gh;
    ps = contact*max(sigmaBar - pe, dimensionedScalar(dimPressure, Zero));

    viscousNumber = etaF*gammaDot/max(ps, pSmall);

    // phiEq(J) = phiC/(1 + b J^1/2) (Boyer et al. 2011 with b = 1);
    // tan(psi) = K (phi - phiEq) (Pailha & Pouliquen 2009).  Its J is
    // etaF gammaDot/(ps + psMin): psMin (about one grain layer's buoyant
    // weight) keeps phiEq and d tan(psi)/d pe finite in a liquefied cell
    // (ps = 0).  mu(J) needs no floor: its stress mu ps vanishes there anyway
    const volScalarField Jdil(etaF*gammaDot/(ps + psMin + pSmall));
    const volScalarField phiEq(phiC/(1.0 + phiEqB*sqrt(Jdil)));
    tanPsi = contact*dilatancyK*(alphaS - phiEq);

    // d tan(psi)/d pe at fixed sigmaBar (ps = sigmaBar - pe):
    //     K phiC b J^1/2 / (2 (ps + psMin) (1 + b J^1/2)^2) >= 0.
    // The pore-pressure equation takes the dilatancy source implicitly with it
    // (excessPressureEqn.H): on a nearly rigid skeleton pe answers tan(psi) at
    // once, and tan(psi) answers pe through J, so a lagged source overshoots
    // (measured: |pe| 15 times the overburden at the surface of a 2-D
    // collapse).  tan(psi) is concave in pe with its steepest slope at ps = 0,
    // so a liquefied cell (ps clipped to 0) takes that slope: the step is then
    // short of the root, never past it.
    dTanPsiDpe = contact*dilatancyK*phiC*phiEqB*sqrt(Jdil)
       /((2.0*(ps + psMin + pSmall))*sqr(1.0 + phiEqB*sqrt(Jdil)));

    const volScalarField muJ
    (
        mu1 + (mu2 - mu1)/(1.0 + J0/max(viscousNumber, dimensionedScalar("Jsmall", dimless, 1e-30)))
    );
    const volScalarField muFriction(max(muJ + tanPsi, scalar(0)));

    muEff = etaF + contact*min(muFriction*ps/max(gammaDot, gSmall), etaMax);
}
