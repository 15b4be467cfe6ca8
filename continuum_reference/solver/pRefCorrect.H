// slumpMuIFoam, slumpMixtureFoam: p from p_rgh after a pressure solve (pEqn.H, pEqnProjection.H),
// pinned to pRefValue where the pressure has no fixed-value boundary
p == p_rgh + rho*gh;

if (p_rgh.needReference())
{
    p += dimensionedScalar
    (
        "p", p.dimensions(), pRefValue - getRefCellValue(p, pRefCell)
    );
    p_rgh = p - rho*gh;
}
