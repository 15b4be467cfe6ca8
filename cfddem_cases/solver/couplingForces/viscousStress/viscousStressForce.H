/*---------------------------------------------------------------------------*\
    slumplab: slumpCfdDemFoam

Class
    Foam::couplingForces::viscousStress

Description
    The force of the divergence of the fluid's viscous stress,
        F_e = V div(tau) = rho V div(nu (grad U + grad U^T)),
    the part of the fluid-stress force that the set-II drag leaves out
    besides the pressure gradient.

Usage
    In constant/couplingProperties (the model has no coefficients):
    \verbatim
    forceModels (pressureGradient viscousStress);
    \endverbatim

See also
    Foam::couplingForce

SourceFiles
    viscousStressForce.C

\*---------------------------------------------------------------------------*/

#ifndef couplingForces_viscousStress_H
#define couplingForces_viscousStress_H

#include "couplingForce.H"

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

namespace Foam
{
namespace couplingForces
{

/*---------------------------------------------------------------------------*\
                       Class viscousStress Declaration
\*---------------------------------------------------------------------------*/

class viscousStress
:
    public couplingForce
{
public:

    //- Runtime type information
    TypeName("viscousStress");


    // Constructors

        //- Construct from the coupling dictionary, fluid density, gravity
        viscousStress
        (
            const dictionary& dict,
            const scalar rho,
            const vector& g
        );


    //- Destructor
    virtual ~viscousStress() = default;


    // Member Functions

        //- rho V div(tau)
        virtual vector explicitForce(const grainState& grain) const;
};


// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

} // End namespace couplingForces
} // End namespace Foam

#endif

// ************************************************************************* //
