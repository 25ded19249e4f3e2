# The README's commands. Each target runs the idempotent bootstrap first, so on a fresh
# Debian 12 machine (as root) `make demo` or `make test` alone does all the set-up.
VENV      := $(CURDIR)/.venv
PY        := $(VENV)/bin/python
CMAKE     := $(VENV)/bin/cmake
CTEST     := $(VENV)/bin/ctest
BUILD_DIR := build/cmake
JOBS      ?= 2
OUT       ?= out

# The compiler cache lives outside the clone so that fresh clones (CI) rebuild from it.
export CCACHE_DIR ?= $(HOME)/.cache/taskgrasp-ccache
# Paths inside the clone are hashed relative to it, so a clone in another folder (CI, a worktree)
# hits the same cache entries.
export CCACHE_BASEDIR ?= $(CURDIR)
# Debian's PCL/VTK CMake configs declare minimum versions that CMake 4 (from PyPI) refuses.
export CMAKE_POLICY_VERSION_MINIMUM := 3.5
export PATH := $(VENV)/bin:$(PATH)

.PHONY: all bootstrap build cpp python test test-cpp test-python demo bench fuzz campaign clean

all: build

bootstrap:
	@bash scripts/bootstrap.sh

# The C++ libraries, tests and benchmarks (plain CMake), then the extension taskgrasp._core
# through scikit-build-core (editable install; ccache makes the shared objects free).
build: bootstrap cpp python

cpp:
	@mkdir -p build
	@$(CMAKE) -S . -B $(BUILD_DIR) -G Ninja -DCMAKE_BUILD_TYPE=Release -Wno-dev > $(BUILD_DIR).configure.log 2>&1 \
	  || (cat $(BUILD_DIR).configure.log; exit 1)
	@$(CMAKE) --build $(BUILD_DIR) -j $(JOBS)

python:
	@$(PY) -m pip install -q --no-build-isolation --no-deps -e .

test: build test-cpp test-python

test-cpp:
	cd $(BUILD_DIR) && $(CTEST) --output-on-failure -j $(JOBS)

test-python:
	$(PY) -m pytest tests/python

# Longer fuzzing than make test's bounded runs (issue 21, docs/security.md): ten minutes of
# atheris on the PLY / PCD readers (findings in $(OUT)/fuzz/), then the Hypothesis properties
# with 50 times the examples.
FUZZ_SECONDS ?= 600
fuzz: build
	@mkdir -p $(OUT)/fuzz/corpus
	TASKGRASP_FUZZ_DIR=$(OUT)/fuzz $(PY) tests/fuzz/fuzz_cloud_reader.py $(OUT)/fuzz/corpus tests/fuzz/corpus/cloud -keep_seed=1 \
	  -max_total_time=$(FUZZ_SECONDS) -rss_limit_mb=4096 -timeout=20 -artifact_prefix=$(OUT)/fuzz/
	TASKGRASP_FUZZ_EXAMPLES=2000 $(PY) -m pytest tests/python/test_fuzz_properties.py -q

# The campaign of hostile inputs against the CLI and the API (tests/fuzz/campaign.py): one line
# per case that is not a typed error, and the counts per class (about 15 minutes).
campaign: build
	$(PY) tests/fuzz/campaign.py --json $(OUT)/campaign.json

demo: build
	$(VENV)/bin/taskgrasp scan --scene tin_can --seed 0 --views 4 --crop \
	  --out $(OUT)/demo/tin_can_scan.ply --png $(OUT)/demo/tin_can_scan.png
	$(VENV)/bin/taskgrasp plan $(OUT)/demo/tin_can_scan.ply --task handover \
	  --out $(OUT)/demo/tin_can_grasps.json --png $(OUT)/demo/tin_can_grasps.png \
	  --html $(OUT)/demo/tin_can_grasps.html
	$(VENV)/bin/taskgrasp mission --scene tin_can --seed 1 --out $(OUT)/demo/mission; test $$? -le 1  # 1: a failed mission, still reported
	@echo "demo: model $(OUT)/demo/tin_can_scan.ply ($(OUT)/demo/tin_can_scan.png), grasps $(OUT)/demo/tin_can_grasps.json ($(OUT)/demo/tin_can_grasps.png, 3-D: $(OUT)/demo/tin_can_grasps.html)"
	@echo "demo: mission report $(OUT)/demo/mission/report.html, with its 3-D view (result $(OUT)/demo/mission/mission.json)"

bench: build
	$(PY) benchmarks/run_benchmarks.py --build-dir $(BUILD_DIR) --out benchmarks/results
	$(PY) benchmarks/bench_grasp.py --out benchmarks/results/bench_grasp.json
	$(PY) benchmarks/bench_physics.py --out benchmarks/results/bench_physics.json
	$(PY) benchmarks/bench_drivers.py --out benchmarks/results/bench_drivers.json

clean:
	rm -rf build $(OUT)
