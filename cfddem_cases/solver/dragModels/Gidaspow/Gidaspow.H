/*---------------------------------------------------------------------------*\
    slumplab: slumpCfdDemFoam

Class
    Foam::dragModels::Gidaspow

Description
    Gidaspow (1994): Ergun (1952) below eps = 0.8, Wen & Yu (1966) above.
    Per unit volume K (u_f - v_p) with
        eps <  0.8: K = 150 phi^2 mu/(eps d^2) + 1.75 phi rho |u_r|/d,
        eps >= 0.8: K = 3/4 C_d eps phi rho |u_r|/d eps^-2.65,
                    C_d = 24/Re_s (1 + 0.15 Re_s^0.687), Re_s = eps rho |u_r| d/mu;
    per grain beta = K V_p/phi.  For a single grain (eps = 1) this is the
    Schiller-Naumann drag; in a fixed bed it gives the Ergun pressure drop.

Usage
    In constant/couplingProperties (the model has no coefficients):
    \verbatim
    dragModel       Gidaspow;
    \endverbatim

See also
    Foam::dragModel

SourceFiles
    Gidaspow.C

\*---------------------------------------------------------------------------*/

#ifndef Gidaspow_H
#define Gidaspow_H

#include "dragModel.H"

namespace Foam
{
namespace dragModels
{

class Gidaspow
:
    public dragModel
{
public:

    //- Runtime type information
    TypeName("Gidaspow");


    // Constructors

        //- Construct from the coupling dictionary
        Gidaspow(const dictionary& dict);


    //- Destructor
    virtual ~Gidaspow() = default;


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
