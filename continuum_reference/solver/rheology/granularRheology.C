/*---------------------------------------------------------------------------*\
    slumplab: slumpMuIFoam
\*---------------------------------------------------------------------------*/

#include "granularRheology.H"

// * * * * * * * * * * * * * * Static Data Members * * * * * * * * * * * * * //

namespace Foam
{
    defineTypeNameAndDebug(granularRheology, 0);
    defineRunTimeSelectionTable(granularRheology, dictionary);
}

const Foam::wordList Foam::granularRheology::inertialDensityNames
({
    "grain",
    "bulk"
});


// * * * * * * * * * * * * * Static Member Functions * * * * * * * * * * * //

namespace Foam
{
    //- The density of I named by the keyword inertialDensity of dict
    static scalar selectInertialDensity
    (
        const dictionary& dict,
        const word& name,
        const scalar rhoS,
        const scalar rhoBulk
    )
    {
        if (name == "grain")
        {
            return rhoS;
        }
        if (name == "bulk")
        {
            return rhoBulk;
        }
        FatalIOErrorInFunction(dict)
            << "unknown inertialDensity " << name << "; valid words: "
            << granularRheology::inertialDensityNames << exit(FatalIOError);
        return rhoS;
    }
}


// * * * * * * * * * * * * * * * * Constructors  * * * * * * * * * * * * * * //

Foam::granularRheology::granularRheology
(
    const dictionary& dict,
    const word& type,
    const scalar d,
    const scalar rhoS,
    const scalar rhoBulk,
    const scalar g
)
:
    coeffs_(dict.optionalSubDict(type + "Coeffs")),
    muS_("muS", dimless, coeffs_),
    mu2_("mu2", dimless, coeffs_),
    I0_("I0", dimless, coeffs_),
    d_(d),
    rhoS_(rhoS),
    inertialDensity_
    (
        dict.lookupOrDefault<word>("inertialDensity", "grain")
    ),
    rhoI_(selectInertialDensity(dict, inertialDensity_, rhoS, rhoBulk)),
    g_(g),
    etaMax_("etaMax", dimDynamicViscosity, GREAT, coeffs_),
    etaMinCoeff_("etaMinCoeff", dimless, 1.0, coeffs_),
    // The floor of Lagree et al. 2011: a grain-scale viscosity
    // rho d sqrt(g d), times a coefficient
    etaMin_
    (
        "etaMin",
        dimDynamicViscosity,
        etaMinCoeff_.value()*rhoBulk*d*sqrt(g*d)
    ),
    gammaDotSmall_("gammaDotSmall", inv(dimTime), 1e-12, coeffs_)
{
    const scalar muS = muS_.value();
    const scalar mu2 = mu2_.value();
    const scalar I0 = I0_.value();
    if (!(muS > 0 && mu2 > muS && I0 > 0))
    {
        FatalIOErrorInFunction(coeffs_)
            << "need 0 < muS < mu2 and I0 > 0; got muS " << muS
            << ", mu2 " << mu2 << ", I0 " << I0 << exit(FatalIOError);
    }
    if (!(etaMax_.value() > etaMin_.value()))
    {
        FatalIOErrorInFunction(coeffs_)
            << "need etaMax > etaMin; got etaMax " << etaMax_.value()
            << ", etaMin " << etaMin_.value() << exit(FatalIOError);
    }
}


// * * * * * * * * * * * * * * * Member Functions  * * * * * * * * * * * * * //

Foam::scalar Foam::granularRheology::muJop(const scalar I) const
{
    const scalar muS = muS_.value();
    if (I <= 0)
    {
        return muS;
    }
    return muS + (mu2_.value() - muS)/(1.0 + I0_.value()/I);
}


Foam::scalar Foam::granularRheology::etaRaw
(
    const scalar gammaDot,
    const scalar p
) const
{
    const scalar I = inertialNumber(gammaDot, p);
    return mu(I)*max(p, scalar(0))/max(gammaDot, gammaDotSmall_.value());
}


Foam::scalar Foam::granularRheology::inertialNumber
(
    const scalar gammaDot,
    const scalar p
) const
{
    // p -> 0 at the free surface: a tiny pressure floor keeps I finite
    // there (mu(I) saturates at mu2 anyway)
    const scalar pPos = max(p, 1e-12*rhoS_*g_*d_);
    return gammaDot*d_/sqrt(pPos/rhoI_);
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
        << "slumpMuIFoam muS " << muS_.value() << nl
        << "slumpMuIFoam mu2 " << mu2_.value() << nl
        << "slumpMuIFoam I0 " << I0_.value() << nl
        << "slumpMuIFoam d " << d_ << nl
        << "slumpMuIFoam rhoS " << rhoS_ << nl
        << "slumpMuIFoam inertialDensity " << inertialDensity_ << nl
        << "slumpMuIFoam rhoI " << rhoI_ << nl
        << "slumpMuIFoam etaMax " << etaMax_.value() << nl
        << "slumpMuIFoam etaMin " << etaMin_.value() << nl
        << "slumpMuIFoam wellPosedPlain " << wPlain.first() << ' '
        << wPlain.second() << nl
        << "slumpMuIFoam wellPosedModel " << wModel.first() << ' '
        << wModel.second() << endl;
}


// ************************************************************************* //
