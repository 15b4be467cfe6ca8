/*---------------------------------------------------------------------------*\
  slumplab: continuum reference (issue 6)

Class
    Foam::granularRheologies::plainMuI

Description
    Plain mu(I) without regularisation: eta = mu(I) p/gammaDot, guarded
    only against 0/0 (gammaDotSmall, default 1e-12 1/s).  The problem is
    ill posed (Barker et al. 2015) and the matrix is nearly singular in
    static zones: this model exists to show what happens without a
    regularisation (the solver stops with a clear message when the
    velocity is no longer finite).

    Dictionary entries: muS, mu2, I0, gammaDotSmall (default 1e-12).

SourceFiles
    plainMuI.C

\*---------------------------------------------------------------------------*/

#ifndef plainMuI_H
#define plainMuI_H

#include "granularRheology.H"

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

namespace Foam
{
namespace granularRheologies
{

class plainMuI
:
    public granularRheology
{

public:

    //- Runtime type information
    TypeName("plainMuI");


    // Constructors

        plainMuI
        (
            const dictionary& dict,
            const scalar d,
            const scalar rhoS,
            const scalar rhoBulk,
            const scalar g
        );


    //- Destructor
    virtual ~plainMuI() = default;


    // Member Functions

        virtual scalar eta(const scalar gammaDot, const scalar p) const;

};


} // End namespace granularRheologies
} // End namespace Foam

#endif

// ************************************************************************* //
