"""Backends: how slumplab talks to the solvers it does not own.

* :mod:`.mpi`: the one MPI launcher and environment;
* :mod:`.liggghts`: LIGGGHTS input pieces (index variables, material tables, grain templates)
  and the runner that watches a LIGGGHTS run;
* :mod:`.openfoam`: OpenFOAM dictionaries and fields from Python values, the box mesh, and the
  runner of OpenFOAM tools and solvers (blockMesh, decomposePar, solver, reconstructPar, logs);
* :mod:`.cfddem_case`: a case of our coupled solver ``slumpCfdDemFoam`` (its fluid side through
  :mod:`.openfoam`, its LIGGGHTS side through :mod:`.liggghts`).

Backends know file formats and processes, not physics: they take plain numbers.
"""
