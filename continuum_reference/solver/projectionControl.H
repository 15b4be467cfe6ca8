// slumplab: the pressure-velocity coupling of slumpMuIFoam and slumpMixtureFoam,
// PIMPLE { projection yes; } for the incremental projection (pEqnProjection.H),
// otherwise the PISO or SIMPLEC correctors (pEqn.H).  The projection corrects
// the predictor's velocity once per outer corrector, so it needs the predictor,
// nCorrectors 1, and excludes SIMPLEC.
const Switch projection
(
    pimple.dict().lookupOrDefault<Switch>("projection", false)
);
if (projection && !pimple.momentumPredictor())
{
    FatalErrorInFunction
        << "PIMPLE projection needs momentumPredictor yes: the projection "
        << "corrects the predictor's velocity" << exit(FatalError);
}
if (projection && pimple.nCorrPISO() != 1)
{
    FatalErrorInFunction
        << "PIMPLE projection takes nCorrectors 1 (one projection per outer "
        << "corrector; more repeat it), not " << pimple.nCorrPISO()
        << exit(FatalError);
}
if (projection && pimple.consistent())
{
    FatalErrorInFunction
        << "PIMPLE: projection and consistent (SIMPLEC) exclude each other"
        << exit(FatalError);
}
