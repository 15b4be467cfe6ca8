/*---------------------------------------------------------------------------*\
    slumplab: slumpCfdDemFoam

Class
    Foam::voidFractionModels::centre

Description
    The whole grain volume in the cell that holds its centre (the classic
    "centre" model; needs cells much larger than the grains).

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

        centre(const dictionary& dict, const fvMesh& mesh);


    //- Destructor
    virtual ~centre() = default;
};


} // End namespace voidFractionModels
} // End namespace Foam

#endif

// ************************************************************************* //
