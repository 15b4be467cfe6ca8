/*---------------------------------------------------------------------------*\
    slumplab: slumpCfdDemFoam

Class
    Foam::dragModels::Beetstra

Description
    Beetstra, van der Hoef & Kuipers (2007), AIChE J. 53, 489:
        F_d = 3 pi mu d U_s F(phi, Re),  U_s = eps |u_r| (superficial slip),
        F = 10 phi/eps^2 + eps^2 (1 + 1.5 sqrt(phi))
          + 0.413 Re/(24 eps^2)
           *(1/eps + 3 eps phi + 8.4 Re^-0.343)/(1 + 10^(3 phi) Re^-(1+4 phi)/2),
        phi = 1 - eps, Re = eps rho |u_r| d/mu;  beta = 3 pi mu d eps F.

Usage
    In constant/couplingProperties (the model has no coefficients):
    \verbatim
    dragModel       Beetstra;
    \endverbatim

See also
    Foam::dragModel

SourceFiles
    Beetstra.C

\*---------------------------------------------------------------------------*/

#ifndef Beetstra_H
#define Beetstra_H

#include "dragModel.H"

namespace Foam
{
namespace dragModels
{

class Beetstra
:
    public dragModel
{
public:

    //- Runtime type information
    TypeName("Beetstra");


    // Constructors

        //- Construct from the coupling dictionary
        Beetstra(const dictionary& dict);


    //- Destructor
    virtual ~Beetstra() = default;


    // Member Functions

        //- Drag coefficient beta [kg/s]
        virtual scalar beta
        (
            const scalar eps,
            const scalar magUr,
            const scalar d,
            const scalar rho,
            const scalar mu
        ) const;
};


} // End namespace dragModels
} // End namespace Foam

#endif

// ************************************************************************* //
