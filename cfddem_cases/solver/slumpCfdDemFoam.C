/*---------------------------------------------------------------------------*\
    slumplab: slumpCfdDemFoam

Application
    slumpCfdDemFoam

Description
    Unresolved CFD-DEM: an incompressible Newtonian fluid, volume-averaged
    (set II of Zhou et al. 2010, J. Fluid Mech. 661, 482; "model A"), solved
    by PISO on a uniform Cartesian mesh, coupled in the same process to
    LIGGGHTS (library_cfd_coupling.h; fixes couple/cfd mpi and
    couple/cfd/force/implicit) on a duplicate of MPI_COMM_WORLD.

    Fluid (kinematic, p = p_t/rho - g.x + a.x the pressure less its
    hydrostatic part and less an optional imposed uniform mean gradient
    -rho a, a = fluidAcceleration of couplingProperties, default zero):
        d(eps)/dt + div(eps U) = 0
        d(eps U)/dt + div(eps U U) - div(eps tau)
            = -eps grad p + eps a - Kf (U - Us)
    Grain:
        m dv/dt = m g + F_contact + beta (u_f - v) - V grad p_t + V div tau
    with grad p_t = rho (grad p + g - a), so both phases feel the imposed
    gradient (a periodic cell can be driven by it).  The drag is implicit on
    both sides (fluid: fvm::Sp; grain: LIGGGHTS applies Ksl (u_f - v) with
    its current v every DEM step); buoyancy is carried by -V grad p_t only.
    See docs/validation-cfddem.md.

    Run in the case folder: constant/couplingProperties, constant/
    transportProperties (rho, nu), constant/g and the LIGGGHTS input.

\*---------------------------------------------------------------------------*/

#include <mpi.h>

#include "fvCFD.H"
#include "pisoControl.H"
#include "clockTime.H"
#include "cfdDemCoupling.H"

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

int main(int argc, char *argv[])
{
    argList::addNote
    (
        "Unresolved CFD-DEM (volume-averaged Navier-Stokes, set II) coupled"
        " to LIGGGHTS in the same process"
    );

    #include "setRootCaseLists.H"
    #include "createTime.H"
    #include "createMesh.H"

    pisoControl piso(mesh);

    #include "createFields.H"

    autoPtr<cfdDemCoupling> coupling
    (
        new cfdDemCoupling(mesh, rho, nu, g.value())
    );

    // Imposed mean pressure gradient -rho a (kinematic: the fluid's body
    // force eps a); the coupling hands g - a to the grains' force models
    const dimensionedVector fluidAcceleration
    (
        "fluidAcceleration",
        dimAcceleration,
        coupling->fluidAcceleration()
    );

    // The fluid steps one coupling interval at a time
    const scalar dtCouple = coupling->couplingTimeStep();
    if (mag(runTime.deltaTValue() - dtCouple) > 1e-9*dtCouple)
    {
        Info<< "deltaT " << runTime.deltaTValue() << " s set to the coupling"
            << " interval " << dtCouple << " s" << endl;
    }
    runTime.setDeltaT(dtCouple);

    // Initial exchange: eps from the grains, forces for the first DEM run
    coupling->voidFraction(eps);
    eps.oldTime();
    coupling->liquidViscosity(eps, nu, nuEps);
    surfaceScalarField epsf("epsf", fvc::interpolate(eps));
    surfaceScalarField epsPhi("epsPhi", epsf*phi);
    coupling->dragCoefficients(U, eps, Kf, KfUs);
    coupling->grainForces(U, p, eps, Kf, KfUs);

    Info<< "\nStarting time loop\n" << endl;

    while (runTime.loop())
    {
        Info<< "Time = " << runTime.timeName() << nl << endl;

        coupling->evolveDem();

        coupling->voidFraction(eps);
        coupling->liquidViscosity(eps, nu, nuEps);
        epsf = fvc::interpolate(eps);
        epsPhi = epsf*phi;

        coupling->dragCoefficients(U, eps, Kf, KfUs);
        coupling->stabilisationReaction(bedReaction);

        clockTime fluidClock;
        #include "UEqn.H"

        while (piso.correct())
        {
            #include "pEqn.H"
        }
        coupling->addFluidTime(fluidClock.elapsedTime());

        coupling->grainForces(U, p, eps, Kf, KfUs);

        if (runTime.writeTime())
        {
            pTotal = rho*(p + ((g - fluidAcceleration) & mesh.C()));
        }
        runTime.write();

        runTime.printExecutionTime(Info);
    }

    coupling->report();

    // LIGGGHTS goes before MPI does
    coupling.clear();

    Info<< "End\n" << endl;

    return 0;
}


// ************************************************************************* //
