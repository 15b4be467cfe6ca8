/*---------------------------------------------------------------------------*\
  slumplab: continuum reference (issue 6)
\*---------------------------------------------------------------------------*/

#include "granularRheology.H"

// * * * * * * * * * * * * * * Static Data Members * * * * * * * * * * * * * //

namespace Foam
{
    defineTypeNameAndDebug(granularRheology, 0);
    defineRunTimeSelectionTable(granularRheology, dictionary);
}


// * * * * * * * * * * * * * * * * Constructors  * * * * * * * * * * * * * * //

Foam::granularRheology::granularRheology
(
    const dictionary& dict,
    const scalar d,
    const scalar rhoS,
    const scalar rhoBulk,
    const scalar g
)
:
    dict_(dict),
    muS_(dict.get<scalar>("muS")),
    mu2_(dict.get<scalar>("mu2")),
    I0_(dict.get<scalar>("I0")),
    d_(d),
    rhoS_(rhoS),
    etaMax_(dict.lookupOrDefault<scalar>("etaMax", GREAT)),
    // The floor of Lagree et al. 2011: a grain-scale viscosity
    // rho d sqrt(g d), times a coefficient (1 by default)
    etaMin_
    (
        dict.lookupOrDefault<scalar>("etaMinCoeff", 1.0)*rhoBulk*d*sqrt(g*d)
    ),
    gammaDotSmall_(dict.lookupOrDefault<scalar>("gammaDotSmall", 1e-12))
{
    if (!(muS_ > 0 && mu2_ > muS_ && I0_ > 0))
    {
        FatalIOErrorInFunction(dict)
            << "need 0 < muS < mu2 and I0 > 0; got muS " << muS_
            << ", mu2 " << mu2_ << ", I0 " << I0_ << exit(FatalIOError);
    }
    if (!(etaMax_ > etaMin_))
    {
        FatalIOErrorInFunction(dict)
            << "need etaMax > etaMin; got etaMax " << etaMax_
            << ", etaMin " << etaMin_ << exit(FatalIOError);
    }
}


// * * * * * * * * * * * * * * * Member Functions  * * * * * * * * * * * * * //

Foam::scalar Foam::granularRheology::muJop(const scalar I) const
{
    if (I <= 0)
    {
        return muS_;
    }
    return muS_ + (mu2_ - muS_)/(1.0 + I0_/I);
}


Foam::scalar Foam::granularRheology::etaRaw
(
    const scalar gammaDot,
    const scalar p
) const
{
    const scalar I = inertialNumber(gammaDot, p);
    return mu(I)*max(p, scalar(0))/max(gammaDot, gammaDotSmall_);
}


Foam::scalar Foam::granularRheology::inertialNumber
(
    const scalar gammaDot,
    const scalar p
) const
{
    // p -> 0 at the free surface: a tiny pressure floor keeps I finite
    // there (mu(I) saturates at mu2 anyway)
    const scalar pPos = max(p, 1e-12*rhoS_*9.81*d_);
    return gammaDot*d_/sqrt(pPos/rhoS_);
}


Foam::scalar Foam::granularRheology::criterion
(
    const scalar I,
    const bool plain
) const
{
    // nu = dln(mu)/dln(I) by a central difference in ln(I)
    const scalar h = 1e-4;
    const scalar Ip = I*exp(h);
    const scalar Im = I*exp(-h);
    const scalar m = plain ? muJop(I) : mu(I);
    const scalar mp = plain ? muJop(Ip) : mu(Ip);
    const scalar mm = plain ? muJop(Im) : mu(Im);
    if (m <= 0 || mp <= 0 || mm <= 0)
    {
        return GREAT;
    }
    const scalar nu = (log(mp) - log(mm))/(2*h);
    return 4*sqr(nu) - 4*nu + sqr(m)*sqr(1 - 0.5*nu);
}


Foam::Pair<Foam::scalar> Foam::granularRheology::window
(
    const bool plain
) const
{
    const label n = 4000;
    const scalar lnLo = log(1e-7), lnHi = log(10.0);
    scalar lo = -1, hi = -1;
    for (label i = 0; i <= n; ++i)
    {
        const scalar I = exp(lnLo + (lnHi - lnLo)*i/n);
        if (criterion(I, plain) < 0)
        {
            if (lo < 0)
            {
                lo = (i == 0) ? 0 : I;
            }
            hi = I;
        }
    }
    return Pair<scalar>(lo, hi);
}


void Foam::granularRheology::correct
(
    const volScalarField& gammaDot,
    const volScalarField& p,
    volScalarField& I,
    volScalarField& eta
) const
{
    scalarField& Ii = I.primitiveFieldRef();
    scalarField& etai = eta.primitiveFieldRef();
    const scalarField& gi = gammaDot.primitiveField();
    const scalarField& pi = p.primitiveField();
    forAll(gi, celli)
    {
        Ii[celli] = inertialNumber(gi[celli], pi[celli]);
        etai[celli] = this->eta(gi[celli], pi[celli]);
    }

    volScalarField::Boundary& Ib = I.boundaryFieldRef();
    volScalarField::Boundary& etab = eta.boundaryFieldRef();
    forAll(etab, patchi)
    {
        const scalarField& gp = gammaDot.boundaryField()[patchi];
        const scalarField& pp = p.boundaryField()[patchi];
        forAll(gp, facei)
        {
            Ib[patchi][facei] = inertialNumber(gp[facei], pp[facei]);
            etab[patchi][facei] = this->eta(gp[facei], pp[facei]);
        }
    }
}


void Foam::granularRheology::writeInfo(Ostream& os) const
{
    const Pair<scalar> wPlain = window(true);
    const Pair<scalar> wModel = window(false);
    os  << "slumpMuIFoam rheology " << type() << nl
        << "slumpMuIFoam muS " << muS_ << nl
        << "slumpMuIFoam mu2 " << mu2_ << nl
        << "slumpMuIFoam I0 " << I0_ << nl
        << "slumpMuIFoam d " << d_ << nl
        << "slumpMuIFoam rhoS " << rhoS_ << nl
        << "slumpMuIFoam etaMax " << etaMax_ << nl
        << "slumpMuIFoam etaMin " << etaMin_ << nl
        << "slumpMuIFoam wellPosedPlain " << wPlain.first() << ' '
        << wPlain.second() << nl
        << "slumpMuIFoam wellPosedModel " << wModel.first() << ' '
        << wModel.second() << endl;
}


// ************************************************************************* //
