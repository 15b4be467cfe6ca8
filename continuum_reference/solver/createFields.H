// slumpMuIFoam: fields and properties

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

Info<< "Reading field alpha.granular\n" << endl;
volScalarField alpha1
(
    IOobject("alpha.granular", runTime.timeName(), mesh,
        IOobject::MUST_READ, IOobject::AUTO_WRITE),
    mesh
);

volScalarField alpha2
(
    IOobject("alpha.ambient", runTime.timeName(), mesh,
        IOobject::NO_READ, IOobject::NO_WRITE),
    1.0 - alpha1
);


Info<< "Reading granularProperties\n" << endl;
IOdictionary granularProperties
(
    IOobject("granularProperties", runTime.constant(), mesh,
        IOobject::MUST_READ_IF_MODIFIED, IOobject::NO_WRITE)
);

// Grain density rhoS and bulk volume fraction phiS: the granular phase
// has the bulk density phiS rhoS; I uses the grain density rhoS
const scalar rhoS(granularProperties.get<scalar>("rhoS"));
const scalar phiS(granularProperties.get<scalar>("phiS"));
const scalar dGrain(granularProperties.get<scalar>("d"));
const dimensionedScalar rho1("rho1", dimDensity, phiS*rhoS);
const dimensionedScalar rho2
(
    "rho2", dimDensity, granularProperties.get<scalar>("rhoAmbient")
);
const dimensionedScalar muAmbient
(
    "muAmbient", dimDynamicViscosity,
    granularProperties.get<scalar>("muAmbient")
);
const dimensionedVector bodyAcceleration
(
    "bodyAcceleration", dimAcceleration,
    granularProperties.lookupOrDefault<vector>("bodyAcceleration", Zero)
);
// Keep the explicit transpose part div(muEff dev2(grad(U)^T)) of the viscous
// stress (needed where the viscosity varies; switchable for diagnosis)
const Switch transposeStress
(
    granularProperties.lookupOrDefault<Switch>("transposeStress", true)
);
// The velocity above which the run is stopped as diverged [m/s]
const scalar uMaxAllowed
(
    granularProperties.lookupOrDefault<scalar>("uMaxAllowed", 100)
);

#include "readGravitationalAcceleration.H"
#include "readhRef.H"
#include "gh.H"

autoPtr<granularRheology> rheology
(
    granularRheology::New
    (
        granularProperties.subDict("rheology"),
        dGrain,
        rhoS,
        rho1.value(),
        mag(g.value() + bodyAcceleration.value())
    )
);
rheology->writeInfo(Info);
const Pair<scalar> wellPosed(rheology->window(false));
const Pair<scalar> wellPosedPlain(rheology->window(true));


volScalarField rho
(
    IOobject("rho", runTime.timeName(), mesh,
        IOobject::NO_READ, IOobject::NO_WRITE),
    alpha1*rho1 + alpha2*rho2
);
rho.oldTime();
// The density the bodyAcceleration acts on (UEqn.H, pEqn.H): all of it here
const volScalarField& rhoBody = rho;

surfaceScalarField rhoPhi
(
    IOobject("rhoPhi", runTime.timeName(), mesh,
        IOobject::NO_READ, IOobject::NO_WRITE),
    fvc::interpolate(rho)*phi
);

surfaceScalarField alphaPhi
(
    IOobject("alphaPhi", runTime.timeName(), mesh,
        IOobject::NO_READ, IOobject::NO_WRITE),
    phi*fvc::interpolate(alpha1)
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
mesh.setFluxRequired(alpha1.name());

#include "hydrostaticStart.H"

// Granular pressure (see the Description of slumpMuIFoam.C)
volScalarField pGranular
(
    IOobject("pGranular", runTime.timeName(), mesh,
        IOobject::NO_READ, IOobject::AUTO_WRITE),
    max(p_rgh + (rho - rho2)*gh, dimensionedScalar(dimPressure, Zero))
);

volScalarField gammaDot
(
    IOobject("gammaDot", runTime.timeName(), mesh,
        IOobject::NO_READ, IOobject::AUTO_WRITE),
    mesh,
    dimensionedScalar(dimless/dimTime, Zero)
);

volScalarField inertialNumber
(
    IOobject("I", runTime.timeName(), mesh,
        IOobject::NO_READ, IOobject::AUTO_WRITE),
    mesh,
    dimensionedScalar(dimless, Zero)
);

volScalarField etaGranular
(
    IOobject("etaGranular", runTime.timeName(), mesh,
        IOobject::NO_READ, IOobject::NO_WRITE),
    mesh,
    dimensionedScalar(dimDynamicViscosity, Zero)
);

volScalarField muEff
(
    IOobject("muEff", runTime.timeName(), mesh,
        IOobject::NO_READ, IOobject::AUTO_WRITE),
    mesh,
    muAmbient
);

#include "writeCellCentres.H"

// Time integral of the granular volume outside the well-posed window
scalar illPosedVolTime = 0;
scalar granularVolTime = 0;
