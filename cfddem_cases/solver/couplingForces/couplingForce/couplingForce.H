/*---------------------------------------------------------------------------*\
    slumplab: slumpCfdDemFoam

Class
    Foam::couplingForce

Description
    A fluid force on the grains besides the drag, evaluated once per fluid
    step from the fluid fields interpolated to each grain.

    A model gives an explicit force F_e [N], which LIGGGHTS applies as it
    is for the whole coupling interval, and/or the coefficient K_e [kg/s]
    of an implicit force K_e (v_x - v), with v_x the grain's velocity at
    this exchange and v its current one.  LIGGGHTS receives the implicit
    parts together with the drag beta (u_f - v) as Ksl (uf - v), with
        Ksl = beta + sum K_e,   uf = (beta u_f + sum K_e v_x)/Ksl.

    The models are selected at run time by the list forceModels of
    couplingProperties; each reads its coefficients from the optional
    sub-dictionary <type>Coeffs.  At most one model may give the grains
    their buoyancy.

Usage
    In constant/couplingProperties:
    \verbatim
    forceModels
    (
        pressureGradient
        viscousStress
        bedStabilisation
    );

    bedStabilisationCoeffs
    {
        coefficient     1;
        grainDensity    2500;
    }
    \endverbatim

    \table
        Property       | Description                         | Required | Default
        forceModels    | list of the models (see See also)   | yes      |
        \<type\>Coeffs | coefficients of model \<type\>      | no       |
    \endtable

See also
    Foam::couplingForces::pressureGradient
    Foam::couplingForces::viscousStress
    Foam::couplingForces::buoyancy
    Foam::couplingForces::bedStabilisation

SourceFiles
    couplingForce.C
    couplingForceNew.C

\*---------------------------------------------------------------------------*/

#ifndef couplingForce_H
#define couplingForce_H

#include "dictionary.H"
#include "vector.H"
#include "autoPtr.H"
#include "runTimeSelectionTables.H"

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

namespace Foam
{

/*---------------------------------------------------------------------------*\
                        Class couplingForce Declaration
\*---------------------------------------------------------------------------*/

class couplingForce
{
public:

    //- What a model sees of one grain at an exchange
    struct grainState
    {
        //- Grain volume [m^3]
        scalar volume;

        //- Drag coefficient beta [kg/s]
        scalar beta;

        //- Void fraction at the grain (floored at epsMin)
        scalar eps;

        //- Grain velocity [m/s]
        vector v;

        //- Interstitial fluid velocity at the grain [m/s]
        vector Uf;

        //- Kernel average of the grains' velocity at the grain [m/s]
        //- (drag-weighted, as the fluid sees the solid; dragSlip mean)
        vector Us;

        //- Gradient of the kinematic pressure p (hydrostatic part taken
        //- out) at the grain [m/s^2]
        vector gradp;

        //- Divergence of the kinematic viscous stress at the grain [m/s^2]
        vector divTau;

        //- DEM time step, with which LIGGGHTS applies the forces [s]
        scalar dtDem;
    };


protected:

    // Protected data

        //- The model's coefficients
        const dictionary coeffs_;

        //- Fluid density [kg/m^3]
        const scalar rho_;

        //- The acceleration the uniform part of the total pressure balances,
        //  g - a [m/s^2]: gravity less the imposed fluid acceleration a
        //  (fluidAcceleration of cfdDemCoupling; zero by default), since
        //  grad p_t/rho = grad p + g - a
        const vector g_;


public:

    //- Runtime type information
    TypeName("couplingForce");


    // Declare run-time constructor selection table

        declareRunTimeSelectionTable
        (
            autoPtr,
            couplingForce,
            dictionary,
            (
                const dictionary& dict,
                const scalar rho,
                const vector& g
            ),
            (dict, rho, g)
        );


    // Constructors

        //- Construct from the coupling dictionary, the model's type name,
        //- the fluid density and g - a (gravity less the imposed fluid
        //- acceleration)
        couplingForce
        (
            const dictionary& dict,
            const word& type,
            const scalar rho,
            const vector& g
        );

        //- No copy construct
        couplingForce(const couplingForce&) = delete;

        //- No copy assignment
        void operator=(const couplingForce&) = delete;


    // Selectors

        //- Select the model modelType; coefficients from dict
        static autoPtr<couplingForce> New
        (
            const word& modelType,
            const dictionary& dict,
            const scalar rho,
            const vector& g
        );


    //- Destructor
    virtual ~couplingForce() = default;


    // Member Functions

        //- Whether the force includes the buoyancy of the grain
        virtual bool buoyant() const
        {
            return false;
        }

        //- Explicit force F_e on the grain [N]
        virtual vector explicitForce(const grainState& grain) const
        {
            return Zero;
        }

        //- Coefficient K_e [kg/s] of the implicit force K_e (v_x - v)
        virtual scalar implicitCoefficient(const grainState& grain) const
        {
            return 0;
        }
};


// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

} // End namespace Foam

#endif

// ************************************************************************* //
