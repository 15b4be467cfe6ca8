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
    DynamicList<labelVector>& ijk,
    DynamicList<scalar>& w
) const
{
    const labelVector c = gridCell(x);
    // gridCell wraps; work in the unwrapped frame of x
    labelVector c0;
    for (direction i = 0; i < 3; ++i)
    {
        c0[i] = label(std::floor((x[i] - origin_[i])/delta_[i]));
        if (!periodic_[i])
        {
            c0[i] = c[i];
        }
    }
    const scalar inv2s2 = 0.5/(sigma_*sigma_);
    const scalar rc2 = rCut_*rCut_;
    for (label k = c0.z() - m_.z(); k <= c0.z() + m_.z(); ++k)
    {
        for (label j = c0.y() - m_.y(); j <= c0.y() + m_.y(); ++j)
        {
            for (label i = c0.x() - m_.x(); i <= c0.x() + m_.x(); ++i)
            {
                labelVector g(i, j, k);
                const scalar d2 = magSqr(centre(g) - x);
                if (d2 > rc2 || !wrap(g))
                {
                    continue;
                }
                ijk.append(g);
                w.append(Foam::exp(-d2*inv2s2));
            }
        }
    }
}


// ************************************************************************* //
