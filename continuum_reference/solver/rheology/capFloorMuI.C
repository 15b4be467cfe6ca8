/*---------------------------------------------------------------------------*\
    slumplab: slumpMuIFoam
\*---------------------------------------------------------------------------*/

#include "capFloorMuI.H"
#include "addToRunTimeSelectionTable.H"

// * * * * * * * * * * * * * * Static Data Members * * * * * * * * * * * * * //

namespace Foam
{
namespace granularRheologies
{
    defineTypeNameAndDebug(capFloorMuI, 0);
    addToRunTimeSelectionTable(granularRheology, capFloorMuI, dictionary);
}
}


// * * * * * * * * * * * * * * * * Constructors  * * * * * * * * * * * * * * //

Foam::granularRheologies::capFloorMuI::capFloorMuI
(
    const dictionary& dict,
    const scalar d,
    const scalar rhoS,
    const scalar rhoBulk,
    const scalar g
)
:
    granularRheology(dict, typeName, d, rhoS, rhoBulk, g)
{}


// * * * * * * * * * * * * * * * Member Functions  * * * * * * * * * * * * * //

Foam::scalar Foam::granularRheologies::capFloorMuI::eta
(
    const scalar gammaDot,
    const scalar p
) const
{
    return clip(etaRaw(gammaDot, p));
}


// ************************************************************************* //
