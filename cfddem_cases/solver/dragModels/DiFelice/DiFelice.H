/*---------------------------------------------------------------------------*\
    slumplab: slumpCfdDemFoam

Class
    Foam::dragModels::DiFelice

Description
    Di Felice (1994), Int. J. Multiphase Flow 20, 153:
        F_d = 1/2 C_d0 rho (pi d^2/4) eps^2 |u_r| u_r eps^(-chi),
        C_d0 = (0.63 + 4.8/sqrt(Re))^2 (Dallavalle),  Re = eps rho |u_r| d/mu,
        chi = 3.7 - 0.65 exp(-(1.5 - log10 Re)^2/2).
    Written as beta = (pi/8) mu d eps^(1-chi) (0.63 sqrt(Re) + 4.8)^2, which
    stays finite at zero slip (the Stokes limit, beta = 2.88 pi mu d eps^(1-chi)).

Usage
    In constant/couplingProperties (the model has no coefficients):
    \verbatim
    dragModel       DiFelice;
    \endverbatim

See also
    Foam::dragModel

SourceFiles
    DiFelice.C

\*---------------------------------------------------------------------------*/

#ifndef DiFelice_H
#define DiFelice_H

#include "dragModel.H"

namespace Foam
{
namespace dragModels
{

class DiFelice
:
    public dragModel
{
public:

    //- Runtime type information
    TypeName("DiFelice");


    // Constructors

        //- Construct from the coupling dictionary
        DiFelice(const dictionary& dict);


    //- Destructor
    virtual ~DiFelice() = default;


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
