/*---------------------------------------------------------------------------*\
    slumplab: slumpMuIFoam

Class
    Foam::granularRheologies::capFloorMuI

Description
    Plain mu(I) (Jop et al. 2006) with the viscosity clipped to
    [etaMin, etaMax], as in Lagree, Staron & Popinet 2011 (JFM 686, 378):
    the cap etaMax turns the static zones into a very viscous fluid that
    creeps at a strain rate of order mu p/etaMax; the floor
    etaMin = etaMinCoeff rhoBulk d sqrt(g d) keeps the viscosity at the free
    surface, where p -> 0, at a grain-scale value.

Usage
    In constant/granularProperties:
    \verbatim
    rheology
    {
        model           capFloorMuI;
        capFloorMuICoeffs
        {
            muS             0.38;
            mu2             0.64;
            I0              0.279;
            etaMax          50;
            etaMinCoeff     1;
        }
    }
    \endverbatim

    The entries are those of Foam::granularRheology.

See also
    Foam::granularRheology

SourceFiles
    capFloorMuI.C

\*---------------------------------------------------------------------------*/

#ifndef capFloorMuI_H
#define capFloorMuI_H

#include "granularRheology.H"

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

namespace Foam
{
namespace granularRheologies
{

class capFloorMuI
:
    public granularRheology
{

public:

    //- Runtime type information
    TypeName("capFloorMuI");


    // Constructors

        //- Construct from the rheology dictionary, grain diameter, grain
        //- density, bulk density and |g|
        capFloorMuI
        (
            const dictionary& dict,
            const scalar d,
            const scalar rhoS,
            const scalar rhoBulk,
            const scalar g
        );


    //- Destructor
    virtual ~capFloorMuI() = default;


    // Member Functions

        //- Effective viscosity [Pa s]
        virtual scalar eta(const scalar gammaDot, const scalar p) const;

};


} // End namespace granularRheologies
} // End namespace Foam

#endif

// ************************************************************************* //
