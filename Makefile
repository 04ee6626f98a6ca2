# Thin front door to CMake. Every target installs what is missing first.
.PHONY: deps build demo test asan asan-full fuzz ci format clean

JOBS ?= 2

deps:
	@bash scripts/install-deps.sh

build: deps
	cmake --preset release >/dev/null
	cmake --build --preset release -j $(JOBS)
	@bash scripts/install-python.sh build/release/python

demo: build
	bash scripts/demo.sh

test: build
	ctest --preset release

# The whole suite under ASan+UBSan, except the end-to-end simulations listed in
# ASAN_SLOW: the sanitizers make the engine ~30x slower (a 200-grain UCS run: 2.9 s of CPU
# in Release, 91 s under ASan+UBSan), so these take several minutes each there; they run
# in the Release suite (`make test`), and `make asan-full` runs them under the sanitizers
# too. See docs/architecture.md, "Reliability".
ASAN_SLOW = ^(CalibrateCli\.(ATiny|ARunThatStops|FixedModuli).*|Determinism\.OneAndTwoThreads.*|RunCli\.(Summary|Vtk).*|RunCliRandomPacking\..*|Skeleton\..*|SkeletonCheck\..*|Ucs\..*|Triaxial\..*|LatticeBlockUniaxial\..*|VNotchRun\..*|VNotchSpecimen\..*|LabTestProtocol\.TheGenericDriver.*|cli\.(kill_and_resume|vnotch_kill_and_resume|reproduce_small|run_directory|stop_checks|bad_inputs_reliability))$$

asan: deps
	cmake --preset asan >/dev/null
	cmake --build --preset asan -j $(JOBS)
	ctest --preset asan -E '$(ASAN_SLOW)'

asan-full: deps
	cmake --preset asan >/dev/null
	cmake --build --preset asan -j $(JOBS)
	ctest --preset asan

FUZZERS = $(basename $(notdir $(wildcard fuzz/fuzz_*.cpp)))

fuzz: deps
	cmake --preset fuzz >/dev/null
	cmake --build --preset fuzz -j $(JOBS) --target $(FUZZERS)
	bash scripts/run-fuzzers.sh

ci: test asan fuzz

format:
	find src tests bench fuzz -name '*.[ch]pp' | xargs clang-format-14 -i

clean:
	rm -rf build
