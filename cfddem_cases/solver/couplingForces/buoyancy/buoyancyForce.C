/*---------------------------------------------------------------------------*\
    slumplab: slumpCfdDemFoam
\*---------------------------------------------------------------------------*/

#include "buoyancyForce.H"
#include "addToRunTimeSelectionTable.H"

// * * * * * * * * * * * * * * Static Data Members * * * * * * * * * * * * * //

namespace Foam
{
namespace couplingForces
{
    defineTypeNameAndDebug(buoyancy, 0);
    addToRunTimeSelectionTable(couplingForce, buoyancy, dictionary);
}
}


// * * * * * * * * * * * * * * * * Constructors  * * * * * * * * * * * * * * //

Foam::couplingForces::buoyancy::buoyancy
(
    const dictionary& dict,
    const scalar rho,
    const vector& g
)
:
    couplingForce(dict, typeName, rho, g)
{}


// * * * * * * * * * * * * * * * Member Functions  * * * * * * * * * * * * * //

Foam::vector Foam::couplingForces::buoyancy::explicitForce
(
    const grainState& grain
) const
{
    // g_ is g - a: an imposed mean gradient pushes the grain like the fluid
    return -(grain.volume*rho_*g_);
}


// ************************************************************************* //
