// slumpMixtureFoam: fields and properties

Info<< "Reading field p_rgh\n" << endl;
volScalarField p_rgh
(
    IOobject("p_rgh", runTime.timeName(), mesh,
        IOobject::MUST_READ, IOobject::AUTO_WRITE),
    mesh
);

Info<< "Reading field U\n" << endl;
volVectorField U
(
    IOobject("U", runTime.timeName(), mesh,
        IOobject::MUST_READ, IOobject::AUTO_WRITE),
    mesh
);

#include "createPhi.H"

Info<< "Reading field alpha.solid\n" << endl;
volScalarField alphaS
(
    IOobject("alpha.solid", runTime.timeName(), mesh,
        IOobject::MUST_READ, IOobject::AUTO_WRITE),
    mesh
);

Info<< "Reading field p_excess\n" << endl;
volScalarField pe
(
    IOobject("p_excess", runTime.timeName(), mesh,
        IOobject::MUST_READ, IOobject::AUTO_WRITE),
    mesh
);

Info<< "Reading mixtureProperties\n" << endl;
IOdictionary mixtureProperties
(
    IOobject("mixtureProperties", runTime.constant(), mesh,
        IOobject::MUST_READ, IOobject::NO_WRITE)
);

// Constituents
const dimensionedScalar rhoS
(
    "rhoS", dimDensity, mixtureProperties.get<scalar>("rhoS")
);
const dimensionedScalar rhoF
(
    "rhoF", dimDensity, mixtureProperties.get<scalar>("rhoF")
);
const dimensionedScalar etaF
(
    "etaF", dimDynamicViscosity, mixtureProperties.get<scalar>("etaF")
);
const scalar dGrain(mixtureProperties.get<scalar>("d"));

// Contacts exist above phiContact; MULES keeps phi in [0, phiMax]
const scalar phiContact(mixtureProperties.get<scalar>("phiContact"));
const scalar phiMax(mixtureProperties.get<scalar>("phiMax"));
// Compression of the pile's surface in the advection of phi (solidEqn.H):
// interFoam's cAlpha, 0 (off) to about 1
const scalar cAlpha(mixtureProperties.lookupOrDefault<scalar>("cAlpha", 0.0));
if (cAlpha < 0 || cAlpha > 4)
{
    FatalIOErrorInFunction(mixtureProperties)
        << "cAlpha " << cAlpha << ": valid is [0, 4]" << exit(FatalIOError);
}
// interFoam's stabilisation of the interface normal, 1e-8 over a cell size
const dimensionedScalar deltaN
(
    "deltaN", 1e-8/pow(average(mesh.V()), 1.0/3.0)
);

// Skeleton compressibility mv [1/Pa] (Terzaghi's coefficient of volume
// compressibility).  The initial excess pore pressure: "read" (the file;
// 0 is a pile whose buoyant weight rests on its contacts) or "undrained"
// (the whole load on the liquid, set after the first pressure solve: a
// fresh deposit, Terzaghi's initial condition)
const dimensionedScalar mv
(
    "mv", dimless/dimPressure, mixtureProperties.get<scalar>("compressibility")
);
const word initialExcess
(
    mixtureProperties.lookupOrDefault<word>("initialExcessPressure", "read")
);
if (initialExcess != "read" && initialExcess != "undrained")
{
    FatalIOErrorInFunction(mixtureProperties)
        << "initialExcessPressure " << initialExcess
        << ": valid are read, undrained" << exit(FatalIOError);
}
// Consolidation: "coupled" keeps the loading of the skeleton by the change of
// the total load, mv DsigmaBar/Dt; "uncoupled" drops it (Terzaghi's and
// Rendulic's assumption of a constant total stress; exact for a uniform 1-D
// layer).  Why uncoupled exists: sigmaBar comes from the mixture pressure,
// which in the frictional cells carries the PISO corrector's grid-scale noise,
// of order etaEff times the predictor's divergence error over a cell (etaEff
// up to 10^5 times etaF).  Its time derivative drives pe, the drift, phi and
// the density back into the pressure; on fine meshes this loop diverges
// (docs/submerged-continuum.md, "Stability on fine meshes")
const word consolidation
(
    mixtureProperties.lookupOrDefault<word>("consolidation", "coupled")
);
if (consolidation != "coupled" && consolidation != "uncoupled")
{
    FatalIOErrorInFunction(mixtureProperties)
        << "consolidation " << consolidation
        << ": valid are coupled, uncoupled" << exit(FatalIOError);
}
const bool coupledConsolidation(consolidation == "coupled");
// The first step's pressure solve sets up the load: its change of sigmaBar
// is not a loading of the skeleton
bool firstStep = true;

// Permeability
const dictionary& permDict = mixtureProperties.subDict("permeability");
const word permModel(permDict.get<word>("model"));
scalar permA = 0, permChi = 0, permPhiLow = 0, permPhiHigh = 1;
if (permModel == "KozenyCarman")
{
    permA = permDict.get<scalar>("A");
}
else if (permModel == "DiFelice")
{
    permChi = permDict.lookupOrDefault<scalar>("chi", 3.7);
}
else if (permModel == "DiFeliceBeetstra")
{
    // The CFD-DEM blend's Stokes limit: the resistances 1/k of Di Felice and
    // of Kozeny-Carman (Beetstra's bed, A = 180) joined by the same smooth
    // step in phi as the drag (dragModels/DiFeliceBeetstra)
    permChi = permDict.lookupOrDefault<scalar>("chi", 3.7);
    permA = permDict.lookupOrDefault<scalar>("A", 180);
    permPhiLow = permDict.lookupOrDefault<scalar>("phiLow", 0.50);
    permPhiHigh = permDict.lookupOrDefault<scalar>("phiHigh", 0.55);
    if (!(permPhiLow >= 0 && permPhiHigh > permPhiLow && permPhiHigh < 1))
    {
        FatalIOErrorInFunction(permDict)
            << "DiFeliceBeetstra needs 0 <= phiLow < phiHigh < 1" << exit(FatalIOError);
    }
}
else
{
    FatalIOErrorInFunction(permDict)
        << "permeability model " << permModel
        << ": valid are KozenyCarman, DiFelice, DiFeliceBeetstra" << exit(FatalIOError);
}

// mu(J) rheology and Pailha-Pouliquen dilatancy
const dictionary& rheoDict = mixtureProperties.subDict("rheology");
const scalar mu1(rheoDict.get<scalar>("mu1"));
const scalar mu2(rheoDict.get<scalar>("mu2"));
const scalar J0(rheoDict.get<scalar>("J0"));
const dimensionedScalar etaMax
(
    "etaMax", dimDynamicViscosity, rheoDict.get<scalar>("etaMax")
);
const scalar dilatancyK(rheoDict.get<scalar>("K"));
const scalar phiC(rheoDict.get<scalar>("phiC"));
const scalar phiEqB(rheoDict.lookupOrDefault<scalar>("b", 1.0));
// The contact pressure added in J = etaF gammaDot/(ps + psMin) [Pa]: about
// one grain layer's buoyant weight (the case writer's default).  It keeps J
// finite where the skeleton is liquefied (ps = 0)
const dimensionedScalar psMin
(
    "psMin", dimPressure, rheoDict.lookupOrDefault<scalar>("psMin", 0.0)
);
if (psMin.value() < 0)
{
    FatalIOErrorInFunction(rheoDict)
        << "psMin " << psMin.value() << ": valid is >= 0 [Pa]"
        << exit(FatalIOError);
}

// As in the dry solver: an optional uniform acceleration (periodic
// directions), the explicit transpose stress, the divergence limit
const dimensionedVector bodyAcceleration
(
    "bodyAcceleration", dimAcceleration,
    mixtureProperties.lookupOrDefault<vector>("bodyAcceleration", Zero)
);
const Switch transposeStress
(
    mixtureProperties.lookupOrDefault<Switch>("transposeStress", true)
);
const scalar uMaxAllowed
(
    mixtureProperties.lookupOrDefault<scalar>("uMaxAllowed", 100)
);
// Penalty that holds pe = sigmaBar where there are no contacts, relative to
// the cell's own diffusion rate (k/etaF)/dx^2
const scalar penaltyFactor
(
    mixtureProperties.lookupOrDefault<scalar>("penaltyFactor", 1e3)
);

Info<< "slumpMixtureFoam: rhoS " << rhoS.value() << " rhoF " << rhoF.value()
    << " etaF " << etaF.value() << " d " << dGrain
    << " phiContact " << phiContact << " phiMax " << phiMax
    << " cAlpha " << cAlpha
    << " mv " << mv.value() << " permeability " << permModel
    << " mu1 " << mu1 << " mu2 " << mu2 << " J0 " << J0
    << " K " << dilatancyK << " phiC " << phiC << " b " << phiEqB
    << " psMin " << psMin.value()
    << " etaMax " << etaMax.value()
    << " initialExcessPressure " << initialExcess
    << " consolidation " << consolidation << endl;

#include "readGravitationalAcceleration.H"
#include "readhRef.H"
#include "gh.H"

volScalarField rho
(
    IOobject("rho", runTime.timeName(), mesh,
        IOobject::NO_READ, IOobject::NO_WRITE),
    rhoF + alphaS*(rhoS - rhoF)
);
rho.oldTime();

// The density the bodyAcceleration acts on (../solver/UEqn.H, pEqn.H): the
// excess over the liquid, rho - rhoF.  In a periodic (tilted) cell the
// liquid's own share is carried by the mean pressure gradient of a closed
// tank, rhoF g sin(theta) along the slope, which p_rgh cannot hold
volScalarField rhoBody
(
    IOobject("rhoBody", runTime.timeName(), mesh,
        IOobject::NO_READ, IOobject::NO_WRITE),
    rho - rhoF
);

// Volume flux of the solid (the grains' velocity at the faces) and the
// mixture's mass flux
surfaceScalarField alphaPhiS
(
    IOobject("alphaPhiS", runTime.timeName(), mesh,
        IOobject::NO_READ, IOobject::NO_WRITE),
    phi*fvc::interpolate(alphaS)
);
surfaceScalarField rhoPhi
(
    IOobject("rhoPhi", runTime.timeName(), mesh,
        IOobject::NO_READ, IOobject::NO_WRITE),
    fvc::interpolate(rho)*phi
);

volScalarField p
(
    IOobject("p", runTime.timeName(), mesh,
        IOobject::NO_READ, IOobject::AUTO_WRITE),
    p_rgh + rho*gh
);

label pRefCell = 0;
scalar pRefValue = 0.0;
setRefCell(p, p_rgh, pimple.dict(), pRefCell, pRefValue);

if (p_rgh.needReference())
{
    p += dimensionedScalar
    (
        "p", p.dimensions(), pRefValue - getRefCellValue(p, pRefCell)
    );
    p_rgh = p - rho*gh;
}

mesh.setFluxRequired(p_rgh.name());
mesh.setFluxRequired(alphaS.name());

#include "hydrostaticStart.H"

// The mixture's load above the liquid's hydrostatics, p - rhoF g h (the
// liquid at p = 0 at hRef): the contact plus the excess pore pressure
volScalarField sigmaBar
(
    IOobject("sigmaBar", runTime.timeName(), mesh,
        IOobject::NO_READ, IOobject::NO_WRITE),
    p_rgh + (rho - rhoF)*gh
);
sigmaBar.oldTime();

// Contact indicator (1 where phi > phiContact)
volScalarField contact
(
    IOobject("contact", runTime.timeName(), mesh,
        IOobject::NO_READ, IOobject::NO_WRITE),
    pos(alphaS - phiContact)
);

// Contact (effective) pressure ps = sigmaBar - pe >= 0, zero without contacts
volScalarField ps
(
    IOobject("p_contact", runTime.timeName(), mesh,
        IOobject::NO_READ, IOobject::AUTO_WRITE),
    contact*max(sigmaBar - pe, dimensionedScalar(dimPressure, Zero))
);

// k/etaF at the cells (permeability over the liquid's viscosity)
volScalarField kByEta
(
    IOobject("kByEta", runTime.timeName(), mesh,
        IOobject::NO_READ, IOobject::AUTO_WRITE),
    mesh,
    dimensionedScalar(dimVolume*dimTime/dimMass, Zero)
);

volScalarField gammaDot
(
    IOobject("gammaDot", runTime.timeName(), mesh,
        IOobject::NO_READ, IOobject::AUTO_WRITE),
    mesh,
    dimensionedScalar(dimless/dimTime, Zero)
);

volScalarField viscousNumber
(
    IOobject("J", runTime.timeName(), mesh,
        IOobject::NO_READ, IOobject::AUTO_WRITE),
    mesh,
    dimensionedScalar(dimless, Zero)
);

volScalarField tanPsi
(
    IOobject("tanPsi", runTime.timeName(), mesh,
        IOobject::NO_READ, IOobject::AUTO_WRITE),
    mesh,
    dimensionedScalar(dimless, Zero)
);

// d tan(psi)/d pe at fixed load (updateMixtureViscosity.H)
volScalarField dTanPsiDpe
(
    IOobject("dTanPsiDpe", runTime.timeName(), mesh,
        IOobject::NO_READ, IOobject::NO_WRITE),
    mesh,
    dimensionedScalar(dimless/dimPressure, Zero)
);

volScalarField muEff
(
    IOobject("muEff", runTime.timeName(), mesh,
        IOobject::NO_READ, IOobject::AUTO_WRITE),
    mesh,
    etaF
);

// k(phi)/etaF with phi floored at phiFloor: KozenyCarman d^2 (1-phi)^3 /
// (A phi^2), or the Stokes limit of the engine's DiFelice drag per grain,
// (pi/8) 4.8^2 etaF d (1-phi)^(1-chi) on the interstitial slip, times
// 6 phi/(pi d^3) grains per volume: k = (1-phi)^2 etaF/beta
auto kOverEta = [&](const scalar phiFloor) -> tmp<volScalarField>
{
    const volScalarField a(max(alphaS, phiFloor));
    const dimensionedScalar d2("d2", dimArea, sqr(dGrain));
    if (permModel == "KozenyCarman")
    {
        return d2*pow3(1.0 - a)/(permA*sqr(a))/etaF;
    }
    if (permModel == "DiFeliceBeetstra")
    {
        const volScalarField s
        (
            min(max((a - permPhiLow)/(permPhiHigh - permPhiLow), scalar(0)), scalar(1))
        );
        const volScalarField w(sqr(s)*(3.0 - 2.0*s));
        return d2/
        (
            (1.0 - w)*17.28*a/pow(1.0 - a, 1.0 + permChi)
          + w*permA*sqr(a)/pow3(1.0 - a)
        )/etaF;
    }
    return d2*pow(1.0 - a, 1.0 + permChi)/(17.28*a)/etaF;
};

#include "updatePermeability.H"

// The Darcy conductance at the faces, the harmonic mean of k/etaF (a face is
// as permeable as its tighter side), and the grains' volume flux
// phi + kf snGrad(pe) |Sf| (us = U + (k/etaF) grad pe) from the current pe
auto faceKByEta = [&]() -> tmp<surfaceScalarField>
{
    return tmp<surfaceScalarField>
    (
        new surfaceScalarField("kf", 1.0/fvc::interpolate(1.0/kByEta))
    );
};
auto grainFlux = [&]() -> tmp<surfaceScalarField>
{
    return tmp<surfaceScalarField>
    (
        new surfaceScalarField
        (
            "phiUs", phi + faceKByEta()*fvc::snGrad(pe)*mesh.magSf()
        )
    );
};

// A cell's squared size, V^(2/3) (the 2-D meshes are one square cell thick)
volScalarField cellArea
(
    IOobject("cellArea", runTime.timeName(), mesh,
        IOobject::NO_READ, IOobject::NO_WRITE),
    mesh,
    dimensionedScalar(dimArea, Zero)
);
cellArea.primitiveFieldRef() = pow(mesh.V().field(), 2.0/3.0);
forAll(cellArea.boundaryField(), patchi)
{
    cellArea.boundaryFieldRef()[patchi] ==
        cellArea.boundaryField()[patchi].patchInternalField();
}

#include "writeCellCentres.H"
