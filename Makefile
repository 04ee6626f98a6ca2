# Thin front door to CMake. Every target installs what is missing first.
.PHONY: deps build demo test asan asan-core fuzz ci format clean

JOBS ?= 2

deps:
	@bash scripts/install-deps.sh

build: deps
	cmake --preset release >/dev/null
	cmake --build --preset release -j $(JOBS)

demo: build
	bash scripts/demo.sh

test: build
	ctest --preset release

asan: deps
	cmake --preset asan >/dev/null
	cmake --build --preset asan -j $(JOBS)
	ctest --preset asan

# The sanitizer build of the stages whose whole test suites are verified under
# ASan+UBSan in CI time (io, model, report); `make asan` runs everything.
asan-core: deps
	cmake --preset asan >/dev/null
	cmake --build --preset asan -j $(JOBS) --target test_io test_model test_report
	ctest --preset asan -L '^(io|model|report)$$'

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
