/*---------------------------------------------------------------------------*\
  slumplab: continuum reference (issue 6)

Class
    Foam::granularRheology

Description
    Abstract base of the mu(I) rheologies of slumpMuIFoam.

    The granular phase is an incompressible viscoplastic fluid whose shear
    stress is mu(I) p (Jop, Forterre & Pouliquen 2006), written as an
    effective viscosity

        eta = mu(I) p / gammaDot,   I = gammaDot d / sqrt(p / rhoS),
        mu(I) = muS + (mu2 - muS)/(1 + I0/I),

    with gammaDot = sqrt(2 D:D) (equal to du/dz in simple shear) and p the
    granular (effective) pressure.  gammaDot -> 0 makes eta infinite, so
    every model says how it regularises; the derived classes are selected
    at run time by the keyword "model" of the rheology dictionary:

        capFloor               plain mu(I), eta clipped to [etaMin, etaMax]
                               (Lagree, Staron & Popinet 2011)
        partialRegularisation  mu(I) of Barker & Gray 2017 below I_N, then
                               the same clipping
        none                   plain mu(I), no clipping (ill-posed; for the
                               hard-case tests only)

    The base class also evaluates the well-posedness criterion of Barker,
    Schaeffer, Bohorquez & Gray 2015 for two-dimensional flow,
        C(I) = 4 nu^2 - 4 nu + mu^2 (1 - nu/2)^2 < 0,  nu = I mu'(I)/mu,
    and finds the window of I where the model is well posed.

SourceFiles
    granularRheology.C
    granularRheologyNew.C

\*---------------------------------------------------------------------------*/

#ifndef granularRheology_H
#define granularRheology_H

#include "dictionary.H"
#include "volFields.H"
#include "runTimeSelectionTables.H"
#include "autoPtr.H"
#include "Pair.H"

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

namespace Foam
{

class granularRheology
{
protected:

    // Protected data

        //- The rheology dictionary
        dictionary dict_;

        //- Static friction, limiting friction, I0 of mu(I)
        scalar muS_;
        scalar mu2_;
        scalar I0_;

        //- Grain diameter [m] and grain (not bulk) density [kg/m3]
        scalar d_;
        scalar rhoS_;

        //- Viscosity cap and floor [Pa s] (used by the clipping models)
        scalar etaMax_;
        scalar etaMin_;

        //- Smallest strain rate used in mu p/gammaDot [1/s]: a guard
        //  against 0/0 only, far below any strain rate of the flow
        scalar gammaDotSmall_;


    // Protected Member Functions

        //- Clip eta to [etaMin, etaMax]
        scalar clip(const scalar eta) const
        {
            return min(max(eta, etaMin_), etaMax_);
        }

        //- mu p/gammaDot with the guard on gammaDot
        scalar etaRaw(const scalar gammaDot, const scalar p) const;


public:

    //- Runtime type information
    TypeName("granularRheology");


    // Declare run-time constructor selection table

        declareRunTimeSelectionTable
        (
            autoPtr,
            granularRheology,
            dictionary,
            (
                const dictionary& dict,
                const scalar d,
                const scalar rhoS,
                const scalar rhoBulk,
                const scalar g
            ),
            (dict, d, rhoS, rhoBulk, g)
        );


    // Constructors

        //- Construct from the rheology dictionary, grain diameter, grain
        //  density, bulk density and |g| (the floor is rhoBulk d sqrt(g d))
        granularRheology
        (
            const dictionary& dict,
            const scalar d,
            const scalar rhoS,
            const scalar rhoBulk,
            const scalar g
        );


    // Selectors

        static autoPtr<granularRheology> New
        (
            const dictionary& dict,
            const scalar d,
            const scalar rhoS,
            const scalar rhoBulk,
            const scalar g
        );


    //- Destructor
    virtual ~granularRheology() = default;


    // Member Functions

        //- mu(I) of Jop et al. 2006
        scalar muJop(const scalar I) const;

        //- Friction coefficient of this model
        virtual scalar mu(const scalar I) const
        {
            return muJop(I);
        }

        //- Effective viscosity [Pa s] from gammaDot [1/s] and p [Pa]
        virtual scalar eta(const scalar gammaDot, const scalar p) const = 0;

        //- Inertial number
        scalar inertialNumber(const scalar gammaDot, const scalar p) const;

        //- Barker et al. 2015 criterion of this model's mu at I
        //  (plain: of mu(I) of Jop et al. instead)
        scalar criterion(const scalar I, const bool plain = false) const;

        //- Window (lo, hi) of I in which the criterion is negative,
        //  from a logarithmic scan of 1e-7 < I < 10; lo = 0 when it is
        //  negative down to the smallest I scanned
        Pair<scalar> window(const bool plain = false) const;

        //- Update I and eta from gammaDot and p (internal and boundary)
        void correct
        (
            const volScalarField& gammaDot,
            const volScalarField& p,
            volScalarField& I,
            volScalarField& eta
        ) const;

        //- Print the parameters
        virtual void writeInfo(Ostream& os) const;

        scalar muS() const { return muS_; }
        scalar mu2() const { return mu2_; }
        scalar I0() const { return I0_; }
        scalar etaMax() const { return etaMax_; }
        scalar etaMin() const { return etaMin_; }
};


// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

} // End namespace Foam

#endif

// ************************************************************************* //
