/*---------------------------------------------------------------------------*\
    slumplab: slumpCfdDemFoam
\*---------------------------------------------------------------------------*/

#include "pressureGradientForce.H"
#include "addToRunTimeSelectionTable.H"

// * * * * * * * * * * * * * * Static Data Members * * * * * * * * * * * * * //

namespace Foam
{
namespace couplingForces
{
    defineTypeNameAndDebug(pressureGradient, 0);
    addToRunTimeSelectionTable(couplingForce, pressureGradient, dictionary);
}
}


// * * * * * * * * * * * * * * * * Constructors  * * * * * * * * * * * * * * //

Foam::couplingForces::pressureGradient::pressureGradient
(
    const dictionary& dict,
    const scalar rho,
    const vector& g
)
:
    couplingForce(dict, typeName, rho, g)
{}


// * * * * * * * * * * * * * * * Member Functions  * * * * * * * * * * * * * //

Foam::vector Foam::couplingForces::pressureGradient::explicitForce
(
    const grainState& grain
) const
{
    // grad p_t/rho = grad p + g - a, with g_ = g - a
    return -(grain.volume*rho_*(grain.gradp + g_));
}


// ************************************************************************* //
