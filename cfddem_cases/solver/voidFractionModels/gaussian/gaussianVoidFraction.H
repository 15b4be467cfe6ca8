/*---------------------------------------------------------------------------*\
    slumplab: slumpCfdDemFoam

Class
    Foam::voidFractionModels::gaussian

Description
    A Gaussian of standard deviation smoothingLength [m] (about 2-3 grain
    diameters), evaluated at the cell centres within cutOff standard
    deviations (default 3) of the grain along each axis (a separable
    kernel: three exponentials per offset, not one per cell) and normalised
    over the domain; each axis's weight is shifted down by its value at the
    cut-off, so that it vanishes there continuously.  It
    smooths the void fraction over several cells, so that a grain moving
    from cell to cell changes eps smoothly and dense packings keep eps well
    above zero even in cells of 2 d.

Usage
    In constant/couplingProperties:
    \verbatim
    voidFractionModel gaussian;
    gaussianCoeffs
    {
        smoothingLength 5e-3;
        cutOff          3;
    }
    \endverbatim

    \table
        Property        | Description                     | Required | Default
        smoothingLength | standard deviation [m]          | yes      |
        cutOff          | kernel radius / smoothingLength | no       | 3
    \endtable

See also
    Foam::voidFractionModel

SourceFiles
    gaussianVoidFraction.C

\*---------------------------------------------------------------------------*/

#ifndef gaussianVoidFraction_H
#define gaussianVoidFraction_H

#include "voidFractionModel.H"

namespace Foam
{
namespace voidFractionModels
{

class gaussian
:
    public voidFractionModel
{
    // Private data

        //- Standard deviation [m]
        scalar sigma_;

        //- Kernel radius [m]
        scalar rCut_;

        //- Cells searched each side of the centre cell
        labelVector m_;

        //- Work space: per axis, wrapped cell indices and 1D weights
        FixedList<DynamicList<label>, 3> idx_;
        FixedList<DynamicList<scalar>, 3> wa_;

protected:

    // Protected Member Functions

        //- Gaussian weights at the cell centres within the cut-off
        virtual void kernel
    (
        const point& x,
        const scalar r,
        DynamicList<label>& cells,
        DynamicList<scalar>& w
    );


public:

    //- Runtime type information
    TypeName("gaussian");


    // Constructors

        //- Construct from the coupling dictionary and the mesh
        gaussian(const dictionary& dict, const fvMesh& mesh);


    //- Destructor
    virtual ~gaussian() = default;
};


} // End namespace voidFractionModels
} // End namespace Foam

#endif

// ************************************************************************* //
