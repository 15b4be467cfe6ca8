/*---------------------------------------------------------------------------*\
    slumplab: slumpCfdDemFoam
\*---------------------------------------------------------------------------*/

#include "gaussianVoidFraction.H"
#include "addToRunTimeSelectionTable.H"

// * * * * * * * * * * * * * * Static Data Members * * * * * * * * * * * * * //

namespace Foam
{
namespace voidFractionModels
{
    defineTypeNameAndDebug(gaussian, 0);
    addToRunTimeSelectionTable(voidFractionModel, gaussian, dictionary);
}
}


// * * * * * * * * * * * * * * * * Constructors  * * * * * * * * * * * * * * //

Foam::voidFractionModels::gaussian::gaussian(const dictionary& dict, const fvMesh& mesh)
:
    voidFractionModel(dict, mesh, typeName),
    sigma_(coeffs_.get<scalar>("smoothingLength")),
    rCut_(coeffs_.getOrDefault<scalar>("cutOff", 3)*sigma_),
    m_(Zero)
{
    if (sigma_ <= 0)
    {
        FatalIOErrorInFunction(coeffs_)
            << "smoothingLength must be positive, not " << sigma_
            << exit(FatalIOError);
    }
    for (direction i = 0; i < 3; ++i)
    {
        // Across a periodic side the kernel wraps: a cell reached by two
        // images gets both contributions (the periodic sum of the kernel)
        m_[i] = label(std::ceil(rCut_/delta_[i])) + 1;
        if (!periodic_[i])
        {
            m_[i] = min(m_[i], n_[i]);
        }
    }
    Info<< "gaussian void fraction: smoothing length " << sigma_
        << " m, cut-off " << rCut_ << " m, search " << m_ << endl;
}


// * * * * * * * * * * * * Protected Member Functions  * * * * * * * * * * * //

void Foam::voidFractionModels::gaussian::kernel
(
    const point& x,
    const scalar r,
    DynamicList<label>& cells,
    DynamicList<scalar>& w
)
{
    // The Gaussian is separable: one exponential per axis and offset, not
    // per cell.  Cut off at rCut along each axis (a cube), shifted down by
    // its value there so that a weight goes to zero continuously when a cell
    // centre leaves the cut-off: a hard cut makes eps jump as a grain moves,
    // and d(eps)/dt a spike of size (jump)/deltaT in the pressure equation
    // (bursts of excess pore pressure, larger at smaller fluid steps, seen in
    // the immersed incline: docs/immersed-closures.md)
    const scalar inv2s2 = 0.5/(sigma_*sigma_);
    const scalar wCut = Foam::exp(-rCut_*rCut_*inv2s2);
    FixedList<DynamicList<label>, 3>& idx = idx_;
    FixedList<DynamicList<scalar>, 3>& wa = wa_;
    for (direction a = 0; a < 3; ++a)
    {
        idx[a].clear();
        wa[a].clear();
        // unwrapped cell of x along a (clamped only on wall-bounded sides)
        label c0 = label(std::floor((x[a] - origin_[a])/delta_[a]));
        if (!periodic_[a])
        {
            c0 = min(max(c0, 0), n_[a] - 1);
        }
        for (label k = c0 - m_[a]; k <= c0 + m_[a]; ++k)
        {
            const scalar dist = origin_[a] + (k + 0.5)*delta_[a] - x[a];
            if (mag(dist) > rCut_) continue;
            label kw = k;
            if (periodic_[a])
            {
                kw = ((k % n_[a]) + n_[a]) % n_[a];
            }
            else if (k < 0 || k >= n_[a])
            {
                continue;
            }
            idx[a].append(kw);
            wa[a].append(max(Foam::exp(-dist*dist*inv2s2) - wCut, scalar(0)));
        }
    }
    // linear index i + n.x (j + n.y k), as index() of the base class
    forAll(idx[2], kz)
    {
        forAll(idx[1], ky)
        {
            const scalar wyz = wa[2][kz]*wa[1][ky];
            const label base = n_.x()*(idx[1][ky] + n_.y()*idx[2][kz]);
            forAll(idx[0], kx)
            {
                cells.append(base + idx[0][kx]);
                w.append(wyz*wa[0][kx]);
            }
        }
    }
}


// ************************************************************************* //
