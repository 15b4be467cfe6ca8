/*---------------------------------------------------------------------------*\
    slumplab: slumpCfdDemFoam
\*---------------------------------------------------------------------------*/

#include "Gidaspow.H"
#include "addToRunTimeSelectionTable.H"
#include "mathematicalConstants.H"

// * * * * * * * * * * * * * * Static Data Members * * * * * * * * * * * * * //

namespace Foam
{
namespace dragModels
{
    defineTypeNameAndDebug(Gidaspow, 0);
    addToRunTimeSelectionTable(dragModel, Gidaspow, dictionary);
}
}


// * * * * * * * * * * * * * * * * Constructors  * * * * * * * * * * * * * * //

Foam::dragModels::Gidaspow::Gidaspow(const dictionary& dict)
:
    dragModel(dict, typeName)
{}


// * * * * * * * * * * * * * * * Member Functions  * * * * * * * * * * * * * //

Foam::scalar Foam::dragModels::Gidaspow::beta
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
    const scalar Vp = pi*d*d*d/6.0;
    if (eps < 0.8)
    {
        return Vp*(150.0*phi*mu/(eps*d*d) + 1.75*rho*magUr/d);
    }
    const scalar Res = eps*rho*magUr*d/mu;
    // beta = 3 pi mu d eps^-2.65 (1 + 0.15 Re_s^0.687): C_d |u_r| written out
    return
        3.0*pi*mu*d*Foam::pow(eps, -2.65)
       *(1.0 + 0.15*Foam::pow(Res, 0.687));
}


// ************************************************************************* //
