# The two commands of the README: `make demo` and `make test`. Both install what is missing first.
JOBS ?= 2
BUILD := build/release
BENCH_ARGS ?=

.PHONY: all deps build demo test bench bench-dask asan format clean

all: build

deps:
	bash scripts/install-deps.sh

build: deps
	cmake --preset release
	cmake --build $(BUILD) -j $(JOBS)

demo: build
	bash scripts/demo.sh $(BUILD)/rovbench

test: build
	ctest --test-dir $(BUILD) --output-on-failure -j $(JOBS)

bench: build
	$(BUILD)/benchmarks/rovbench_bench $(BENCH_ARGS)

# Monte Carlo throughput on a local Dask cluster against threads (docs/montecarlo.md).
bench-dask: build
	PYTHONPATH=$(BUILD)/python /usr/bin/python3 benchmarks/dask_throughput.py $(BENCH_ARGS)

asan: deps
	cmake --preset asan
	cmake --build build/asan -j $(JOBS)
	ctest --preset asan -j $(JOBS)

format:
	clang-format -i $$(git ls-files '*.h' '*.cc')

clean:
	rm -rf build
