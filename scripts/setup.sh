#!/usr/bin/env bash
# yade-concrete set-up on Debian 12: packages, YADE headers (cache outside the repository), configure, build.
#   bash scripts/setup.sh            (idempotent: does only what is missing)
# Environment: YADE_GIT / YADE_SOURCE_DIR (where the YADE 2023.02a source comes from without network, see
# cmake/yade_headers.sh), BUILD (build folder, default ./build).
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD=${BUILD:-build}

# yade, its Python, the headers' own dependencies (Eigen, CGAL, OpenMPI's mpi.h, Boost, Python.h), the build
# tools and the test tools; all Debian packages.
packages=(yade python3-yade libeigen3-dev libcgal-dev libopenmpi-dev libboost-dev python3-dev cmake g++ make
	libgtest-dev python3-pytest python3-numpy python3-scipy python3-matplotlib
	python3-distributed python3-mpi4py openmpi-bin)
missing=()
for p in "${packages[@]}"; do
	dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
	if [ "$(id -u)" = 0 ]; then
		echo "setup: installing ${missing[*]}" >&2
		export DEBIAN_FRONTEND=noninteractive
		apt-get update -qq
		apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
	else
		echo "setup: missing Debian packages. Run:" >&2
		echo "  sudo apt-get install ${missing[*]}" >&2
		exit 1
	fi
fi

bash cmake/yade_headers.sh >/dev/null
if [ ! -f "$BUILD/CMakeCache.txt" ]; then
	cmake -S . -B "$BUILD" -DCMAKE_BUILD_TYPE=Release >/dev/null
fi
cmake --build "$BUILD" -j"$(nproc)"
