# Thin front door to CMake. Every target installs what is missing first.
.PHONY: deps configure build demo test asan asan-full fuzz ci format format-check clean

JOBS ?= 2
# WERROR=ON turns every compiler warning into an error (CI builds that way).
WERROR ?= OFF

deps:
	@bash scripts/install-deps.sh

configure: deps
	cmake --preset release -DARENITE_WERROR=$(WERROR) >/dev/null

build: configure
	cmake --build --preset release -j $(JOBS)
	@bash scripts/install-python.sh build/release/python

# The demo needs the executable only: the test suite and the Python module are built by
# `make test` / `make build`.
demo: configure
	cmake --build --preset release -j $(JOBS) --target arenite
	bash scripts/demo.sh

test: build
	ctest --preset release

# The whole suite under ASan+UBSan, except the tests labelled `slow` (tests/CMakeLists.txt:
# the end-to-end simulations): the sanitizers make the engine ~30x slower (a 200-grain UCS
# run: 2.9 s of CPU in Release, 91 s under ASan+UBSan), so these take minutes each there;
# they run in the Release suite (`make test`), and `make asan-full` runs them under the
# sanitizers too. See docs/architecture.md, "Reliability".
asan: deps
	cmake --preset asan -DARENITE_WERROR=$(WERROR) >/dev/null
	cmake --build --preset asan -j $(JOBS)
	ctest --preset asan -LE slow

asan-full: deps
	cmake --preset asan -DARENITE_WERROR=$(WERROR) >/dev/null
	cmake --build --preset asan -j $(JOBS)
	ctest --preset asan

FUZZERS = $(basename $(notdir $(wildcard fuzz/fuzz_*.cpp)))

fuzz: deps
	cmake --preset fuzz -DARENITE_WERROR=$(WERROR) >/dev/null
	cmake --build --preset fuzz -j $(JOBS) --target $(FUZZERS)
	bash scripts/run-fuzzers.sh

ci: test asan fuzz

CXX_SOURCES = find src tests bench fuzz -name '*.[ch]pp'

format:
	$(CXX_SOURCES) | xargs clang-format-14 -i

# Fails (and lists the files) when a source is not clang-format clean; CI runs it first.
format-check: deps
	$(CXX_SOURCES) | xargs clang-format-14 --dry-run --Werror

clean:
	rm -rf build
