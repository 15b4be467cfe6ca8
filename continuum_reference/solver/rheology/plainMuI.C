/*---------------------------------------------------------------------------*\
    slumplab: slumpMuIFoam
\*---------------------------------------------------------------------------*/

#include "plainMuI.H"
#include "addToRunTimeSelectionTable.H"

// * * * * * * * * * * * * * * Static Data Members * * * * * * * * * * * * * //

namespace Foam
{
namespace granularRheologies
{
    defineTypeNameAndDebug(plainMuI, 0);
    addToRunTimeSelectionTable(granularRheology, plainMuI, dictionary);
}
}


// * * * * * * * * * * * * * * * * Constructors  * * * * * * * * * * * * * * //

Foam::granularRheologies::plainMuI::plainMuI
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

Foam::scalar Foam::granularRheologies::plainMuI::eta
(
    const scalar gammaDot,
    const scalar p
) const
{
    return etaRaw(gammaDot, p);
}


// ************************************************************************* //
