/*---------------------------------------------------------------------------*\
    slumplab: slumpCfdDemFoam
\*---------------------------------------------------------------------------*/

#include "couplingForce.H"

// * * * * * * * * * * * * * * * * Selectors * * * * * * * * * * * * * * * * //

Foam::autoPtr<Foam::couplingForce> Foam::couplingForce::New
(
    const word& modelType,
    const dictionary& dict,
    const scalar rho,
    const vector& g
)
{
    Info<< "Selecting coupling force " << modelType << endl;

    auto cstrIter = dictionaryConstructorTablePtr_->cfind(modelType);

    if (!cstrIter.found())
    {
        FatalIOErrorInLookup
        (
            dict,
            "couplingForce",
            modelType,
            *dictionaryConstructorTablePtr_
        ) << exit(FatalIOError);
    }

    return autoPtr<couplingForce>(cstrIter()(dict, rho, g));
}


// ************************************************************************* //
