/*---------------------------------------------------------------------------*\
    slumplab: slumpMuIFoam

Application
    slumpMuIFoam

Description
    Two-phase incompressible VOF solver for dense granular flow in an
    ambient fluid: the phase alpha.granular is a mu(I) viscoplastic fluid
    (see rheology/granularRheology.H), the other phase a Newtonian fluid
    (air).  Interface capturing by MULES with interface compression, PIMPLE
    pressure-velocity coupling in the p_rgh form (PISO, SIMPLEC, or the
    incremental projection of pEqnProjection.H), no surface tension, no
    turbulence.

    Granular pressure.  mu(I) needs the pressure carried by the grain
    contacts.  The granular phase is incompressible, so its isotropic
    stress is the Lagrange multiplier p of the incompressibility
    constraint, as in Jop et al. 2006 and Lagree et al. 2011.  The solver
    uses p minus the ambient fluid's hydrostatic pressure,
        pGranular = max(p - rhoAmbient gh, 0) = max(p_rgh + (rho - rhoAmbient) gh, 0),
    with gh referred to the top of the domain (constant/hRef), where the
    ambient is at p = 0: in air the difference from p is below 0.1 %, and
    the form stays the contact (effective) pressure if the ambient is a
    liquid that carries part of the weight by buoyancy.

    Mixture viscosity: alpha eta + (1 - alpha) muAmbient, alpha clipped to
    [0, 1].  The rate of strain is gammaDot = sqrt(2) |symm(grad U)|.

    bodyAcceleration: an optional uniform acceleration added as rho a to
    the momentum equation (not through p_rgh), for directions that are
    periodic (a tilted-gravity incline), where p_rgh cannot carry gravity.

    Reports, on lines starting "slumpMuIFoam": the rheology and its
    well-posed window at start, and at every write time the share of the
    granular volume with I outside the window (a WARNING, Barker et al.
    2015).  Stops with a FOAM FATAL ERROR naming the cause when the
    velocity is no longer finite or exceeds uMaxAllowed.

\*---------------------------------------------------------------------------*/

#include "fvCFD.H"
#include "pimpleControl.H"
#include "MULES.H"
#include "granularRheology.H"

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

int main(int argc, char *argv[])
{
    argList::addNote
    (
        "Two-phase VOF solver for a mu(I) granular phase in an ambient fluid"
    );

    #include "setRootCase.H"
    #include "createTime.H"
    #include "createMesh.H"
    #include "createPimpleControl.H"
    #include "createTimeControls.H"

    // Interface Courant limit (interfaceCourantNo.H reads it each step)
    scalar maxAlphaCo = maxCo;
    #include "projectionControl.H"
    #include "initContinuityErrs.H"
    #include "createFields.H"
    #include "CourantNo.H"
    #include "setInitialDeltaT.H"

    // * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

    Info<< "\nStarting time loop\n" << endl;

    while (runTime.run())
    {
        #include "readTimeControls.H"
        #include "CourantNo.H"
        #include "interfaceCourantNo.H"
        #include "phaseCourantNo.H"
        #include "setDeltaTInterface.H"

        ++runTime;

        Info<< "Time = " << runTime.timeName() << nl << endl;

        while (pimple.loop())
        {
            #include "alphaEqn.H"
            #include "updateViscosity.H"
            #include "UEqn.H"

            while (pimple.correct())
            {
                #include "pressureCorrector.H"
            }
        }

        #include "checkFlow.H"

        runTime.write();

        runTime.printExecutionTime(Info);
    }

    #include "finalReport.H"

    Info<< "End\n" << endl;

    return 0;
}


// ************************************************************************* //
