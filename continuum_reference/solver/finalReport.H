// slumpMuIFoam: time-averaged share of the granular volume outside the window
Info<< "slumpMuIFoam illPosedFraction "
    << illPosedVolTime/max(granularVolTime, VSMALL) << nl
    << "slumpMuIFoam completed 1" << endl;
