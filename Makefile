# The README's two commands: `make run` (main job) and `make test` (every test).
# Each installs what it needs on a fresh Debian machine (as root), builds, runs.
PYTHON ?= python3
OUT ?= out
JOBS ?= 2
DEBS = libgsl-dev libeigen3-dev catch2 chromium chromium-driver
SOURCES := $(shell find cpp python -type f \( -name '*.cpp' -o -name '*.hpp' -o -name '*.py' -o -name '*.pyi' \)) CMakeLists.txt pyproject.toml

.PHONY: run test deps install ctest pytest sanitize clean

# The shared LAMMPS drum run when it is beside the project, else the 6-snapshot extract in tests/data.
DEM ?= $(firstword $(wildcard ../shared/data/dem/dump.drum.gz) tests/data/dem_drum_6snap.dump.gz)
DEM_STEADY ?= $(if $(findstring 6snap,$(DEM)),0,140)
# The measured approach needs the whole run (a plateau after 7 revolutions): not the 6-snapshot extract.
AGAINST ?= $(if $(findstring 6snap,$(DEM)),,--against $(OUT)/dem_profile.nc)

run: install
	$(PYTHON) -m drumseg figures --out $(OUT)
	$(PYTHON) -m drumseg measure $(DEM) --drum-radius 40 --rotation ccw --steady-from $(DEM_STEADY) --fraction area --dt 0.001 \
	  --out $(OUT)/dem_profile.nc --plot $(OUT)/dem_profile.png
	$(PYTHON) -m drumseg fit $(OUT)/dem_profile.nc --scene percolation --free p,Phi --json $(OUT)/dem_fit.json \
	  --plot $(OUT)/dem_fit.png
	$(PYTHON) -m drumseg fit $(OUT)/dem_profile.nc --scene thick --json $(OUT)/dem_fit_thick.json \
	  --plot $(OUT)/dem_fit_thick.png
	$(PYTHON) -m drumseg evolve percolation --p 4.933 --fill 0.5034 --revolutions 15 $(AGAINST) \
	  --plot $(OUT)/dem_approach.png --json $(OUT)/dem_approach.json
	# The thick fit's Lambda, Pe (and its eps, Phi, fill) predict the drum's approach with no further parameter.
	$(if $(AGAINST),$(PYTHON) -m drumseg evolve thick --from-fit $(OUT)/dem_fit_thick.json --revolutions 15 $(AGAINST) \
	  --plot $(OUT)/dem_thick_approach.png --json $(OUT)/dem_thick_approach.json)

test: ctest pytest

# Debian packages, installed only when missing.
deps:
	@dpkg -s $(DEBS) >/dev/null 2>&1 || { \
	  echo "installing Debian packages: $(DEBS)"; \
	  apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends $(DEBS); }

# Editable install into the current Python; the build folder is reused, so a
# second run only recompiles what changed.
install: build/.installed
build/.installed: $(SOURCES) | deps
	$(PYTHON) -m pip install -q --upgrade "scikit-build-core>=0.10" "pybind11>=2.12" ninja
	$(PYTHON) -m pip install -q --no-build-isolation -Cbuild-dir=build/editable -e ".[test]"
	@mkdir -p build && touch $@

# C++ unit tests under ctest (the core library without Python).
ctest: deps
	cmake -S . -B build/cpp -DBUILD_TESTING=ON -DDRUMSEG_PYTHON=OFF -DCMAKE_BUILD_TYPE=Release >/dev/null
	cmake --build build/cpp -j $(JOBS)
	ctest --test-dir build/cpp --output-on-failure -j $(JOBS)

pytest: install
	$(PYTHON) -m pytest -q

# C++ tests under AddressSanitizer and UndefinedBehaviorSanitizer.
sanitize: deps
	cmake -S . -B build/sanitize -DBUILD_TESTING=ON -DDRUMSEG_PYTHON=OFF -DDRUMSEG_SANITIZE=ON -DCMAKE_BUILD_TYPE=Debug >/dev/null
	cmake --build build/sanitize -j $(JOBS)
	ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 ctest --test-dir build/sanitize --output-on-failure -j $(JOBS)

clean:
	rm -rf build $(OUT)
