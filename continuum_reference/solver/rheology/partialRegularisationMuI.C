/*---------------------------------------------------------------------------*\
    slumplab: slumpMuIFoam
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
    granularRheology(dict, typeName, d, rhoS, rhoBulk, g),
    alpha_("alpha", dimless, 1.9, coeffs_),
    IN_("IN", dimless, -1, coeffs_),
    A_(0)
{
    if (IN_.value() <= 0)
    {
        // Switch over where plain mu(I) stops being well posed
        IN_.value() = window(true).first();
    }
    if (!(IN_.value() > 0 && alpha_.value() > 0))
    {
        FatalIOErrorInFunction(coeffs_)
            << "need IN > 0 and alpha > 0; got IN " << IN_.value()
            << ", alpha " << alpha_.value() << exit(FatalIOError);
    }
    A_ = IN_.value()*exp(alpha_.value()/sqr(muJop(IN_.value())));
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
    if (I >= IN_.value())
    {
        return muJop(I);
    }
    if (I <= 0)
    {
        return 0;
    }
    return sqrt(alpha_.value()/log(A_/I));
}


void Foam::granularRheologies::partialRegularisationMuI::writeInfo
(
    Ostream& os
) const
{
    granularRheology::writeInfo(os);
    os  << "slumpMuIFoam alpha " << alpha_.value() << nl
        << "slumpMuIFoam IN " << IN_.value() << nl
        << "slumpMuIFoam A " << A_ << endl;
}


// ************************************************************************* //
