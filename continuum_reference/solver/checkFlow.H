// slumpMuIFoam: stop when the flow is no longer finite; report the share of
// the granular volume outside the well-posed window of I
{
    const scalar uMax = gMax(mag(U.primitiveField())());
    if (!(uMax < uMaxAllowed))
    {
        FatalErrorInFunction
            << "slumpMuIFoam: the velocity is no longer finite (max |U| = "
            << uMax << " m/s, limit uMaxAllowed = " << uMaxAllowed
            << " m/s) at t = " << runTime.timeName() << " s with rheology "
            << rheology->type() << ". "
            << (
                   rheology->type() == "plainMuI"
                 ? "Plain mu(I) without a viscosity cap is ill posed and"
                   " singular in static zones; use capFloorMuI or"
                   " partialRegularisationMuI."
                 : "With the viscosity cap the pressure-velocity coupling"
                   " is stiff: raise nCorrectors/nOuterCorrectors (PIMPLE),"
                   " lower maxCo, or lower etaMax."
               )
            << exit(FatalError);
    }

    scalar vGran = 0, vLow = 0, vHigh = 0;
    const scalarField& a = alpha1.primitiveField();
    const scalarField& In = inertialNumber.primitiveField();
    const scalarField& V = mesh.V();
    const scalar lo = wellPosed.first(), hi = wellPosed.second();
    forAll(a, celli)
    {
        if (a[celli] > 0.5)
        {
            vGran += V[celli];
            if (In[celli] < lo) vLow += V[celli];
            else if (In[celli] > hi) vHigh += V[celli];
        }
    }
    reduce(vGran, sumOp<scalar>());
    reduce(vLow, sumOp<scalar>());
    reduce(vHigh, sumOp<scalar>());
    granularVolTime += vGran*runTime.deltaTValue();
    illPosedVolTime += (vLow + vHigh)*runTime.deltaTValue();

    if (runTime.writeTime())
    {
        Info<< "slumpMuIFoam t " << runTime.timeName()
            << " Umax " << uMax
            << " Imax " << gMax(In)
            << " etaMaxUsed " << gMax(etaGranular.primitiveField())
            << endl;
        if (vLow + vHigh > 0)
        {
            Info<< "slumpMuIFoam WARNING: I outside the well-posed window "
                << lo << " < I < " << hi
                << " (Barker et al. 2015) in "
                << 100*(vLow + vHigh)/max(vGran, VSMALL)
                << " % of the granular volume (below: "
                << 100*vLow/max(vGran, VSMALL) << " %, above: "
                << 100*vHigh/max(vGran, VSMALL) << " %) at t = "
                << runTime.timeName() << endl;
        }
    }
}
