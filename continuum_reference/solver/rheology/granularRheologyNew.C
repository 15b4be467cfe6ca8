/*---------------------------------------------------------------------------*\
    slumplab: slumpMuIFoam
\*---------------------------------------------------------------------------*/

#include "granularRheology.H"

// * * * * * * * * * * * * * * * * Selectors * * * * * * * * * * * * * * * * //

Foam::autoPtr<Foam::granularRheology> Foam::granularRheology::New
(
    const dictionary& dict,
    const scalar d,
    const scalar rhoS,
    const scalar rhoBulk,
    const scalar g
)
{
    const word modelType(dict.get<word>("model"));

    Info<< "Selecting granular rheology " << modelType << endl;

    auto cstrIter = dictionaryConstructorTablePtr_->cfind(modelType);

    if (!cstrIter.found())
    {
        FatalIOErrorInLookup
        (
            dict,
            "granularRheology",
            modelType,
            *dictionaryConstructorTablePtr_
        ) << exit(FatalIOError);
    }

    return autoPtr<granularRheology>(cstrIter()(dict, d, rhoS, rhoBulk, g));
}


// ************************************************************************* //
