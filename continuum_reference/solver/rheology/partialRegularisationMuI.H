/*---------------------------------------------------------------------------*\
  slumplab: continuum reference (issue 6)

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

    Dictionary entries: muS, mu2, I0, etaMax, etaMinCoeff (default 1),
    alpha (default 1.9), IN (default: the lower well-posed bound).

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

        //- Coefficient alpha, switch-over inertial number I_N and A
        scalar alpha_;
        scalar IN_;
        scalar A_;

public:

    //- Runtime type information
    TypeName("partialRegularisationMuI");


    // Constructors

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

        virtual scalar eta(const scalar gammaDot, const scalar p) const;

        virtual scalar mu(const scalar I) const;

        virtual void writeInfo(Ostream& os) const;
};


} // End namespace granularRheologies
} // End namespace Foam

#endif

// ************************************************************************* //
