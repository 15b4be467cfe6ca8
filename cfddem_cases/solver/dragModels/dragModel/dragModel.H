/*---------------------------------------------------------------------------*\
    slumplab: slumpCfdDemFoam

Class
    Foam::dragModel

Description
    Drag on one grain in the unresolved, volume-averaged coupling (set II of
    Zhou et al. 2010: the drag excludes the pressure-gradient and
    fluid-stress forces, which the grain gets separately).

    A model returns the coefficient beta [kg/s] of the drag
        F_d = beta (u_f - v_p),
    with u_f the interstitial fluid velocity at the grain, v_p the grain's
    velocity, eps the void fraction there.  beta is what LIGGGHTS receives as
    Ksl (couple/cfd/force/implicit) and what the fluid treats implicitly.

Usage
    In constant/couplingProperties:
    \verbatim
    dragModel       DiFelice;
    \endverbatim

    \table
        Property       | Description                    | Required | Default
        dragModel      | DiFelice, Beetstra, Gidaspow or DiFeliceBeetstra | yes |
    \endtable

See also
    Foam::dragModels::DiFelice
    Foam::dragModels::Beetstra
    Foam::dragModels::Gidaspow
    Foam::dragModels::DiFeliceBeetstra

SourceFiles
    dragModel.C
    dragModelNew.C

\*---------------------------------------------------------------------------*/

#ifndef dragModel_H
#define dragModel_H

#include "dictionary.H"
#include "autoPtr.H"
#include "runTimeSelectionTables.H"

namespace Foam
{

class dragModel
{
protected:

    // Protected data

        //- The model's coefficients dictionary
        const dictionary coeffs_;


public:

    //- Runtime type information
    TypeName("dragModel");


    // Declare run-time constructor selection table

        declareRunTimeSelectionTable
        (
            autoPtr,
            dragModel,
            dictionary,
            (const dictionary& dict),
            (dict)
        );


    // Constructors

        //- Construct from the coupling dictionary and the model's type name
        dragModel(const dictionary& dict, const word& type);

        //- No copy construct
        dragModel(const dragModel&) = delete;

        //- No copy assignment
        void operator=(const dragModel&) = delete;


    // Selectors

        //- Select the model named by the keyword dragModel of dict
        static autoPtr<dragModel> New(const dictionary& dict);


    //- Destructor
    virtual ~dragModel() = default;


    // Member Functions

        //- Drag coefficient beta [kg/s] of a grain of diameter d [m] at void
        //  fraction eps with slip speed magUr = |u_f - v_p| [m/s] in a fluid
        //  of density rho [kg/m^3] and dynamic viscosity mu [Pa s]
        virtual scalar beta
        (
            const scalar eps,
            const scalar magUr,
            const scalar d,
            const scalar rho,
            const scalar mu
        ) const = 0;
};


} // End namespace Foam

#endif

// ************************************************************************* //
