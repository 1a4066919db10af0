# privflock — the commands a newcomer runs:
#   make demo    install dependencies, build, run a small example
#   make test    install dependencies, build, run every test (private network namespace)
#   make bench   build and run the benchmarks
#   make package the Debian package, $(BUILD)/privflock_VERSION_amd64.deb (deploy/README.md)
#   make test-multihost   the multi-host test (namespace hosts on a private bridge)
BUILD ?= build
BUILD_TYPE ?= Release
JOBS ?= $(shell nproc)

.PHONY: all deps configure build test test-multihost demo bench package clean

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

clean:
	rm -rf $(BUILD)

# The Debian package (CPack): $(BUILD)/privflock_VERSION_amd64.deb.
package: build
	cmake --build $(BUILD) --target package
