/*---------------------------------------------------------------------------*\
    slumplab: slumpCfdDemFoam
\*---------------------------------------------------------------------------*/

#include "centreVoidFraction.H"
#include "addToRunTimeSelectionTable.H"

// * * * * * * * * * * * * * * Static Data Members * * * * * * * * * * * * * //

namespace Foam
{
namespace voidFractionModels
{
    defineTypeNameAndDebug(centre, 0);
    addToRunTimeSelectionTable(voidFractionModel, centre, dictionary);
}
}


// * * * * * * * * * * * * * * * * Constructors  * * * * * * * * * * * * * * //

Foam::voidFractionModels::centre::centre(const dictionary& dict, const fvMesh& mesh)
:
    voidFractionModel(dict, mesh, typeName)
{}


// * * * * * * * * * * * * Protected Member Functions  * * * * * * * * * * * //

void Foam::voidFractionModels::centre::kernel
(
    const point& x,
    const scalar r,
    DynamicList<label>& cells,
    DynamicList<scalar>& w
)
{
    cells.append(index(gridCell(x)));
    w.append(1);
}


// ************************************************************************* //
