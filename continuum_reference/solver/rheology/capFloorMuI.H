/*---------------------------------------------------------------------------*\
  slumplab: continuum reference (issue 6)

Class
    Foam::granularRheologies::capFloorMuI

Description
    Plain mu(I) (Jop et al. 2006) with the viscosity clipped to
    [etaMin, etaMax], as in Lagree, Staron & Popinet 2011 (JFM 686, 378):
    the cap etaMax turns the static zones into a very viscous fluid that
    creeps at a strain rate of order mu p/etaMax; the floor
    etaMin = etaMinCoeff rhoBulk d sqrt(g d) keeps the viscosity at the free
    surface, where p -> 0, at a grain-scale value.

    Dictionary entries: muS, mu2, I0, etaMax, etaMinCoeff (default 1).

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

        virtual scalar eta(const scalar gammaDot, const scalar p) const;

};


} // End namespace granularRheologies
} // End namespace Foam

#endif

// ************************************************************************* //
