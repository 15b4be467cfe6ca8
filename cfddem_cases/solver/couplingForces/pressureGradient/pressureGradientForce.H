/*---------------------------------------------------------------------------*\
    slumplab: slumpCfdDemFoam

Class
    Foam::couplingForces::pressureGradient

Description
    The pressure-gradient force of the total pressure
    p_t = rho (p + g.x - a.x),
        F_e = -V grad(p_t) = -rho V (grad p + g - a),
    which includes the buoyancy -rho V g of the grain (so it cannot be
    combined with Foam::couplingForces::buoyancy) and its share -rho V (-a)
    of an imposed mean pressure gradient rho a (fluidAcceleration a of
    couplingProperties, zero by default; g_ holds g - a).

Usage
    In constant/couplingProperties (the model has no coefficients):
    \verbatim
    forceModels (pressureGradient viscousStress);
    \endverbatim

See also
    Foam::couplingForce
    Foam::couplingForces::buoyancy

SourceFiles
    pressureGradientForce.C

\*---------------------------------------------------------------------------*/

#ifndef couplingForces_pressureGradient_H
#define couplingForces_pressureGradient_H

#include "couplingForce.H"

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

namespace Foam
{
namespace couplingForces
{

/*---------------------------------------------------------------------------*\
                      Class pressureGradient Declaration
\*---------------------------------------------------------------------------*/

class pressureGradient
:
    public couplingForce
{
public:

    //- Runtime type information
    TypeName("pressureGradient");


    // Constructors

        //- Construct from the coupling dictionary, fluid density, gravity
        pressureGradient
        (
            const dictionary& dict,
            const scalar rho,
            const vector& g
        );


    //- Destructor
    virtual ~pressureGradient() = default;


    // Member Functions

        //- The total pressure carries the buoyancy
        virtual bool buoyant() const
        {
            return true;
        }

        //- -rho V (grad p + g - a)
        virtual vector explicitForce(const grainState& grain) const;
};


// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

} // End namespace couplingForces
} // End namespace Foam

#endif

// ************************************************************************* //
