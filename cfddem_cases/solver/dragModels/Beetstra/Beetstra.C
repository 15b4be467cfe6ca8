/*---------------------------------------------------------------------------*\
    slumplab: slumpCfdDemFoam
\*---------------------------------------------------------------------------*/

#include "Beetstra.H"
#include "addToRunTimeSelectionTable.H"
#include "mathematicalConstants.H"

// * * * * * * * * * * * * * * Static Data Members * * * * * * * * * * * * * //

namespace Foam
{
namespace dragModels
{
    defineTypeNameAndDebug(Beetstra, 0);
    addToRunTimeSelectionTable(dragModel, Beetstra, dictionary);
}
}


// * * * * * * * * * * * * * * * * Constructors  * * * * * * * * * * * * * * //

Foam::dragModels::Beetstra::Beetstra(const dictionary& dict)
:
    dragModel(dict, typeName)
{}


// * * * * * * * * * * * * * * * Member Functions  * * * * * * * * * * * * * //

Foam::scalar Foam::dragModels::Beetstra::beta
(
    const scalar eps,
    const scalar magUr,
    const scalar d,
    const scalar rho,
    const scalar mu
) const
{
    using constant::mathematical::pi;
    const scalar phi = 1.0 - eps;
    // The Re correction vanishes as Re^1.16 at Re -> 0; the floor only keeps
    // Re^-0.343 finite
    const scalar Re = Foam::max(eps*rho*magUr*d/mu, 1e-12);
    const scalar e2 = eps*eps;
    const scalar F =
        10.0*phi/e2 + e2*(1.0 + 1.5*Foam::sqrt(phi))
      + 0.413*Re/(24.0*e2)
       *(1.0/eps + 3.0*eps*phi + 8.4*Foam::pow(Re, -0.343))
       /(1.0 + Foam::pow(10.0, 3.0*phi)*Foam::pow(Re, -0.5*(1.0 + 4.0*phi)));
    return 3.0*pi*mu*d*eps*F;
}


// ************************************************************************* //
