/*---------------------------------------------------------------------------*\
    slumplab: slumpCfdDemFoam

Class
    Foam::couplingForces::buoyancy

Description
    The buoyancy of the grain as an explicit force,
        F_e = -rho V (g - a),
    with a the imposed fluid acceleration (fluidAcceleration of
    couplingProperties, zero by default; g_ holds g - a): the grain feels
    the uniform part of the total-pressure gradient, hydrostatic and imposed,
    for runs without Foam::couplingForces::pressureGradient, which carries
    it already (the two cannot be combined).

Usage
    In constant/couplingProperties (the model has no coefficients):
    \verbatim
    forceModels (buoyancy viscousStress);
    \endverbatim

See also
    Foam::couplingForce
    Foam::couplingForces::pressureGradient

SourceFiles
    buoyancyForce.C

\*---------------------------------------------------------------------------*/

#ifndef couplingForces_buoyancy_H
#define couplingForces_buoyancy_H

#include "couplingForce.H"

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

namespace Foam
{
namespace couplingForces
{

/*---------------------------------------------------------------------------*\
                         Class buoyancy Declaration
\*---------------------------------------------------------------------------*/

class buoyancy
:
    public couplingForce
{
public:

    //- Runtime type information
    TypeName("buoyancy");


    // Constructors

        //- Construct from the coupling dictionary, fluid density, gravity
        buoyancy
        (
            const dictionary& dict,
            const scalar rho,
            const vector& g
        );


    //- Destructor
    virtual ~buoyancy() = default;


    // Member Functions

        //- This is the buoyancy
        virtual bool buoyant() const
        {
            return true;
        }

        //- -rho V (g - a)
        virtual vector explicitForce(const grainState& grain) const;
};


// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

} // End namespace couplingForces
} // End namespace Foam

#endif

// ************************************************************************* //
