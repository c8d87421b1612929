# The two commands of README.md, and the steps they are made of.
#   make demo   install, build, run the bundled example, write its plots
#   make test   install, build, run the whole test suite, again under ASan/UBSan
#               (deal.II-free part), then fuzz every reader
BUILD ?= build
JOBS ?= $(shell nproc)
CMAKE_FLAGS ?=

.PHONY: deps configure build test demo sanitize fuzz clean

deps:
	bash scripts/install-deps.sh

configure: deps
	cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release $(CMAKE_FLAGS)

build: configure
	cmake --build $(BUILD) -j$(JOBS)

test: build
	ctest --test-dir $(BUILD) --output-on-failure -j$(JOBS)
	$(MAKE) sanitize
	$(MAKE) fuzz

demo: build
	bash scripts/demo.sh $(BUILD) out/demo

# The deal.II-free part of the suite (common, dem and their command-line
# tests) under AddressSanitizer + UndefinedBehaviorSanitizer. fem/calibrate are
# left out: deal.II, PETSc and Open MPI are not built with the sanitizers and
# report their own allocations.
sanitize: deps
	cmake -S . -B build-sanitize -DCMAKE_BUILD_TYPE=RelWithDebInfo -DGREENBODY_SANITIZE=ON -DGREENBODY_WITH_FEM=OFF
	cmake --build build-sanitize -j$(JOBS)
	ctest --test-dir build-sanitize --output-on-failure -j$(JOBS)

# Every reader (TOML, CSV, HDF5) under libFuzzer + ASan/UBSan, FUZZ_SECONDS each.
FUZZ_SECONDS ?= 30
fuzz: deps
	CC=clang CXX=clang++ cmake -S . -B build-fuzz -DCMAKE_BUILD_TYPE=RelWithDebInfo -DGREENBODY_WITH_FEM=OFF \
	  -DGREENBODY_FUZZ=ON -DGREENBODY_FUZZ_SECONDS=$(FUZZ_SECONDS)
	cmake --build build-fuzz -j$(JOBS) --target fuzz_case_file fuzz_csv fuzz_law_file
	ctest --test-dir build-fuzz -L fuzz --output-on-failure

clean:
	rm -rf $(BUILD) build-sanitize build-fuzz out
