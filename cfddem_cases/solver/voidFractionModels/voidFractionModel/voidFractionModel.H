/*---------------------------------------------------------------------------*\
    slumplab: slumpCfdDemFoam

Class
    Foam::voidFractionModel

Description
    How a grain's volume is spread over the fluid cells.  A model gives, for
    a grain at x of radius r, non-negative kernel values on cells of the
    uniform Cartesian mesh; they are normalised to sum to one over all cells
    of the domain (walls truncate the kernel, periodic sides wrap it), so
    that grain volume + fluid volume = cell volume holds to round-off.

    The same weights w_pc serve every transfer (the interpolation is the
    adjoint of the distribution):
        solid volume of cell c   sum_p w_pc V_p
        drag sink of cell c      sum_p w_pc beta_p (U_c - v_p)
        fluid value at grain p   sum_c w_pc U_c
    so the drag on all grains equals the momentum taken from the fluid to
    round-off.

    The mesh must be a uniform Cartesian block (blockMesh); its grid is
    found from the mesh itself.  Every processor knows the whole grid, so a
    kernel that reaches cells of another processor is normalised identically
    everywhere; each processor keeps the weights of its own cells.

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
        Property          | Description               | Required | Default
        voidFractionModel | gaussian or centre        | yes      |
        \<type\>Coeffs    | the model's coefficients  | model's  |
    \endtable

See also
    Foam::voidFractionModels::gaussian
    Foam::voidFractionModels::centre

SourceFiles
    voidFractionModel.C
    voidFractionModelNew.C

\*---------------------------------------------------------------------------*/

#ifndef voidFractionModel_H
#define voidFractionModel_H

#include "fvMesh.H"
#include "dictionary.H"
#include "autoPtr.H"
#include "runTimeSelectionTables.H"
#include "labelVector.H"
#include "DynamicList.H"

namespace Foam
{

class voidFractionModel
{
protected:

    // Protected data

        //- The fluid mesh
        const fvMesh& mesh_;

        //- The model's coefficients
        const dictionary coeffs_;

        //- Uniform grid: lower corner, cell size, cells per direction
        point origin_;
        vector delta_;
        labelVector n_;

        //- Periodic (cyclic) directions
        FixedList<bool, 3> periodic_;

        //- Grid index i + n.x (j + n.y k) -> local cell (-1: other processor)
        labelList gridToLocal_;

        //- Per grain (CSR): local cells and normalised weights
        labelList offsets_;
        DynamicList<label> cells_;
        DynamicList<scalar> weights_;

        //- Per grain: local cell holding its centre, or -1
        labelList centreCell_;


    // Protected Member Functions

        //- Grid cell holding point x (wrapped in periodic directions,
        //  clamped to the domain otherwise)
        labelVector gridCell(const point& x) const;

        //- Wrap ijk into the grid; false if outside a wall-bounded side
        bool wrap(labelVector& ijk) const;

        //- Centre of (unwrapped) grid cell ijk
        point centre(const labelVector& ijk) const;

        //- Linear index of a wrapped grid cell
        label index(const labelVector& ijk) const
        {
            return ijk.x() + n_.x()*(ijk.y() + n_.y()*ijk.z());
        }

        //- Unnormalised kernel of a grain: linear indices of wrapped grid
        //  cells (see index) and values
        virtual void kernel
        (
            const point& x,
            const scalar r,
            DynamicList<label>& cells,
            DynamicList<scalar>& w
        ) = 0;


public:

    //- Runtime type information
    TypeName("voidFractionModel");


    // Declare run-time constructor selection table

        declareRunTimeSelectionTable
        (
            autoPtr,
            voidFractionModel,
            dictionary,
            (const dictionary& dict, const fvMesh& mesh),
            (dict, mesh)
        );


    // Constructors

        //- Construct from the coupling dictionary, the mesh and the model's
        //- type name; finds the grid of the mesh
        voidFractionModel
        (
            const dictionary& dict,
            const fvMesh& mesh,
            const word& type
        );

        //- No copy construct
        voidFractionModel(const voidFractionModel&) = delete;

        //- No copy assignment
        void operator=(const voidFractionModel&) = delete;


    // Selectors

        //- Select the model named by the keyword voidFractionModel of dict
        static autoPtr<voidFractionModel> New
        (
            const dictionary& dict,
            const fvMesh& mesh
        );


    //- Destructor
    virtual ~voidFractionModel() = default;


    // Member Functions

        //- Weights of all grains (global arrays, rows of radius 0 are absent)
        void update(const double* const* x, const double* const* r, label n);

        //- Start of each grain's entries in cells and weights (n + 1)
        const labelList& offsets() const { return offsets_; }

        //- Local cells reached by the grains' kernels
        const labelUList& cells() const { return cells_; }

        //- Normalised kernel weights of those cells
        const scalarUList& weights() const { return weights_; }

        //- Local cell holding each grain's centre, or -1
        const labelList& centreCell() const { return centreCell_; }

        //- Cell size of the grid
        const vector& delta() const { return delta_; }
};


} // End namespace Foam

#endif

// ************************************************************************* //
