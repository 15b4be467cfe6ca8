/*---------------------------------------------------------------------------*\
    slumplab: slumpMuIFoam

Class
    Foam::granularRheology

Description
    Abstract base of the mu(I) rheologies of slumpMuIFoam.

    The granular phase is an incompressible viscoplastic fluid whose shear
    stress is mu(I) p (Jop, Forterre & Pouliquen 2006), written as an
    effective viscosity

        eta = mu(I) p / gammaDot,   I = gammaDot d / sqrt(p / rhoI),
        mu(I) = muS + (mu2 - muS)/(1 + I0/I),

    with gammaDot = sqrt(2 D:D) (equal to du/dz in simple shear) and p the
    granular (effective) pressure.  rhoI, the density in I, is the grain
    density rhoS by default (inertialDensity grain: GDR MiDi 2004, Jop et
    al. 2006); inertialDensity bulk takes the bulk density phiS rhoS
    instead (as the interFoam plug-in OpenFOAM-muI does), which makes I
    larger by 1/sqrt(phiS), the same as I0 smaller by that factor.  gammaDot -> 0 makes eta infinite, so
    every model says how it regularises:

        capFloorMuI               plain mu(I), eta clipped to
                                  [etaMin, etaMax] (Lagree, Staron &
                                  Popinet 2011)
        partialRegularisationMuI  mu(I) of Barker & Gray 2017 below I_N,
                                  then the same clipping
        plainMuI                  plain mu(I), no clipping (ill posed; for
                                  the hard-case tests only)

    The floor is etaMin = etaMinCoeff rhoBulk d sqrt(g d), a grain-scale
    viscosity.

    The base class also evaluates the well-posedness criterion of Barker,
    Schaeffer, Bohorquez & Gray 2015 for two-dimensional flow,
        C(I) = 4 nu^2 - 4 nu + mu^2 (1 - nu/2)^2 < 0,  nu = I mu'(I)/mu,
    and finds the window of I where the model is well posed.

Usage
    In constant/granularProperties:
    \verbatim
    rheology
    {
        model           capFloorMuI;
        inertialDensity grain;      // or bulk
        capFloorMuICoeffs
        {
            muS             0.38;
            mu2             0.64;
            I0              0.279;
            etaMax          [1 -1 -1 0 0 0 0] 50;   // dimensions optional
            etaMinCoeff     1;
        }
    }
    \endverbatim

    The coefficients are read from \<model\>Coeffs, or from the rheology
    dictionary itself if that sub-dictionary is absent.  Dimensions, if
    given, are checked.

    \table
        Property      | Description                      | Required | Default
        model         | name of the model (see above)    | yes      |
        inertialDensity | density in I: grain or bulk (in rheology) | no | grain
        muS           | static friction coefficient [-]  | yes      |
        mu2           | limiting friction coefficient [-] | yes     |
        I0            | inertial number scale [-]        | yes      |
        etaMax        | viscosity cap [Pa s]             | no       | GREAT
        etaMinCoeff   | factor of the viscosity floor [-] | no      | 1
        gammaDotSmall | guard of mu p/gammaDot [1/s]     | no       | 1e-12
    \endtable

See also
    Foam::granularRheologies::capFloorMuI
    Foam::granularRheologies::partialRegularisationMuI
    Foam::granularRheologies::plainMuI

SourceFiles
    granularRheology.C
    granularRheologyNew.C

\*---------------------------------------------------------------------------*/

#ifndef granularRheology_H
#define granularRheology_H

#include "dictionary.H"
#include "dimensionedScalar.H"
#include "volFields.H"
#include "runTimeSelectionTables.H"
#include "autoPtr.H"
#include "Pair.H"

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

namespace Foam
{

/*---------------------------------------------------------------------------*\
                      Class granularRheology Declaration
\*---------------------------------------------------------------------------*/

class granularRheology
{
protected:

    // Protected data

        //- The model's coefficients
        const dictionary coeffs_;

        //- Static friction, limiting friction, I0 of mu(I)
        dimensionedScalar muS_;
        dimensionedScalar mu2_;
        dimensionedScalar I0_;

        //- Grain diameter [m] and grain (not bulk) density [kg/m^3]
        const scalar d_;
        const scalar rhoS_;

        //- Which density I uses: grain (rhoS, the default) or bulk
        const word inertialDensity_;

        //- The density in I [kg/m^3]: rhoS or rhoBulk
        const scalar rhoI_;

        //- Magnitude of the gravitational acceleration [m/s^2]
        const scalar g_;

        //- Viscosity cap (used by the clipping models)
        dimensionedScalar etaMax_;

        //- Factor of the viscosity floor
        dimensionedScalar etaMinCoeff_;

        //- Viscosity floor etaMinCoeff rhoBulk d sqrt(g d) (used by the
        //- clipping models)
        dimensionedScalar etaMin_;

        //- Smallest strain rate used in mu p/gammaDot: a guard against
        //  0/0 only, far below any strain rate of the flow
        dimensionedScalar gammaDotSmall_;


    // Protected Member Functions

        //- Clip eta to [etaMin, etaMax]
        scalar clip(const scalar eta) const
        {
            return min(max(eta, etaMin_.value()), etaMax_.value());
        }

        //- mu p/gammaDot with the guard on gammaDot
        scalar etaRaw(const scalar gammaDot, const scalar p) const;


public:

    //- Runtime type information
    TypeName("granularRheology");

    //- The words of inertialDensity
    static const wordList inertialDensityNames;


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

        //- Construct from the rheology dictionary, the model's type name,
        //- grain diameter, grain density, bulk density and |g|
        granularRheology
        (
            const dictionary& dict,
            const word& type,
            const scalar d,
            const scalar rhoS,
            const scalar rhoBulk,
            const scalar g
        );

        //- No copy construct
        granularRheology(const granularRheology&) = delete;

        //- No copy assignment
        void operator=(const granularRheology&) = delete;


    // Selectors

        //- Select the model named by the keyword model of dict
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

        //- Print the parameters, one "slumpMuIFoam <key> <value>" line each
        virtual void writeInfo(Ostream& os) const;

        //- Static friction coefficient
        const dimensionedScalar& muS() const
        {
            return muS_;
        }

        //- Limiting friction coefficient
        const dimensionedScalar& mu2() const
        {
            return mu2_;
        }

        //- Inertial number scale
        const dimensionedScalar& I0() const
        {
            return I0_;
        }

        //- Viscosity cap
        const dimensionedScalar& etaMax() const
        {
            return etaMax_;
        }

        //- Viscosity floor
        const dimensionedScalar& etaMin() const
        {
            return etaMin_;
        }
};


// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

} // End namespace Foam

#endif

// ************************************************************************* //
