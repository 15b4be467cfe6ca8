/*---------------------------------------------------------------------------*\
  slumplab: continuum reference (issue 6)
\*---------------------------------------------------------------------------*/

#include "partialRegularisationMuI.H"
#include "addToRunTimeSelectionTable.H"

// * * * * * * * * * * * * * * Static Data Members * * * * * * * * * * * * * //

namespace Foam
{
namespace granularRheologies
{
    defineTypeNameAndDebug(partialRegularisationMuI, 0);
    addToRunTimeSelectionTable(granularRheology, partialRegularisationMuI, dictionary);
}
}


// * * * * * * * * * * * * * * * * Constructors  * * * * * * * * * * * * * * //

Foam::granularRheologies::partialRegularisationMuI::partialRegularisationMuI
(
    const dictionary& dict,
    const scalar d,
    const scalar rhoS,
    const scalar rhoBulk,
    const scalar g
)
:
    granularRheology(dict, d, rhoS, rhoBulk, g),
    alpha_(dict.lookupOrDefault<scalar>("alpha", 1.9)),
    IN_(dict.lookupOrDefault<scalar>("IN", -1)),
    A_(0)
{
    if (IN_ <= 0)
    {
        // Switch over where plain mu(I) stops being well posed
        IN_ = window(true).first();
    }
    if (!(IN_ > 0 && alpha_ > 0))
    {
        FatalIOErrorInFunction(dict)
            << "need IN > 0 and alpha > 0; got IN " << IN_
            << ", alpha " << alpha_ << exit(FatalIOError);
    }
    A_ = IN_*exp(alpha_/sqr(muJop(IN_)));
}


// * * * * * * * * * * * * * * * Member Functions  * * * * * * * * * * * * * //

Foam::scalar Foam::granularRheologies::partialRegularisationMuI::eta
(
    const scalar gammaDot,
    const scalar p
) const
{
    return clip(etaRaw(gammaDot, p));
}


Foam::scalar Foam::granularRheologies::partialRegularisationMuI::mu
(
    const scalar I
) const
{
    if (I >= IN_)
    {
        return muJop(I);
    }
    if (I <= 0)
    {
        return 0;
    }
    return sqrt(alpha_/log(A_/I));
}


void Foam::granularRheologies::partialRegularisationMuI::writeInfo
(
    Ostream& os
) const
{
    granularRheology::writeInfo(os);
    os  << "slumpMuIFoam alpha " << alpha_ << nl
        << "slumpMuIFoam IN " << IN_ << nl
        << "slumpMuIFoam A " << A_ << endl;
}

// ************************************************************************* //
