// slumpMixtureFoam: the excess pore pressure.  The skeleton changes volume
// by dilatancy and by its compressibility, div(us) = gammaDot tan(psi)
// - mv Dps/Dt, and by Darcy div(us) = div((k/etaF) grad pe); with
// ps = sigmaBar - pe:
//     mv Dpe/Dt - div((k/etaF) grad pe) = mv DsigmaBar/Dt - gammaDot tan(psi),
// D/Dt following the grains.  Without contacts pe = sigmaBar (the liquid
// carries everything), held by a penalty.  The dilatancy source is linearised
// in pe about the last iterate (Newton on tan(psi)(J(sigmaBar - pe))).  Walls: zero gradient
// (impermeable); an open boundary: pe = sigmaBar there (the case's BC).
{
    // The load from this iteration's pressure: its change over the step is
    // the loading of the skeleton
    sigmaBar = p_rgh + (rho - rhoF)*gh;

    const surfaceScalarField kf(faceKByEta());
    const surfaceScalarField phiUs(grainFlux());
    const volScalarField divUs(fvc::div(phiUs));

    if (firstStep && initialExcess == "undrained")
    {
        // the load on the liquid at t = 0, also the old time of the storage
        pe = sigmaBar;
        pe.correctBoundaryConditions();
        pe.oldTime() = pe;
    }

    // The penalty: penaltyFactor times the cell's diffusion rate with its
    // phi floored at 0.1.  Not the clear liquid's own k (phi 0.01), which is
    // 10^4-10^5 times the pile's: its rows would then set the solver's
    // residual norm and leave the pile's rows unconverged (measured:
    // Terzaghi's basal pe 16 % high at T = 0.5)
    const volScalarField penalty
    (
        "penalty",
        penaltyFactor*(1.0 - contact)*kOverEta(0.1)/cellArea
    );

    // The loading of the skeleton: zero in the first step (see createFields)
    // and in uncoupled consolidation (createFields: Terzaghi's assumption of
    // a constant total stress)
    const volScalarField loading
    (
        "loading",
        (firstStep || !coupledConsolidation)
      ? volScalarField::New
        (
            "zeroLoading", mesh, dimensionedScalar(dimPressure/dimTime, Zero)
        )
      : (
            fvc::ddt(sigmaBar) + fvc::div(phiUs, sigmaBar, "div(phiUs,p)")
          - divUs*sigmaBar
        )
    );

    // The skeleton's storage mv acts only where there are contacts
    const volScalarField mvc("mvc", mv*contact);

    fvScalarMatrix peEqn
    (
        fvm::ddt(mvc, pe)
      + fvm::div(fvc::interpolate(mvc)*phiUs, pe, "div(phiUs,p)")
      - fvm::Sp(mvc*divUs, pe)
      - fvm::laplacian(kf, pe)
     ==
        mvc*loading
      - contact*gammaDot*(tanPsi - dTanPsiDpe*pe)
      - fvm::Sp(contact*gammaDot*dTanPsiDpe, pe)
      + penalty*sigmaBar
      - fvm::Sp(penalty, pe)
    );

    peEqn.solve();

    ps = contact*max(sigmaBar - pe, dimensionedScalar(dimPressure, Zero));

    if (pimple.finalIter())
    {
        firstStep = false;
    }
}
