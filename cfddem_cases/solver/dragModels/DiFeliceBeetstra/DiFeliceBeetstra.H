/*---------------------------------------------------------------------------*\
    slumplab: slumpCfdDemFoam

Class
    Foam::dragModels::DiFeliceBeetstra

Description
    Di Felice's drag in suspensions, Beetstra's in beds, joined by a smooth
    step in the solid fraction phi = 1 - eps:
        beta = (1 - w) beta_DiFelice + w beta_Beetstra,
        w = 3 s^2 - 2 s^3,  s = (phi - phiLow)/(phiHigh - phiLow) in [0, 1].

    Why: Di Felice settles within 7 % of Richardson-Zaki up to phi 0.49 but
    gives only 0.66-0.84 of the Carman-Kozeny resistance of a bed at phi
    0.50-0.62; Beetstra is that bed law to 2 % but settles a suspension at
    half of Richardson-Zaki (docs/validation-cfddem.md).  The step keeps beta
    and d(beta)/d(phi) continuous, unlike Gidaspow's switch at eps = 0.8.

Usage
    In constant/couplingProperties:
    \verbatim
    dragModel       DiFeliceBeetstra;

    DiFeliceBeetstraCoeffs      // optional
    {
        phiLow      0.50;
        phiHigh     0.55;
    }
    \endverbatim

    \table
        Property | Description                         | Required | Default
        phiLow   | solid fraction where w leaves 0 [-] | no       | 0.50
        phiHigh  | solid fraction where w reaches 1 [-]| no       | 0.55
    \endtable

See also
    Foam::dragModels::DiFelice
    Foam::dragModels::Beetstra

SourceFiles
    DiFeliceBeetstra.C

\*---------------------------------------------------------------------------*/

#ifndef DiFeliceBeetstra_H
#define DiFeliceBeetstra_H

#include "../DiFelice/DiFelice.H"
#include "../Beetstra/Beetstra.H"

namespace Foam
{
namespace dragModels
{

/*---------------------------------------------------------------------------*\
                      Class DiFeliceBeetstra Declaration
\*---------------------------------------------------------------------------*/

class DiFeliceBeetstra
:
    public dragModel
{
    // Private data

        //- The two laws it joins
        DiFelice suspension_;
        Beetstra bed_;

        //- The window of the step [-]
        scalar phiLow_;
        scalar phiHigh_;


public:

    //- Runtime type information
    TypeName("DiFeliceBeetstra");


    // Constructors

        //- Construct from the coupling dictionary
        DiFeliceBeetstra(const dictionary& dict);


    //- Destructor
    virtual ~DiFeliceBeetstra() = default;


    // Member Functions

        //- Beetstra's weight w(phi) in [0, 1]
        scalar weight(const scalar phi) const;

        virtual scalar beta
        (
            const scalar eps,
            const scalar magUr,
            const scalar d,
            const scalar rho,
            const scalar mu
        ) const;
};


// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

} // End namespace dragModels
} // End namespace Foam

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

#endif

// ************************************************************************* //
