Info<< "Reading transportProperties\n" << endl;

IOdictionary transportProperties
(
    IOobject
    (
        "transportProperties",
        runTime.constant(),
        mesh,
        IOobject::MUST_READ_IF_MODIFIED,
        IOobject::NO_WRITE
    )
);

// Fluid density [kg/m^3] and kinematic viscosity [m^2/s]
const dimensionedScalar rho("rho", dimDensity, transportProperties);
const dimensionedScalar nu("nu", dimViscosity, transportProperties);

#include "readGravitationalAcceleration.H"

Info<< "Reading field p (kinematic pressure minus hydrostatic, p_t/rho - g.x)\n"
    << endl;
volScalarField p
(
    IOobject
    (
        "p",
        runTime.timeName(),
        mesh,
        IOobject::MUST_READ,
        IOobject::AUTO_WRITE
    ),
    mesh
);

Info<< "Reading field U (interstitial fluid velocity)\n" << endl;
volVectorField U
(
    IOobject
    (
        "U",
        runTime.timeName(),
        mesh,
        IOobject::MUST_READ,
        IOobject::AUTO_WRITE
    ),
    mesh
);

// Interstitial face flux U_f . S; the volume flux is epsf*phi
#include "createPhi.H"

label pRefCell = 0;
scalar pRefValue = 0.0;
setRefCell(p, piso.dict(), pRefCell, pRefValue);
mesh.setFluxRequired(p.name());

// Void fraction: zero gradient at walls, constraint types kept
wordList epsTypes(p.boundaryField().types());
forAll(epsTypes, patchi)
{
    if (!polyPatch::constraintType(epsTypes[patchi]))
    {
        epsTypes[patchi] = zeroGradientFvPatchScalarField::typeName;
    }
}

volScalarField eps
(
    IOobject
    (
        "voidfraction",
        runTime.timeName(),
        mesh,
        IOobject::NO_READ,
        IOobject::AUTO_WRITE
    ),
    mesh,
    dimensionedScalar("one", dimless, 1.0),
    epsTypes
);

// The liquid's viscous coefficient eps nu_eff of the momentum equation (eps nu,
// or a suspension viscosity: cfdDemCoupling::liquidViscosity)
volScalarField nuEps
(
    IOobject
    (
        "nuEps",
        runTime.timeName(),
        mesh,
        IOobject::NO_READ,
        IOobject::NO_WRITE
    ),
    mesh,
    dimensionedScalar("nuEps", dimViscosity, nu.value()),
    epsTypes
);
nuEps = eps*nu;

// Semi-implicit drag sink of the fluid: -Kf U + KfUs (kinematic).  Written
// with the fields: rho (Kf U - KfUs) is the drag on the grains per unit
// volume, whose depth profile is the fluid's share of the shear stress in an
// immersed incline (analysis.cfddem.fluid_layers)
volScalarField Kf
(
    IOobject
    (
        "Kf",
        runTime.timeName(),
        mesh,
        IOobject::NO_READ,
        IOobject::AUTO_WRITE
    ),
    mesh,
    dimensionedScalar("zero", inv(dimTime), Zero),
    epsTypes
);

volVectorField KfUs
(
    IOobject
    (
        "KfUs",
        runTime.timeName(),
        mesh,
        IOobject::NO_READ,
        IOobject::AUTO_WRITE
    ),
    mesh,
    dimensionedVector("zero", dimAcceleration, Zero),
    epsTypes
);

// The fluid's share of the bed stabilisation of the last interval
// (kinematic force per volume; cfdDemCoupling::stabilisationReaction)
volVectorField bedReaction
(
    IOobject
    (
        "bedReaction",
        runTime.timeName(),
        mesh,
        IOobject::NO_READ,
        IOobject::NO_WRITE
    ),
    mesh,
    dimensionedVector("zero", dimAcceleration, Zero),
    epsTypes
);

// Total pressure [Pa], written for probes and post-processing
volScalarField pTotal
(
    IOobject
    (
        "pTotal",
        runTime.timeName(),
        mesh,
        IOobject::NO_READ,
        IOobject::AUTO_WRITE
    ),
    rho*(p + (g & mesh.C()))
);
