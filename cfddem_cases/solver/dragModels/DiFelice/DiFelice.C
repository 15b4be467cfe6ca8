/*---------------------------------------------------------------------------*\
    slumplab: slumpCfdDemFoam
\*---------------------------------------------------------------------------*/

#include "DiFelice.H"
#include "addToRunTimeSelectionTable.H"
#include "mathematicalConstants.H"

// * * * * * * * * * * * * * * Static Data Members * * * * * * * * * * * * * //

namespace Foam
{
namespace dragModels
{
    defineTypeNameAndDebug(DiFelice, 0);
    addToRunTimeSelectionTable(dragModel, DiFelice, dictionary);
}
}


// * * * * * * * * * * * * * * * * Constructors  * * * * * * * * * * * * * * //

Foam::dragModels::DiFelice::DiFelice(const dictionary& dict)
:
    dragModel(dict, typeName)
{}


// * * * * * * * * * * * * * * * Member Functions  * * * * * * * * * * * * * //

Foam::scalar Foam::dragModels::DiFelice::beta
(
    const scalar eps,
    const scalar magUr,
    const scalar d,
    const scalar rho,
    const scalar mu
) const
{
    using constant::mathematical::pi;
    const scalar Re = eps*rho*magUr*d/mu;
    // log10 needs Re > 0; at Re -> 0 the exponential vanishes anyway
    const scalar lg = Foam::log10(Foam::max(Re, 1e-30));
    const scalar chi = 3.7 - 0.65*Foam::exp(-0.5*Foam::sqr(1.5 - lg));
    return
        0.125*pi*mu*d*Foam::pow(eps, 1.0 - chi)
       *Foam::sqr(0.63*Foam::sqrt(Re) + 4.8);
}


// ************************************************************************* //
