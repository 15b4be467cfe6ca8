/*---------------------------------------------------------------------------*\
    slumplab: slumpMuIFoam

Class
    Foam::granularRheologies::partialRegularisationMuI

Description
    The partially regularised mu(I) of Barker & Gray 2017 (JFM 828, 5):
    below I_N the friction is

        mu(I) = sqrt(alpha / ln(A/I)),

    which is well posed for alpha large enough (alpha = 1.9 by default),
    and plain mu(I) (Jop et al. 2006) above.  A = I_N exp(alpha/mu(I_N)^2)
    makes mu continuous at I_N.  I_N defaults to the lower end of the
    window in which plain mu(I) is well posed.  mu -> 0 as I -> 0, so the
    viscosity still diverges (more slowly) at rest: the same cap and floor
    as capFloorMuI are applied.

Usage
    In constant/granularProperties:
    \verbatim
    rheology
    {
        model           partialRegularisationMuI;
        partialRegularisationMuICoeffs
        {
            muS             0.38;
            mu2             0.64;
            I0              0.279;
            etaMax          50;
            etaMinCoeff     1;
            alpha           1.9;
        }
    }
    \endverbatim

    The entries of Foam::granularRheology and:
    \table
        Property | Description                           | Required | Default
        alpha    | coefficient of the regularised mu [-] | no       | 1.9
        IN       | switch-over inertial number [-]       | no       | lower end of the window
    \endtable

See also
    Foam::granularRheology
    Foam::granularRheologies::capFloorMuI

SourceFiles
    partialRegularisationMuI.C

\*---------------------------------------------------------------------------*/

#ifndef partialRegularisationMuI_H
#define partialRegularisationMuI_H

#include "granularRheology.H"

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

namespace Foam
{
namespace granularRheologies
{

class partialRegularisationMuI
:
    public granularRheology
{
    // Private data

        //- Coefficient alpha of the regularised mu
        dimensionedScalar alpha_;

        //- Switch-over inertial number I_N (<= 0: from the window)
        dimensionedScalar IN_;

        //- A = I_N exp(alpha/mu(I_N)^2): mu continuous at I_N
        scalar A_;

public:

    //- Runtime type information
    TypeName("partialRegularisationMuI");


    // Constructors

        //- Construct from the rheology dictionary, grain diameter, grain
        //- density, bulk density and |g|
        partialRegularisationMuI
        (
            const dictionary& dict,
            const scalar d,
            const scalar rhoS,
            const scalar rhoBulk,
            const scalar g
        );


    //- Destructor
    virtual ~partialRegularisationMuI() = default;


    // Member Functions

        //- Clipped mu p/gammaDot
        virtual scalar eta(const scalar gammaDot, const scalar p) const;

        //- Regularised mu below I_N, mu(I) of Jop et al. above
        virtual scalar mu(const scalar I) const;

        //- Print the parameters, with alpha, I_N and A
        virtual void writeInfo(Ostream& os) const;
};


} // End namespace granularRheologies
} // End namespace Foam

#endif

// ************************************************************************* //
