/*---------------------------------------------------------------------------*\
    slumplab: slumpMixtureFoam

Application
    slumpMixtureFoam

Description
    Mixture-Darcy solver for a granular pile in a liquid (docs/submerged-continuum.md).

    Unknowns: the solid fraction alpha.solid (phi: 0 in the clear liquid),
    the volume-averaged mixture velocity U = phi us + (1 - phi) uf, the
    mixture pressure p (p_rgh form) and the contact pressure p_contact (ps).

    - Mixture: div(U) = 0 (both constituents incompressible) and
          d(rho U)/dt + div(rho U U) = -grad(p) + div(2 muEff D) + rho g,
      rho = rhoF + phi (rhoS - rhoF).  The PIMPLE loop is the dry solver's
      (../solver/UEqn.H; pEqn.H, or pEqnProjection.H with PIMPLE
      { projection yes; }).
    - Darcy: the liquid's slip relative to the grains is
          q = (1 - phi)(uf - us) = -(k/etaF) grad(pe),
      with the excess pore pressure pe = p - p_hydrostatic - ps.  The grains
      move with us = U - q; phi is carried by that flux (MULES, bounded).
    - Skeleton volume change (Pailha & Pouliquen 2009 with a compressible
      skeleton, as Iverson & George 2014): div(us) = gammaDot tan(psi)
      - mv Dps/Dt, tan(psi) = K (phi - phiEq(J)), phiEq = phiC/(1 + b J^1/2).
      With div(us) = div((k/etaF) grad(pe)) this is an equation for ps:
          mv Dps/Dt - div((k/etaF) grad ps)
              = gammaDot tan(psi) - div((k/etaF) grad(p - p_hydrostatic)).
      mv -> 0 is the rigid dilatant skeleton; tan(psi) = 0 is Terzaghi's
      consolidation with cv = k/(etaF mv).  ps >= 0; below phiContact there
      are no contacts (ps = 0, drained: pe = p - p_hydrostatic).
    - Friction on the contact pressure: muEff = etaF + (mu(J) + tan(psi))
      ps / gammaDot, capped at etaMax; mu(J) = mu1 + (mu2 - mu1)/(1 + J0/J),
      J = etaF gammaDot / ps.
    - Permeability (KozenyCarman: d^2 (1-phi)^3 / (A phi^2); DiFelice: the
      Stokes limit of the CFD-DEM engine's drag, d^2 (1-phi)^(1+chi) /
      (17.28 phi), Richardson-Zaki exponent 1 + chi).

    Reports, on lines starting "slumpMixtureFoam": the properties at start
    and at every write time max |U|, the range of ps and pe and the solid
    volume; stops with a FOAM FATAL ERROR naming the cause when the velocity
    is no longer finite.

\*---------------------------------------------------------------------------*/

#include "fvCFD.H"
#include "pimpleControl.H"
#include "MULES.H"

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

int main(int argc, char *argv[])
{
    argList::addNote
    (
        "Mixture-Darcy solver for a dilatant granular pile in a liquid"
    );

    #include "setRootCase.H"
    #include "createTime.H"
    #include "createMesh.H"
    #include "createPimpleControl.H"
    #include "createTimeControls.H"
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
        #include "solidCourantNo.H"
        #include "setDeltaT.H"

        ++runTime;

        Info<< "Time = " << runTime.timeName() << nl << endl;

        while (pimple.loop())
        {
            #include "solidEqn.H"
            #include "updateMixtureViscosity.H"
            #include "UEqn.H"

            while (pimple.correct())
            {
                #include "pressureCorrector.H"
            }

            #include "excessPressureEqn.H"
        }

        #include "checkMixture.H"

        runTime.write();

        runTime.printExecutionTime(Info);
    }

    Info<< "End\n" << endl;

    return 0;
}


// ************************************************************************* //
