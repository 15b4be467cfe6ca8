# slumplab: granular column collapse in air and water.  `make` alone lists the targets.
.PHONY: help setup solvers run test test-unit cg cg-study dem-batch accuracy-dem loose-packing dry-pair dem-resolution dem-walls benchmark-dem calibrate calibrate-immersed dilatancy-immersed calibrate-small clean-runs continuum continuum-study continuum-numerics continuum-vs-dem submerged-continuum submerged-consolidation submerged-convergence cfddem-drag pailha2008
.DEFAULT_GOAL := help

# ---- GLOBALS ----
PROJECT_DIR := $(shell dirname $(realpath $(lastword $(MAKEFILE_LIST))))
PY      := $(PROJECT_DIR)/.venv/bin/python
SCENE   ?= dem_cases/scenes/default.yaml
OUT     ?= runs/default
NP      ?= 2
JOBS    ?= 2
FORCE   ?= 0
FORCE_FLAG := $(if $(filter 1,$(FORCE)),--force,)
SETUP_STAMP := $(PROJECT_DIR)/build/.setup-done
# make continuum: SCENE/OUT when given, else the continuum default scene
CONTINUUM_SCENE := $(if $(filter command line environment,$(origin SCENE)),$(SCENE),continuum_reference/scenes/default.yaml)
CONTINUUM_OUT   := $(if $(filter command line environment,$(origin OUT)),$(OUT),runs/continuum-default)

# ---- COMMANDS ----
## Install everything (Debian packages, OpenFOAM headers + wmake, .venv); seconds when done already
setup: $(SETUP_STAMP)
$(SETUP_STAMP): tools/setup.sh tools/setup_openfoam.sh requirements.txt pyproject.toml
	bash tools/setup.sh
	@mkdir -p $(@D) && touch $@

## Build our OpenFOAM solvers (cfddem_cases/, continuum_reference/) with wmake; incremental
solvers: setup
	bash tools/build_solvers.sh

## Run one scene (default: the a = 2 column, NP MPI ranks) into OUT; SCENE=path OUT=dir FORCE=1
run: solvers
	$(PY) -m slumplab run $(SCENE) --out $(OUT) --np $(NP) $(FORCE_FLAG)

## Run the test suite: unit tests (seconds, no solver) and integration tests (tiny LIGGGHTS and OpenFOAM runs)
test: solvers
	$(PY) -m pytest -q tests/unit tests/integration

## Run the unit tests only (seconds; no solver is run)
test-unit: setup
	$(PY) -m pytest -q tests/unit

## Aspect-ratio sweep a = 0.5 ... 8 of the dry collapse, JOBS runs at once, resumable; then the table
dem-batch: setup
	$(PY) -m slumplab batch dem_cases/batches/aspect_sweep.yaml --jobs $(JOBS) --np $(shell expr $(NP) / $(JOBS) \| 1)
	$(PY) -m slumplab report dem_cases/batches/aspect_sweep.yaml

## Accuracy vs cost of the DEM fidelity knobs (time step, stiffness, grains across L0); table + plot
accuracy-dem: setup
	$(PY) -m slumplab batch dem_cases/batches/accuracy_dem.yaml --jobs $(JOBS) --np 1
	$(PY) -m slumplab report dem_cases/batches/accuracy_dem.yaml

## The loosest dry column per grain friction and rolling friction, the release steps, tall columns (issue 15; docs/dry-packing.md)
loose-packing: setup
	$(PY) -m studies.dry_packing --jobs $(JOBS)

## A loose and a dense dry column at a = 2, three insertions each, maps of dilation and compaction (issue 15; docs/dry-packing.md)
dry-pair: setup
	$(PY) -m studies.dry_pair --jobs $(JOBS)

## Dry runout against grains across L0 (20, 28, 40) and slab thickness, Richardson limit (issue 15; docs/dem-resolution.md; about 85 min with JOBS=2, measured on a shared machine)
dem-resolution: setup
	$(PY) -m studies.dem_resolution --jobs $(JOBS)

## Dry runout against side-wall friction (0-0.5, periodic beside walled) and the walled slab's resolution factor (issue 15; docs/dem-walls.md; about 66 min with JOBS=2, measured on a shared machine)
dem-walls: setup
	$(PY) -m studies.dem_walls --jobs $(JOBS)

## LIGGGHTS throughput at 1 and 2 MPI ranks for the default scene (docs/benchmarks.md)
benchmark-dem: setup
	$(PY) -m studies.dem_benchmark --scene $(SCENE)

## Coarse-graining speed: CoarseGrainer.compute vs a reference loop, 50k grains, 200x100 grid (docs/benchmarks.md)
.PHONY: benchmark-cg
benchmark-cg: setup
	OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 $(PY) -m studies.cg_benchmark --out runs/benchmark-cg --previous 49e1773

## mu(I), phi(I) from steady flows down a rough incline at 4 angles (JOBS at once, 1 rank each), then the fit
calibrate: setup
	$(PY) -m slumplab batch dem_cases/batches/incline_calibration.yaml --jobs $(JOBS) --np 1
	$(PY) -m analysis fit runs/incline-calibration/angle_deg_* --out docs/data/closure_incline.yaml --plots runs/incline-calibration
	$(PY) -m analysis fit runs/incline-calibration/angle_deg_* --invariant --out docs/data/closure_incline_invariant.yaml --plots runs/incline-calibration/invariant

## Immersed closures mu(J), phi(J) from CFD-DEM inclines under Rondon's liquid (issue 12)
calibrate-immersed: solvers
	$(PY) -m slumplab batch cfddem_cases/batches/immersed_incline_calibration.yaml --jobs $(JOBS) --np 1
	$(PY) -m analysis fit runs/immersed-incline-calibration/angle_deg_* --out docs/data/closure_immersed_incline.yaml --plots runs/immersed-incline-calibration

## The dilatancy constant K from loose and dense immersed inclines tilted at once (issue 12, item 2)
dilatancy-immersed: solvers
	$(PY) -m slumplab batch cfddem_cases/batches/immersed_dilatancy.yaml --jobs $(JOBS) --np 1
	$(PY) -m analysis.dilatancy runs/immersed-dilatancy/loose runs/immersed-dilatancy/dense $(if $(wildcard docs/data/closure_immersed_incline.yaml),--closure docs/data/closure_immersed_incline.yaml) --out docs/data/dilatancy_immersed.json --figure docs/figures/dilatancy_immersed.png

## A quick, small version of calibrate (12 d deep, 10 d x 3 d cells; a smoke test of the chain)
calibrate-small: setup
	$(PY) -m slumplab batch dem_cases/batches/incline_calibration_small.yaml --jobs $(JOBS) --np 1
	$(PY) -m analysis fit runs/incline-calibration-small/angle_deg_* --out runs/incline-calibration-small/closure.yaml

## Coarse-grain a collapse run folder: fields CSV, maps of phi, I, mu, gamma_dot, closure points; RUN=dir
RUN        ?= runs/default
CG_WIDTH   ?= 1
CG_TIMES   ?= 0.05 0.1 0.2 0.3 0.45
CLOSURE    ?= docs/data/closure_incline_invariant.yaml
cg: setup
	$(PY) -m analysis cg $(RUN) --width $(CG_WIDTH) --times $(CG_TIMES) --out $(RUN)/cg/fields.csv
	$(PY) -m analysis maps $(RUN)/cg/fields.csv --closure $(CLOSURE) --out $(RUN)/cg

## mu(I) continuum run of a scene with engine: continuum (default: the a = 2 column from its closure file)
continuum: solvers
	$(PY) -m slumplab run $(CONTINUUM_SCENE) --out $(CONTINUUM_OUT) --np 1 $(FORCE_FLAG)

## Continuum numerical knobs against wall time, and the cost against DEM; docs/data/continuum_numerics.csv
continuum-numerics: solvers
	$(PY) -m studies.continuum_numerics knobs projection cost figures tables

## Continuum study: Bagnold check vs mesh, a = 2 mesh convergence, continuum vs DEM; docs/figures/continuum_*
continuum-study: solvers
	$(PY) -m studies.continuum

## Continuum vs DEM like for like: a = 2 field maps and error norms at equal times, a = 0.5-8 sweep, DEM seed scatter
continuum-vs-dem: solvers
	$(PY) -m studies.continuum_vs_dem

.PHONY: validate-cfddem
## CFD-DEM validation ladder (single sphere, packed bed vs Ergun, hindered settling vs Richardson-Zaki)
validate-cfddem: solvers
	$(PY) -m studies.cfddem_validation

## Coarse-graining study: maps of three dry-batch collapses, kernel-width scan (plane + collapse), momentum balance
cg-study: setup
	$(PY) -m slumplab batch dem_cases/batches/cg_collapse.yaml --jobs $(JOBS) --np 1
	$(PY) -m slumplab batch dem_cases/batches/cg_incline.yaml --np 1
	$(PY) -m slumplab batch dem_cases/batches/cg_balance.yaml --np $(NP)
	for a in 0.5 2 4; do $(MAKE) --no-print-directory cg RUN=runs/dem-cg-collapse/a_$$a; done
	$(PY) -m studies.cg_width_scan --incline runs/cg-incline/angle_deg_24 --collapse runs/dem-cg-collapse/a_2 --out runs/cg-study
	$(PY) -m slumplab.replay runs/cg-balance/a_2 --time 0.1 --out runs/cg-study/replay

.PHONY: cg-wall-stress
## The walls' share of the collapse stress: the a = 2 walled collapse coarse-grained with and without wall contacts
cg-wall-stress: setup
	$(PY) -m studies.cg_wall_stress

.PHONY: submerged submerged-pair submerged-study
## Submerged Rondon collapse in the experiment's liquid: the grain-size ladder (2, 1.5, 1 mm; loose and dense) against the pre-registered criteria, 3 realisations of both piles on the 1 mm rung, and the target's own cost from scratch (docs/data/submerged_make_time.json)
submerged: solvers
	$(PY) -m studies.submerged ladder realisations cost --jobs $(JOBS)

## The St-kept pair (2 mm grains in a 0.32 Pa s liquid): contrast, maps, immersed closure fit
submerged-pair: solvers
	$(PY) -m studies.submerged pair figures closure --jobs $(JOBS)

## Submerged continuum: Rondon 2011 loose and dense at full scale, 3 meshes, 2 closures; docs/data/submerged_continuum_*
submerged-continuum: solvers
	$(PY) -m studies.submerged_continuum --jobs $(JOBS)

## Submerged continuum fine-mesh stability: with and without the skeleton's loading term, and at 3 x 12 pressure correctors, 20-40 cells across (about 1.5 h on 2 cores); docs/data/submerged_continuum_consolidation.csv
submerged-consolidation: solvers
	$(PY) -m studies.submerged_continuum consolidation correctors --jobs $(JOBS)

## Submerged continuum mesh convergence: the dense pile on 40, 50, 60 cells across at 3 x 12 and 3 x 20 correctors (about 1 h on one core); docs/data/submerged_continuum_convergence.csv
submerged-convergence: solvers
	$(PY) -m studies.submerged_continuum convergence

## CFD-DEM dense-bed drag and bed stabilisation: the Di Felice-Beetstra blend on beds and suspensions, the stabilisation with and without its reaction on a sheared immersed bed, 3 seeds (about 30 min); docs/data/cfddem_drag_blend.csv, cfddem_stabilisation_shear*.csv
cfddem-drag: solvers
	$(PY) -m studies.cfddem_validation blend stabilisation_shear --seeds 3

## Pailha 2008 sudden-tilt avalanches on the submerged continuum (1-D, 7 phi0, 2 closures, 2 meshes); docs/data/pailha2008_*
pailha2008: solvers
	$(PY) -m studies.pailha2008 --jobs $(JOBS)

## Submerged sensitivity (phi0, grain size, Stokes number, drag law) and the coupling-interval checks of the bed stabilisation
submerged-study: submerged-pair
	$(PY) -m studies.submerged coupling sensitivity --jobs $(JOBS)

## Remove all run output (runs/)
clean-runs:
	rm -rf runs

# ---- HELP ----
help:
	@echo "slumplab make targets:"
	@awk '/^## /{d=substr($$0,4); next} /^[a-zA-Z_-]+:/{if(d!=""){split($$1,t,":"); printf "  %-14s %s\n", t[1], d}; d=""}' $(MAKEFILE_LIST)
