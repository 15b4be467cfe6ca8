/*---------------------------------------------------------------------------*\
    slumplab: slumpCfdDemFoam

Class
    Foam::voidFractionModels::centre

Description
    The whole grain volume in the cell that holds its centre (the classic
    "centre" model; needs cells much larger than the grains).

Usage
    In constant/couplingProperties (the model has no coefficients):
    \verbatim
    voidFractionModel centre;
    \endverbatim

See also
    Foam::voidFractionModel

SourceFiles
    centreVoidFraction.C

\*---------------------------------------------------------------------------*/

#ifndef centreVoidFraction_H
#define centreVoidFraction_H

#include "voidFractionModel.H"

namespace Foam
{
namespace voidFractionModels
{

class centre
:
    public voidFractionModel
{
protected:

    // Protected Member Functions

        //- Weight one on the cell holding the centre
        virtual void kernel
    (
        const point& x,
        const scalar r,
        DynamicList<label>& cells,
        DynamicList<scalar>& w
    );


public:

    //- Runtime type information
    TypeName("centre");


    // Constructors

        //- Construct from the coupling dictionary and the mesh
        centre(const dictionary& dict, const fvMesh& mesh);


    //- Destructor
    virtual ~centre() = default;
};


} // End namespace voidFractionModels
} // End namespace Foam

#endif

// ************************************************************************* //
