/*---------------------------------------------------------------------------*\
    slumplab: slumpCfdDemFoam
\*---------------------------------------------------------------------------*/

#include "viscousStressForce.H"
#include "addToRunTimeSelectionTable.H"

// * * * * * * * * * * * * * * Static Data Members * * * * * * * * * * * * * //

namespace Foam
{
namespace couplingForces
{
    defineTypeNameAndDebug(viscousStress, 0);
    addToRunTimeSelectionTable(couplingForce, viscousStress, dictionary);
}
}


// * * * * * * * * * * * * * * * * Constructors  * * * * * * * * * * * * * * //

Foam::couplingForces::viscousStress::viscousStress
(
    const dictionary& dict,
    const scalar rho,
    const vector& g
)
:
    couplingForce(dict, typeName, rho, g)
{}


// * * * * * * * * * * * * * * * Member Functions  * * * * * * * * * * * * * //

Foam::vector Foam::couplingForces::viscousStress::explicitForce
(
    const grainState& grain
) const
{
    return grain.volume*rho_*grain.divTau;
}


// ************************************************************************* //
