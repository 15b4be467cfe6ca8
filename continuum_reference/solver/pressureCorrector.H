// slumplab: one pressure corrector of slumpMuIFoam and slumpMixtureFoam:
// the incremental projection (PIMPLE { projection yes; }: one per outer
// corrector, nCorrectors 1 being the scheme; projectionControl.H) or the PISO
// or SIMPLEC corrector of pEqn.H
if (projection)
{
    #include "pEqnProjection.H"
}
else
{
    #include "pEqn.H"
}
