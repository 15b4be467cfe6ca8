/*---------------------------------------------------------------------------*\
    slumplab: slumpCfdDemFoam -- LIGGGHTS side of the coupling

    Includes LIGGGHTS headers only (no OpenFOAM headers in this file).
\*---------------------------------------------------------------------------*/

#include "liggghtsWrapper.H"

#include <liggghts/lammps.h>
#include <liggghts/input.h>
#include <liggghts/atom.h>
#include <liggghts/update.h>
#include <liggghts/modify.h>
#include <liggghts/fix.h>
#include <liggghts/memory.h>
#include <liggghts/library_cfd_coupling.h>

#include <cstring>
#include <vector>

namespace
{

LAMMPS_NS::LAMMPS* lmpOf(void* p)
{
    return static_cast<LAMMPS_NS::LAMMPS*>(p);
}

} // End anonymous namespace


// * * * * * * * * * * * * * * * * Constructors  * * * * * * * * * * * * * * //

Foam::liggghtsWrapper::liggghtsWrapper
(
    MPI_Comm comm,
    const std::string& inputFile,
    const std::string& logFile
)
:
    lmp_(nullptr),
    comm_(comm),
    x_(nullptr),
    v_(nullptr),
    r_(nullptr),
    Ksl_(nullptr),
    uf_(nullptr),
    fExpl_(nullptr),
    nAlloc_(0)
{
    std::vector<std::string> args
    {
        "liggghts", "-log", logFile, "-screen", "none", "-echo", "log"
    };
    std::vector<char*> argv;
    for (std::string& a : args)
    {
        argv.push_back(&a[0]);
    }
    lmp_ = new LAMMPS_NS::LAMMPS(int(argv.size()), argv.data(), comm_);
    lmpOf(lmp_)->input->file(inputFile.c_str());
}


// * * * * * * * * * * * * * * * * Destructor  * * * * * * * * * * * * * * * //

Foam::liggghtsWrapper::~liggghtsWrapper()
{
    LAMMPS_NS::LAMMPS* lmp = lmpOf(lmp_);
    if (lmp)
    {
        lmp->memory->destroy(x_);
        lmp->memory->destroy(v_);
        lmp->memory->destroy(r_);
        lmp->memory->destroy(Ksl_);
        lmp->memory->destroy(uf_);
        lmp->memory->destroy(fExpl_);
        delete lmp;
    }
}


// * * * * * * * * * * * * * * * Member Functions  * * * * * * * * * * * * * //

void Foam::liggghtsWrapper::command(const std::string& cmd)
{
    // "include" through one() only pushes the file on LIGGGHTS' input
    // stack, which nothing reads after the main script: run the file here
    const std::string inc("include ");
    if (cmd.compare(0, inc.size(), inc) == 0)
    {
        std::string name = cmd.substr(inc.size());
        name.erase(0, name.find_first_not_of(" \t"));
        name.erase(name.find_last_not_of(" \t") + 1);
        lmpOf(lmp_)->input->file(name.c_str());
        return;
    }
    lmpOf(lmp_)->input->one(cmd.c_str());
}


int Foam::liggghtsWrapper::tagMax() const
{
    return liggghts_get_maxtag(lmp_);
}


double Foam::liggghtsWrapper::nGrains() const
{
    return double(lmpOf(lmp_)->atom->natoms);
}


double Foam::liggghtsWrapper::timeStep() const
{
    return lmpOf(lmp_)->update->dt;
}


void Foam::liggghtsWrapper::allocate()
{
    const int n = tagMax();
    if (n == nAlloc_ && x_)
    {
        return;
    }
    // allocate_external_double sizes by the keyword "nparticles" (tagMax)
    // and grows existing arrays in place
    allocate_external_double(x_, 3, "nparticles", 0.0, lmp_);
    allocate_external_double(v_, 3, "nparticles", 0.0, lmp_);
    allocate_external_double(r_, 1, "nparticles", 0.0, lmp_);
    allocate_external_double(Ksl_, 1, "nparticles", 0.0, lmp_);
    allocate_external_double(uf_, 3, "nparticles", 0.0, lmp_);
    allocate_external_double(fExpl_, 3, "nparticles", 0.0, lmp_);
    nAlloc_ = n;
}


void Foam::liggghtsWrapper::push()
{
    allocate();
    void* px = x_;
    void* pv = v_;
    void* pr = r_;
    data_liggghts_to_of("x", "vector-atom", lmp_, px, "double");
    data_liggghts_to_of("v", "vector-atom", lmp_, pv, "double");
    data_liggghts_to_of("radius", "scalar-atom", lmp_, pr, "double");
}


void Foam::liggghtsWrapper::clearPull()
{
    allocate();
    std::memset(Ksl_[0], 0, sizeof(double)*nAlloc_);
    std::memset(uf_[0], 0, 3*sizeof(double)*nAlloc_);
    std::memset(fExpl_[0], 0, 3*sizeof(double)*nAlloc_);
}


void Foam::liggghtsWrapper::pull()
{
    data_of_to_liggghts("Ksl", "scalar-atom", lmp_, Ksl_, "double");
    data_of_to_liggghts("uf", "vector-atom", lmp_, uf_, "double");
    data_of_to_liggghts("dragforce", "vector-atom", lmp_, fExpl_, "double");
}


void Foam::liggghtsWrapper::appliedForce
(
    double implicitPart[3],
    double explicitPart[3]
) const
{
    LAMMPS_NS::LAMMPS* lmp = lmpOf(lmp_);
    const char* me = "slumpCfdDemFoam";
    LAMMPS_NS::Fix* fK = lmp->modify->find_fix_property
    (
        "Ksl", "property/atom", "scalar", 0, 0, me
    );
    LAMMPS_NS::Fix* fU = lmp->modify->find_fix_property
    (
        "uf", "property/atom", "vector", 0, 0, me
    );
    LAMMPS_NS::Fix* fD = lmp->modify->find_fix_property
    (
        "dragforce", "property/atom", "vector", 0, 0, me
    );
    const double* K = fK->vector_atom;
    double** uf = fU->array_atom;
    double** fd = fD->array_atom;
    double** v = lmp->atom->v;

    double local[6] = {0, 0, 0, 0, 0, 0};
    for (int i = 0; i < lmp->atom->nlocal; ++i)
    {
        for (int j = 0; j < 3; ++j)
        {
            local[j] += K[i]*(uf[i][j] - v[i][j]);
            local[3 + j] += fd[i][j];
        }
    }
    double global[6];
    MPI_Allreduce(local, global, 6, MPI_DOUBLE, MPI_SUM, comm_);
    for (int j = 0; j < 3; ++j)
    {
        implicitPart[j] = global[j];
        explicitPart[j] = global[3 + j];
    }
}


// ************************************************************************* //
