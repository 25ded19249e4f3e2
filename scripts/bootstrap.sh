#!/usr/bin/env bash
# Idempotent set-up for a fresh Debian 12 machine (run as root, or with sudo available):
#   1. apt-get install the Debian -dev packages the C++ core needs (only the missing ones),
#   2. create the virtual environment .venv/ with the machine's python3,
#   3. install the build tools and the Python dependencies declared in pyproject.toml.
# `make demo` and `make test` run it first; running it again does nothing that is already done.
set -euo pipefail
cd "$(dirname "$0")/.."

# Exactly the libraries the core links (DESIGN.md), plus the compiler cache and the test browser.
APT_PACKAGES=(
  g++ ccache pkgconf  # pkgconf: pkg-config, for Clp, which ships no CMake config
  libeigen3-dev   # core: poses, clouds
  libpcl-dev      # core io, perception filters/normals/segmentation
  libembree-dev   # sim: ray caster
  libfftw3-dev    # grasp: FFT cross-correlation
  libnanoflann-dev  # registration: GICP's k-d trees (header-only)
  libqhull-dev    # grasp: epsilon quality (grasp wrench space hull)
  coinor-libclp-dev  # grasp: force-closure test (a linear programme, COIN-OR Clp)
  liboctomap-dev  # mapping: world octree W (OctoMap 1.9)
  libfcl-dev      # mapping/planning: collision against W (FCL 0.7, built with OctoMap)
  liburdfdom-dev  # robot: the URDF of the mobile manipulator
  libompl-dev     # planning: RRT-Connect arm planning (OMPL 1.5)
  libpcap-dev     # drivers: Velodyne HDL-32E pcap replay
  libgtest-dev    # tests/cpp
  libbenchmark-dev  # benchmarks
  chromium        # tests/python: the interactive 3-D pages load and draw in a real headless browser
)

missing=()
for pkg in "${APT_PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed" || missing+=("$pkg")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "bootstrap: installing Debian packages: ${missing[*]}"
  SUDO=""
  [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  $SUDO apt-get update -q
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
fi

PYTHON=${PYTHON:-python3}
if [ ! -x .venv/bin/python ]; then
  echo "bootstrap: creating .venv with $($PYTHON --version)"
  "$PYTHON" -m venv .venv
fi

# Build tools go into the venv so that `pip install --no-build-isolation` (fast, incremental
# rebuilds) and plain CMake builds use the same CMake, Ninja, pybind11 and scikit-build-core.
stamp=.venv/.taskgrasp-deps
want=$(sha256sum pyproject.toml scripts/bootstrap.sh | sha256sum | cut -c1-16)
if [ ! -f "$stamp" ] || [ "$(cat "$stamp")" != "$want" ]; then
  echo "bootstrap: installing Python build tools and dependencies into .venv"
  .venv/bin/python -m pip install -q --upgrade pip
  .venv/bin/python -m pip install -q "scikit-build-core>=0.10" "pybind11>=3.0" "cmake>=3.24" ninja
  # Runtime and test dependencies from pyproject.toml, without building the package itself.
  deps=$(.venv/bin/python - <<'PY'
import tomllib
with open("pyproject.toml", "rb") as f:
    project = tomllib.load(f)["project"]
deps = list(project["dependencies"])
for extra in ("test",):
    deps += project.get("optional-dependencies", {}).get(extra, [])
print("\n".join(deps))
PY
)
  mapfile -t dep_list <<< "$deps"
  .venv/bin/python -m pip install -q "${dep_list[@]}"
  echo "$want" > "$stamp"
fi
