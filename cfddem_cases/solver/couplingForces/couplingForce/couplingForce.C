/*---------------------------------------------------------------------------*\
    slumplab: slumpCfdDemFoam
\*---------------------------------------------------------------------------*/

#include "couplingForce.H"

// * * * * * * * * * * * * * * Static Data Members * * * * * * * * * * * * * //

namespace Foam
{
    defineTypeNameAndDebug(couplingForce, 0);
    defineRunTimeSelectionTable(couplingForce, dictionary);
}


// * * * * * * * * * * * * * * * * Constructors  * * * * * * * * * * * * * * //

Foam::couplingForce::couplingForce
(
    const dictionary& dict,
    const word& type,
    const scalar rho,
    const vector& g
)
:
    coeffs_(dict.optionalSubDict(type + "Coeffs")),
    rho_(rho),
    g_(g)
{}


// ************************************************************************* //
