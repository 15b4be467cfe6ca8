/*---------------------------------------------------------------------------*\
    slumplab: slumpCfdDemFoam
\*---------------------------------------------------------------------------*/

#include "DiFeliceBeetstra.H"
#include "addToRunTimeSelectionTable.H"

// * * * * * * * * * * * * * * Static Data Members * * * * * * * * * * * * * //

namespace Foam
{
namespace dragModels
{
    defineTypeNameAndDebug(DiFeliceBeetstra, 0);
    addToRunTimeSelectionTable(dragModel, DiFeliceBeetstra, dictionary);
}
}


// * * * * * * * * * * * * * * * * Constructors  * * * * * * * * * * * * * * //

Foam::dragModels::DiFeliceBeetstra::DiFeliceBeetstra(const dictionary& dict)
:
    dragModel(dict, typeName),
    suspension_(dict),
    bed_(dict),
    phiLow_(coeffs_.lookupOrDefault<scalar>("phiLow", 0.50)),
    phiHigh_(coeffs_.lookupOrDefault<scalar>("phiHigh", 0.55))
{
    if (!(phiLow_ >= 0 && phiHigh_ > phiLow_ && phiHigh_ < 1))
    {
        FatalErrorInFunction
            << "DiFeliceBeetstraCoeffs needs 0 <= phiLow < phiHigh < 1 (got phiLow "
            << phiLow_ << ", phiHigh " << phiHigh_ << ")"
            << exit(FatalError);
    }
    Info<< "    drag DiFeliceBeetstra: Di Felice below phi " << phiLow_
        << ", Beetstra above " << phiHigh_ << endl;
}


// * * * * * * * * * * * * * * * Member Functions  * * * * * * * * * * * * * //

Foam::scalar Foam::dragModels::DiFeliceBeetstra::weight
(
    const scalar phi
) const
{
    const scalar s =
        Foam::min(Foam::max((phi - phiLow_)/(phiHigh_ - phiLow_), scalar(0)), scalar(1));
    return s*s*(3.0 - 2.0*s);
}


Foam::scalar Foam::dragModels::DiFeliceBeetstra::beta
(
    const scalar eps,
    const scalar magUr,
    const scalar d,
    const scalar rho,
    const scalar mu
) const
{
    const scalar w = weight(1.0 - eps);
    // Each law only where its weight is nonzero (Beetstra's Re floor and
    // Di Felice's log10 are then never evaluated for nothing)
    scalar b = 0;
    if (w < 1)
    {
        b += (1 - w)*suspension_.beta(eps, magUr, d, rho, mu);
    }
    if (w > 0)
    {
        b += w*bed_.beta(eps, magUr, d, rho, mu);
    }
    return b;
}


// ************************************************************************* //
