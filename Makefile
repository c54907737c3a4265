# The two commands of the README: `make demo` and `make test`. Both install what is missing first.
JOBS ?= 2
BUILD := build/release
BENCH_ARGS ?=
LOAD_ARGS ?=
SOAK_ARGS ?=
FUZZ_SECONDS ?= 60

.PHONY: all deps build demo test bench bench-dask load soak asan tsan fuzz format clean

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

# `rovbench live` under 500 connections, a never-finished request, a WebSocket flooder and a reader
# that never reads, with a well-behaved client's rate and latency and the server's RSS; and one hour
# of simulated time at 100x with a client attached (docs/reliability.md).
load: build
	$(BUILD)/benchmarks/server_load load --rovbench $(BUILD)/rovbench $(LOAD_ARGS)
soak: build
	$(BUILD)/benchmarks/server_load soak --rovbench $(BUILD)/rovbench $(SOAK_ARGS)

# Monte Carlo throughput on a local Dask cluster against threads (docs/montecarlo.md).
bench-dask: build
	PYTHONPATH=$(BUILD)/python /usr/bin/python3 benchmarks/dask_throughput.py $(BENCH_ARGS)

# The unit tests and a replay of every fuzz target's corpus under AddressSanitizer and
# UndefinedBehaviorSanitizer (clang; docs/reliability.md). ROVBENCH_TEST_SHORT shortens the long cases.
asan: deps
	cmake --preset asan
	cmake --build build/asan -j $(JOBS)
	ctest --preset asan -j $(JOBS)

# The threaded code's tests (Monte Carlo, the suite, the server, exec controllers on threads, the
# batched simulator) under ThreadSanitizer; each test carries its executable's name as its label.
TSAN_TESTS := test_study test_suite test_web test_bridge test_learn
tsan: deps
	cmake --preset tsan
	cmake --build build/tsan -j $(JOBS) --target $(TSAN_TESTS)
	ctest --preset tsan -j $(JOBS) -L '^($(subst $(space),|,$(TSAN_TESTS)))$$'
space := $(subst ,, )

# Every fuzz target for FUZZ_SECONDS seconds each: executions, coverage and findings per target.
fuzz: deps
	cmake --preset asan
	cmake --build build/asan -j $(JOBS) --target fuzz_targets
	FUZZ_PARALLEL=$(JOBS) bash scripts/fuzz.sh build/asan $(FUZZ_SECONDS)

format:
	clang-format -i $$(git ls-files '*.h' '*.cc')

clean:
	rm -rf build
