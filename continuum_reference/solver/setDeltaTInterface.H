// slumpMuIFoam: adjust the time step to maxCo (granular cells), maxAmbientCo
// (ambient cells) and maxAlphaCo (interface cells); decrease at once,
// increase by at most 20 % per step (as OpenFOAM's setDeltaT.H).  With
// maxAlphaCo = maxAmbientCo = maxCo the step is that of setDeltaT.H, since
// the three sets of cells make up all cells.
if (adjustTimeStep)
{
    const scalar maxDeltaTFact =
        min
        (
            min(maxCo/(granularCoNum + SMALL), maxAmbientCo/(ambientCoNum + SMALL)),
            maxAlphaCo/(alphaCoNum + SMALL)
        );
    const scalar deltaTFact =
        min(min(maxDeltaTFact, 1.0 + 0.1*maxDeltaTFact), 1.2);

    runTime.setDeltaT
    (
        min(deltaTFact*runTime.deltaTValue(), maxDeltaT)
    );

    Info<< "deltaT = " << runTime.deltaTValue() << endl;
}
