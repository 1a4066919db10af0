# privflock — the commands a newcomer runs:
#   make demo    install dependencies, build, run a small example
#   make test    install dependencies, build, run every test (private network namespace)
#   make bench   build and run the benchmarks
#   make package the Debian package, $(BUILD)/privflock_VERSION_amd64.deb (deploy/README.md)
#   make test-multihost   the multi-host test (namespace hosts on a private bridge)
#   make fuzz    libFuzzer (clang-14, ASan + UBSan) on every parser, FUZZ_SECONDS each (build-fuzz)
#   make test-sanitize    the unit tests and fuzz replays built with ASan + UBSan (build-sanitize)
#   make reproduce        the paper's three runs, flock-eval, figures and REPORT.md in OUT (WORKERS=1: a worker pool)
BUILD ?= build
BUILD_TYPE ?= Release
JOBS ?= $(shell nproc)
FUZZ_BUILD ?= build-fuzz
FUZZ_SECONDS ?= 30
SANITIZE_BUILD ?= build-sanitize
OUT ?= runs/reproduce-$(shell date +%Y%m%d-%H%M%S)
WORKERS ?=

.PHONY: all deps configure build test test-multihost demo bench package clean fuzz test-sanitize reproduce

all: build

deps:
	deploy/install-deps.sh

configure: deps
	cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=$(BUILD_TYPE)

build: configure
	cmake --build $(BUILD) -j $(JOBS)

test: build
	tests/netns-run.sh ctest --test-dir $(BUILD) --output-on-failure -j $(JOBS) --timeout 600

# Only the multi-host test (namespace hosts on a private bridge; also part of `make test`).
test-multihost: build
	tests/netns-run.sh ctest --test-dir $(BUILD) --output-on-failure -L multihost

demo: build
	tests/netns-run.sh tools/demo.sh $(BUILD)

bench: build
	tests/netns-run.sh tests/bench/run-all.sh $(BUILD)

# A separate clang build: only the fuzz targets, instrumented for libFuzzer,
# ASan and UBSan; each runs FUZZ_SECONDS over its corpus (tests/fuzz/run-fuzzers.sh).
# (clang leaves C++14 sized deallocation off unless asked; nn/nn_types.hpp uses it.)
fuzz: deps
	CC=clang-14 CXX=clang++-14 cmake -S . -B $(FUZZ_BUILD) -DCMAKE_BUILD_TYPE=RelWithDebInfo \
	  -DCMAKE_CXX_FLAGS=-fsized-deallocation -DPRIVFLOCK_SANITIZE=fuzzer-no-link,address,undefined \
	  -DPRIVFLOCK_FUZZ_ENGINE=libfuzzer -DPRIVFLOCK_BUILD_BENCH=OFF
	cmake --build $(FUZZ_BUILD) -j $(JOBS) --target fuzz-targets
	tests/fuzz/run-fuzzers.sh $(FUZZ_BUILD) $(FUZZ_SECONDS)

# The gtest suites (ctest names "Suite.Test") and the fuzz replays, built with
# ASan and UBSan (g++; its -fsanitize=undefined leaves out float-cast-overflow,
# so it is asked for). Fast DDS 2.9.1 itself deletes its StatisticsReaderImpl
# through a base of another size (ASan's new-delete-type-mismatch, inside
# libfastrtps, on every DataReader deletion), so that one check is off; leaks
# to ignore go in tests/sanitizer-suppressions.txt.
test-sanitize: deps
	cmake -S . -B $(SANITIZE_BUILD) -DCMAKE_BUILD_TYPE=RelWithDebInfo \
	  -DPRIVFLOCK_SANITIZE=address,undefined,float-cast-overflow \
	  -DPRIVFLOCK_BUILD_BENCH=OFF
	cmake --build $(SANITIZE_BUILD) -j $(JOBS)
	ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:detect_stack_use_after_return=1:new_delete_type_mismatch=0 \
	LSAN_OPTIONS=suppressions=$(CURDIR)/tests/sanitizer-suppressions.txt:print_suppressions=0 \
	UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
	  tests/netns-run.sh ctest --test-dir $(SANITIZE_BUILD) --output-on-failure -j $(JOBS) --timeout 1200 -R '\.|^fuzz_replay_'

# The paper's line, sine and chevron runs, flock-eval (champions in index and
# shuffled order, the generalisation matrix, σ² 0, 0.25, 1, 4), flock-plot and
# REPORT.md, all in OUT (tools/reproduce/reproduce.sh; docs/reproduction.md).
reproduce: build
	tests/netns-run.sh env WORKERS="$(WORKERS)" JOBS="$(JOBS)" \
	  REPRO_COMMAND="make reproduce$(if $(WORKERS), WORKERS=$(WORKERS))" \
	  tools/reproduce/reproduce.sh $(BUILD) $(OUT)

clean:
	rm -rf $(BUILD)

# The Debian package (CPack): $(BUILD)/privflock_VERSION_amd64.deb.
package: build
	cmake --build $(BUILD) --target package
