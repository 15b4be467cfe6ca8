/*---------------------------------------------------------------------------*\
    slumplab: slumpCfdDemFoam
\*---------------------------------------------------------------------------*/

#include "bedStabilisationForce.H"
#include "addToRunTimeSelectionTable.H"
#include "dimensionedScalar.H"

// * * * * * * * * * * * * * * Static Data Members * * * * * * * * * * * * * //

namespace Foam
{
namespace couplingForces
{
    defineTypeNameAndDebug(bedStabilisation, 0);
    addToRunTimeSelectionTable(couplingForce, bedStabilisation, dictionary);
}
}


// * * * * * * * * * * * * * * * * Constructors  * * * * * * * * * * * * * * //

Foam::couplingForces::bedStabilisation::bedStabilisation
(
    const dictionary& dict,
    const scalar rho,
    const vector& g
)
:
    couplingForce(dict, typeName, rho, g),
    coefficient_
    (
        dimensionedScalar("coefficient", dimless, 1, coeffs_).value()
    ),
    grainDensity_
    (
        dimensionedScalar("grainDensity", dimDensity, coeffs_).value()
    )
{
    if (coefficient_ < 0 || grainDensity_ <= 0)
    {
        FatalIOErrorInFunction(coeffs_)
            << "bedStabilisation needs coefficient >= 0 and grainDensity > 0"
            << " (the cap of the implicit coefficient at m/dt_DEM); got"
            << " coefficient " << coefficient_ << ", grainDensity "
            << grainDensity_ << exit(FatalIOError);
    }
    Info<< "    bed stabilisation: coefficient " << coefficient_
        << ", grain density " << grainDensity_ << " kg/m^3" << endl;
}


// * * * * * * * * * * * * * * * Member Functions  * * * * * * * * * * * * * //

Foam::scalar Foam::couplingForces::bedStabilisation::implicitCoefficient
(
    const grainState& grain
) const
{
    const scalar e2 = sqr(grain.eps);
    scalar Ke = coefficient_*grain.beta*(1 - e2)/e2;
    if (Ke > 0)
    {
        // Keep Ksl = beta + Ke below m/dt_DEM
        const scalar KMax = grainDensity_*grain.volume/grain.dtDem;
        Ke = min(Ke, max(KMax - grain.beta, scalar(0)));
    }
    return Ke;
}


// ************************************************************************* //
