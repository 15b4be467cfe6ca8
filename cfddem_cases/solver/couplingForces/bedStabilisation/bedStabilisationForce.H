/*---------------------------------------------------------------------------*\
    slumplab: slumpCfdDemFoam

Class
    Foam::couplingForces::bedStabilisation

Description
    A deferred implicit drag that stabilises dense beds.

    In a bed, the fluid's velocity and pressure follow the grains' own
    motion: per grain a collective drag of about beta (1 - eps^2)/eps^2 (a
    one-dimensional bed on a closed base), which the explicit coupling lags
    by one fluid step; above about 0.36 eps tau that lag is unstable.  The
    model adds it as the implicit force
        K_e (v_x - v),   K_e = c beta (1 - eps^2)/eps^2,
    with v_x the grain's velocity at this exchange: it vanishes at the
    exchange and in steady flow, and damps the lagged mode in between.

    LIGGGHTS applies Ksl (uf - v) explicitly at every DEM step, which is
    stable for Ksl dt_DEM/m < 2: K_e is capped so that beta + K_e stays
    below m/dt_DEM, m = grainDensity V.

    The force's reaction: with bedStabilisationReaction yes in
    couplingProperties, the grain's impulse over the interval is
    K_e (v_x dt - dx) and cfdDemCoupling gives its opposite, K_e (dx - v_x dt),
    to the fluid step that closes the interval, so the model only moves
    momentum between the phases; without it the force acts on the grains
    alone.

Usage
    In constant/couplingProperties:
    \verbatim
    forceModels (pressureGradient viscousStress bedStabilisation);

    bedStabilisationCoeffs
    {
        coefficient     1;
        grainDensity    2500;
    }
    \endverbatim

    \table
        Property     | Description                         | Required | Default
        coefficient  | c of K_e (>= 0) [-]                 | no       | 1
        grainDensity | grain density for the cap [kg/m^3]  | yes      |
    \endtable

See also
    Foam::couplingForce

SourceFiles
    bedStabilisationForce.C

\*---------------------------------------------------------------------------*/

#ifndef couplingForces_bedStabilisation_H
#define couplingForces_bedStabilisation_H

#include "couplingForce.H"

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

namespace Foam
{
namespace couplingForces
{

/*---------------------------------------------------------------------------*\
                      Class bedStabilisation Declaration
\*---------------------------------------------------------------------------*/

class bedStabilisation
:
    public couplingForce
{
    // Private data

        //- Factor c of K_e [-]
        scalar coefficient_;

        //- Grain density [kg/m^3], for the cap of K_e at m/dt_DEM
        scalar grainDensity_;


public:

    //- Runtime type information
    TypeName("bedStabilisation");


    // Constructors

        //- Construct from the coupling dictionary, fluid density, gravity
        bedStabilisation
        (
            const dictionary& dict,
            const scalar rho,
            const vector& g
        );


    //- Destructor
    virtual ~bedStabilisation() = default;


    // Member Functions

        //- c beta (1 - eps^2)/eps^2, capped at m/dt_DEM - beta
        virtual scalar implicitCoefficient(const grainState& grain) const;
};


// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

} // End namespace couplingForces
} // End namespace Foam

#endif

// ************************************************************************* //
