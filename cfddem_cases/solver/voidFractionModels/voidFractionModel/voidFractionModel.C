/*---------------------------------------------------------------------------*\
    slumplab: slumpCfdDemFoam
\*---------------------------------------------------------------------------*/

#include "voidFractionModel.H"
#include "cyclicPolyPatch.H"
#include "processorCyclicPolyPatch.H"
#include "boundBox.H"
#include "volFields.H"

// * * * * * * * * * * * * * * Static Data Members * * * * * * * * * * * * * //

namespace Foam
{
    defineTypeNameAndDebug(voidFractionModel, 0);
    defineRunTimeSelectionTable(voidFractionModel, dictionary);
}


// * * * * * * * * * * * * * * * * Constructors  * * * * * * * * * * * * * * //

Foam::voidFractionModel::voidFractionModel
(
    const dictionary& dict,
    const fvMesh& mesh,
    const word& type
)
:
    mesh_(mesh),
    coeffs_(dict.optionalSubDict(type + "Coeffs")),
    origin_(Zero),
    delta_(Zero),
    n_(Zero),
    periodic_(false),
    gridToLocal_(),
    offsets_(),
    cells_(),
    weights_(),
    centreCell_()
{
    const boundBox bb(mesh.points(), true);
    origin_ = bb.min();

    // Cell size from the first cell; all processors agree (max)
    vector d(Zero);
    if (mesh.nCells())
    {
        const boundBox cb(mesh.points(), mesh.cellPoints()[0], false);
        d = cb.span();
    }
    reduce(d, maxOp<vector>());
    delta_ = d;

    const vector span = bb.span();
    for (direction i = 0; i < 3; ++i)
    {
        n_[i] = label(std::round(span[i]/delta_[i]));
    }

    const label nTotal = returnReduce(mesh.nCells(), sumOp<label>());
    const scalar vCell = delta_.x()*delta_.y()*delta_.z();
    bool uniform = (n_.x()*n_.y()*n_.z() == nTotal);
    forAll(mesh.V(), celli)
    {
        if (mag(mesh.V()[celli] - vCell) > 1e-8*vCell)
        {
            uniform = false;
        }
    }
    reduce(uniform, andOp<bool>());
    if (!uniform)
    {
        FatalErrorInFunction
            << "voidFractionModel needs a uniform Cartesian mesh (blockMesh,"
            << " one block, simpleGrading 1): found " << nTotal
            << " cells in a grid of " << n_ << " cells of " << delta_
            << exit(FatalError);
    }

    // Cyclic patches make their direction periodic.  Where the decomposition
    // splits a periodic direction, its cyclic faces become processorCyclic
    // patches (the cyclic itself is empty on every rank): those count too
    for (const polyPatch& pp : mesh.boundaryMesh())
    {
        if
        (
            (isA<cyclicPolyPatch>(pp) || isA<processorCyclicPolyPatch>(pp))
         && pp.size()
        )
        {
            const vector nf = normalised(pp.faceAreas()[0]);
            for (direction i = 0; i < 3; ++i)
            {
                if (mag(nf[i]) > 0.9)
                {
                    periodic_[i] = true;
                }
            }
        }
    }
    for (direction i = 0; i < 3; ++i)
    {
        reduce(periodic_[i], orOp<bool>());
    }

    gridToLocal_.setSize(n_.x()*n_.y()*n_.z(), -1);
    forAll(mesh.C(), celli)
    {
        labelVector ijk = gridCell(mesh.C()[celli]);
        gridToLocal_[index(ijk)] = celli;
    }

    Info<< "voidFractionModel: grid " << n_ << " of cells " << delta_
        << ", periodic " << periodic_ << endl;
}


// * * * * * * * * * * * * Protected Member Functions  * * * * * * * * * * * //

Foam::labelVector Foam::voidFractionModel::gridCell(const point& x) const
{
    labelVector ijk;
    for (direction i = 0; i < 3; ++i)
    {
        label k = label(std::floor((x[i] - origin_[i])/delta_[i]));
        if (periodic_[i])
        {
            k = ((k % n_[i]) + n_[i]) % n_[i];
        }
        else
        {
            k = min(max(k, 0), n_[i] - 1);
        }
        ijk[i] = k;
    }
    return ijk;
}


bool Foam::voidFractionModel::wrap(labelVector& ijk) const
{
    for (direction i = 0; i < 3; ++i)
    {
        if (periodic_[i])
        {
            ijk[i] = ((ijk[i] % n_[i]) + n_[i]) % n_[i];
        }
        else if (ijk[i] < 0 || ijk[i] >= n_[i])
        {
            return false;
        }
    }
    return true;
}


Foam::point Foam::voidFractionModel::centre(const labelVector& ijk) const
{
    return point
    (
        origin_.x() + (ijk.x() + 0.5)*delta_.x(),
        origin_.y() + (ijk.y() + 0.5)*delta_.y(),
        origin_.z() + (ijk.z() + 0.5)*delta_.z()
    );
}


// * * * * * * * * * * * * * * * Member Functions  * * * * * * * * * * * * * //

void Foam::voidFractionModel::update
(
    const double* const* x,
    const double* const* r,
    label n
)
{
    offsets_.setSize(n + 1);
    centreCell_.setSize(n);
    cells_.clear();
    weights_.clear();

    DynamicList<label> g(512);
    DynamicList<scalar> w(512);

    for (label p = 0; p < n; ++p)
    {
        offsets_[p] = cells_.size();
        centreCell_[p] = -1;
        if (r[p][0] <= 0)
        {
            continue;   // no grain with this tag
        }
        const point xp(x[p][0], x[p][1], x[p][2]);
        centreCell_[p] = gridToLocal_[index(gridCell(xp))];

        g.clear();
        w.clear();
        kernel(xp, r[p][0], g, w);

        // The sum over the whole grid: the same on every processor
        scalar sumW = 0;
        forAll(w, k)
        {
            sumW += w[k];
        }
        if (sumW <= 0)
        {
            g.clear();
            w.clear();
            g.append(index(gridCell(xp)));
            w.append(1);
            sumW = 1;
        }
        const scalar inv = 1.0/sumW;
        forAll(w, k)
        {
            const label celli = gridToLocal_[g[k]];
            if (celli >= 0)
            {
                cells_.append(celli);
                weights_.append(w[k]*inv);
            }
        }
    }
    offsets_[n] = cells_.size();
}


// ************************************************************************* //
