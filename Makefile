# erosim: build, test, benchmark.  Every target installs what it needs first.
SHELL := /bin/bash
VENV ?= .venv
PYTHON := $(VENV)/bin/python
PIP := $(VENV)/bin/pip
BUILD := build/plugins
STAMP := $(VENV)/.erosim-installed
PLUGIN := python/erosim/_plugins/erosimplugin.so
SUDO := $(shell [ "$$(id -u)" = 0 ] || echo sudo)
JOBS ?= 2
# pytest workers (pytest-xdist); each test file runs whole on one worker, so a module's shared
# runs happen once.  TEST_WORKERS=0 runs the suite in this process, one test at a time.  The
# tests marked mpi (two MPI ranks each) run afterwards on their own: beside a worker their
# ranks would share a core and busy-wait
TEST_WORKERS ?= $(JOBS)

.PHONY: install plugin test test-fast demo bench bench-models taylor-convergence stability clean system-deps \
  speed-accuracy cheap-rungs convergence-spacing convergence-kernel convergence-cfl fidelity-rows fidelity-table \
  erosion-rate-3d fidelity-rows-fine fidelity-rows-3d validation-report

install: $(STAMP) plugin

# Debian packages the build needs (compiler, cmake, GoogleTest, venv); installed only if missing
system-deps:
	@missing=""; \
	command -v cmake >/dev/null || missing="$$missing cmake"; \
	command -v g++ >/dev/null || missing="$$missing g++"; \
	command -v make >/dev/null || missing="$$missing make"; \
	[ -f /usr/include/gtest/gtest.h ] || missing="$$missing libgtest-dev"; \
	python3 -c "import ensurepip, venv" 2>/dev/null || missing="$$missing python3-venv"; \
	if [ -n "$$missing" ]; then \
	  echo "erosim: installing Debian packages:$$missing"; \
	  $(SUDO) apt-get update -q && $(SUDO) DEBIAN_FRONTEND=noninteractive apt-get install -y -q $$missing; \
	fi
	@# LIGGGHTS 3.8.0 (Debian) for the part scale, without the ParaView it recommends
	@command -v liggghts >/dev/null || { echo "erosim: installing Debian package liggghts"; \
	  $(SUDO) apt-get update -q && $(SUDO) DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends liggghts; }

$(STAMP): pyproject.toml constraints.txt | system-deps
	python3 -m venv $(VENV)
	$(PIP) install -q --upgrade "pip==25.1.1"
	$(PIP) install -q -c constraints.txt -e ".[test]"
	touch $@

plugin: $(STAMP)
	@mkdir -p build
	cmake -S lammps_plugins -B $(BUILD) -DEROSIM_PYTHON=$(abspath $(PYTHON)) \
	  -DCMAKE_CXX_COMPILER=$(abspath $(VENV))/bin/mpicxx -DCMAKE_BUILD_TYPE=Release > $(BUILD).configure.log 2>&1 \
	  || { cat $(BUILD).configure.log; exit 1; }
	cmake --build $(BUILD) -j$(JOBS)

test: install
	ctest --test-dir $(BUILD) --output-on-failure
	$(PYTHON) -m pytest -q -n $(TEST_WORKERS) --dist loadfile -m "not mpi" --durations=15
	$(PYTHON) -m pytest -q -m mpi --durations=5

demo: install
	$(VENV)/bin/erosim demo

bench: install
	$(PYTHON) bench/bench_sph.py

bench-models: install
	$(PYTHON) bench/bench_models.py

taylor-convergence: install
	$(PYTHON) bench/taylor_convergence.py

# docs/stability.{json,md,png} (the stability matrix) and docs/physics_switches.{json,md}
# (rows 2 and 8 at 60 um); the stability run goes on to the switches even if some run of the
# matrix was neither within tolerance nor stopped (its report says which)
stability: install
	-$(VENV)/bin/erosim stability -o docs/stability.json --runs runs/stability
	$(VENV)/bin/erosim switches workflows/rhomboid_2d/row2.toml workflows/rhomboid_2d/row8.toml \
	  --set target.spacing_um=60 --tolerance 5% -o docs/physics_switches.json --out runs/switches

# Speed against accuracy: every table and plot of docs/stability.md, docs/physics_switches.md,
# docs/fidelity_ladder.md (its cheap rungs) and docs/convergence_*.md, regenerated into docs/.
# Hours on 2 cores; `make -k speed-accuracy` goes on past a failed part.  The ladders run row 2:
# spacing (SPACINGS), kernel (KERNELS at LADDER_SPACING) and time-step factor (CFLS at
# LADDER_SPACING), each writing docs/convergence_<name>.{json,md,png}.
LADDER_SCENE ?= workflows/rhomboid_2d/row2.toml
SPACINGS ?= 60,40,20
# the spacing ladder runs with the artificial stress on at every rung: without it the 20 um
# target splits open below the tip (the SPH tensile instability; docs/validation_rhomboid_2d_40um.md)
SPACING_LADDER_SET ?= physics.artificial_stress=0.3
LADDER_SPACING ?= 60
KERNELS ?= wendland,cubic
CFLS ?= 0.6,0.3,0.15
CONVERGENCE = $(VENV)/bin/erosim convergence $(LADDER_SCENE) --tolerance 5% --workers $(JOBS) --out runs/convergence

speed-accuracy: stability cheap-rungs convergence-spacing convergence-kernel convergence-cfl fidelity-rows \
  fidelity-rows-fine fidelity-table

# the SPH rungs of the fidelity ladder on the eight validation rows at FIDELITY_SPACING: 2D plane
# strain and the periodic 3D slice (4 layers), as docs/validation_rhomboid_{2d,slice3d}_<S>um.json
FIDELITY_SPACING ?= 60
fidelity-rows: install
	$(VENV)/bin/erosim validate rhomboid data/rhomboid_impacts_al6061.csv --spacing-um $(FIDELITY_SPACING) \
	  --workers $(JOBS) --out runs/validation -o docs/validation_rhomboid_2d_$(FIDELITY_SPACING)um.json
	$(VENV)/bin/erosim validate rhomboid data/rhomboid_impacts_al6061.csv --spacing-um $(FIDELITY_SPACING) \
	  --dimension 3 --slice-layers 4 --workers $(JOBS) --out runs/validation \
	  -o docs/validation_rhomboid_slice3d_$(FIDELITY_SPACING)um.json

# the fine 2D rung: the eight rows at FINE_SPACING with the artificial stress that spacing needs
# (docs/convergence_spacing.md); about 4-5 CPU hours at 20 um, 8 times that at 10 um.  RESUME=
# an earlier report of the rung: its finished rows are kept, a row killed mid-run goes on from
# its checkpoint (FINE_SPACING=40 gives the 40 um rung with the same artificial stress)
# SURFACE=planes: the face-plane contact of the records made before the exact one (named _as,
# the exact ones _exact); POINTS= a comma list of rows; COARSE=2: graded targets (docs/scenes.md;
# about 0.6 of the particles and CPU time; reports named _graded)
FINE_SPACING ?= 20
RESUME ?=
SURFACE ?= exact
COARSE ?= 1
FINE_REPORT = docs/validation_rhomboid_2d_$(FINE_SPACING)um_$(if $(filter planes,$(SURFACE)),as,exact)$(if $(filter 2,$(COARSE)),_graded).json
fidelity-rows-fine: install
	$(VENV)/bin/erosim validate rhomboid data/rhomboid_impacts_al6061.csv --spacing-um $(FINE_SPACING) \
	  --artificial-stress 0.3 --contact-surface $(SURFACE) --coarse-factor $(COARSE) --workers $(JOBS) --out runs/validation \
	  $(if $(RESUME),--resume $(RESUME)) $(if $(POINTS),--points $(POINTS)) -o $(FINE_REPORT)

# the full 3D rung: the whole prism (free end faces) at FULL3D_SPACING, two ranks a row; at 120 um
# 5-34 CPU min a row (85 000-710 000 particles), about 16 times that at 60 um; POINTS= a comma list of rows, RESUME=
# an earlier report of the rung (its rows kept, a killed row goes on from its checkpoint)
FULL3D_SPACING ?= 120
POINTS ?=
fidelity-rows-3d: install
	$(VENV)/bin/erosim validate rhomboid data/rhomboid_impacts_al6061.csv --spacing-um $(FULL3D_SPACING) \
	  --dimension 3 --out-of-plane free --np 2 --workers 1 --out runs/validation \
	  $(if $(RESUME),--resume $(RESUME)) $(if $(POINTS),--points $(POINTS)) \
	  -o docs/validation_rhomboid_full3d_$(FULL3D_SPACING)um.json

# (2D at the full 3D rung's spacing, for the effect of the third dimension: make fidelity-rows
# FIDELITY_SPACING=120, whose slice report at 120 um the table does not list)
# docs/fidelity_table.md: every rung's errors, mechanisms, tumbling and cost on the validation
# rows, assembled from the validate reports in docs/ (it runs nothing)
FIDELITY_REPORTS ?= docs/validation_rhomboid_rigid_plastic.json docs/validation_rhomboid_2d_120um.json \
  docs/validation_rhomboid_full3d_$(FULL3D_SPACING)um.json docs/validation_rhomboid_2d_$(FIDELITY_SPACING)um.json \
  docs/validation_rhomboid_slice3d_$(FIDELITY_SPACING)um.json docs/validation_rhomboid_full3d_60um.json \
  docs/validation_rhomboid_2d_40um.json \
  docs/validation_rhomboid_2d_60um_as.json \
  docs/validation_rhomboid_2d_40um_as.json docs/validation_rhomboid_2d_20um_as.json \
  docs/validation_rhomboid_2d_10um_as.json docs/validation_rhomboid_2d_10um_as_graded.json \
  docs/validation_rhomboid_2d_40um_exact.json docs/validation_rhomboid_2d_20um_exact.json
fidelity-table: install
	$(VENV)/bin/erosim report fidelity $(FIDELITY_REPORTS) -o docs/fidelity_table.md

# docs/validation.md: the validation report, each goal of the validation against erosim's figure and
# the reference model's, from the records in docs/ (it runs nothing); the first validate report is
# the stated rung, the goals' one
VALIDATION_RECORDS ?= docs/validation_rhomboid_2d_20um_exact.json docs/validation_rhomboid_rigid_plastic.json \
  docs/validation_rhomboid_2d_120um.json docs/validation_rhomboid_2d_60um.json docs/validation_rhomboid_2d_40um.json \
  docs/validation_rhomboid_2d_60um_as.json \
  docs/validation_rhomboid_2d_40um_as.json docs/validation_rhomboid_2d_40um_exact.json \
  docs/validation_rhomboid_2d_20um_as.json docs/validation_rhomboid_2d_10um_as.json \
  docs/validation_rhomboid_2d_10um_as_graded.json \
  docs/validation_rhomboid_slice3d_60um.json docs/validation_rhomboid_full3d_120um.json \
  docs/validation_rhomboid_full3d_60um.json \
  docs/sample_alumina_90deg_10um.json docs/sample_alumina_90deg_10um_seed2.json \
  docs/sample_alumina_90deg_10um_seed3.json \
  docs/sample_alumina_30deg_10um.json docs/sample_alumina_30deg_10um_seed2.json \
  docs/sample_alumina_30deg_10um_seed3.json
validation-report: install
	$(VENV)/bin/erosim report overview $(VALIDATION_RECORDS) -o docs/validation.md

# the rungs below SPH: rigid-plastic resolution and cost (bench/bench_models.py, as make bench-models),
# the rigid-plastic validation rows and the analytic curves of docs/fidelity_ladder.md
cheap-rungs: install
	$(PYTHON) bench/bench_models.py -o docs/bench_models.json
	$(VENV)/bin/erosim validate rhomboid data/rhomboid_impacts_al6061.csv --fidelity rigid-plastic \
	  -o docs/validation_rhomboid_rigid_plastic.json --out runs/validation
	$(VENV)/bin/erosim models --target Al6061-T6 --erodent alumina --speed 117 --angles 0..90 \
	  -o docs/models_al6061_117mps

convergence-spacing: install
	$(CONVERGENCE) --vary target.spacing_um=$(SPACINGS) --set $(SPACING_LADDER_SET) -o docs/convergence_spacing.json

convergence-kernel: install
	$(CONVERGENCE) --vary physics.kernel=$(KERNELS) --set target.spacing_um=$(LADDER_SPACING) \
	  -o docs/convergence_kernel.json

convergence-cfl: install
	$(CONVERGENCE) --vary run.cfl=$(CFLS) --set target.spacing_um=$(LADDER_SPACING) -o docs/convergence_cfl.json

# the reference study's erosion-rate scenes (issue 6): 105 overlapping 3D impacts at 15/30/45/60 deg
# and at 30 deg without thermal softening, then the rate against angle.  About 40-50 CPU hours a
# scene at 10 um (docs/scenes.md): a cluster job (NP ranks each; an interrupted scene continues
# with erosim run --resume DIR); not part of speed-accuracy
NP ?= 1
OVERLAPPING_ANGLES ?= 15 30 45 60
erosion-rate-3d: install
	@mkdir -p runs/overlapping_3d
	for a in $(OVERLAPPING_ANGLES); do \
	  $(VENV)/bin/erosim run workflows/overlapping_3d/alumina_$${a}deg.toml --np $(NP) --out runs/overlapping_3d --no-progress || exit 1; \
	done
	$(VENV)/bin/erosim run workflows/overlapping_3d/alumina_30deg_no_thermal.toml --np $(NP) --out runs/overlapping_3d --no-progress
	$(VENV)/bin/erosim erosion-rate $$(ls -d runs/overlapping_3d/overlapping_alumina_*deg-* | grep -v no_thermal) \
	  --out docs/erosion_rate_overlapping_3d

clean:
	rm -rf build $(PLUGIN)
