# Thin front door to CMake. Every target installs what is missing first.
.PHONY: deps build demo test asan fuzz ci format clean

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

fuzz: deps
	cmake --preset fuzz >/dev/null
	cmake --build --preset fuzz -j $(JOBS)
	bash scripts/run-fuzzers.sh

ci: test asan fuzz

format:
	find src tests bench fuzz -name '*.[ch]pp' | xargs clang-format-14 -i

clean:
	rm -rf build
