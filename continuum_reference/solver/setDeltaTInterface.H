// slumpMuIFoam: adjust the time step to both maxCo (all cells) and
// maxAlphaCo (interface cells); decrease at once, increase by at most 20 %
// per step (as OpenFOAM's setDeltaT.H).  With maxAlphaCo = maxCo the step is
// that of setDeltaT.H, since the interface cells are a subset of all cells.
if (adjustTimeStep)
{
    const scalar maxDeltaTFact =
        min(maxCo/(CoNum + SMALL), maxAlphaCo/(alphaCoNum + SMALL));
    const scalar deltaTFact =
        min(min(maxDeltaTFact, 1.0 + 0.1*maxDeltaTFact), 1.2);

    runTime.setDeltaT
    (
        min(deltaTFact*runTime.deltaTValue(), maxDeltaT)
    );

    Info<< "deltaT = " << runTime.deltaTValue() << endl;
}
