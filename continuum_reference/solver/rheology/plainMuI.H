/*---------------------------------------------------------------------------*\
    slumplab: slumpMuIFoam

Class
    Foam::granularRheologies::plainMuI

Description
    Plain mu(I) without regularisation: eta = mu(I) p/gammaDot, guarded
    only against 0/0 (gammaDotSmall, default 1e-12 1/s).  The problem is
    ill posed (Barker et al. 2015) and the matrix is nearly singular in
    static zones: this model exists to show what happens without a
    regularisation (the solver stops with a clear message when the
    velocity is no longer finite).

Usage
    In constant/granularProperties:
    \verbatim
    rheology
    {
        model           plainMuI;
        plainMuICoeffs
        {
            muS             0.38;
            mu2             0.64;
            I0              0.279;
            gammaDotSmall   1e-12;
        }
    }
    \endverbatim

    The entries are those of Foam::granularRheology; etaMax and
    etaMinCoeff are read but not used.

See also
    Foam::granularRheology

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

        //- Construct from the rheology dictionary, grain diameter, grain
        //- density, bulk density and |g|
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

        //- Effective viscosity [Pa s]
        virtual scalar eta(const scalar gammaDot, const scalar p) const;

};


} // End namespace granularRheologies
} // End namespace Foam

#endif

// ************************************************************************* //
