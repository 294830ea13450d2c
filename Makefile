# The README's two commands: `make demo` and `make test`. Everything else is a helper.
BUILD_DIR ?= build
JOBS ?= $(shell nproc)
CMAKE_FLAGS ?=

.PHONY: all deps configure build test demo bench deploy-test clean

all: build

deps:
	./scripts/install-deps.sh

$(BUILD_DIR)/build.ninja:
	cmake -S . -B $(BUILD_DIR) -G Ninja $(CMAKE_FLAGS)

configure: $(BUILD_DIR)/build.ninja

build: deps configure
	cmake --build $(BUILD_DIR) -j $(JOBS)

test: build
	cd $(BUILD_DIR) && ctest --output-on-failure -j $(JOBS) --timeout 600

demo: build
	./scripts/demo.sh $(BUILD_DIR)

bench: build
	./bench/run_all.sh $(BUILD_DIR)

# Builds the container image and runs server + replay containers (slow; see README).
deploy-test: build
	./tests/deploy/run.sh $(BUILD_DIR)

clean:
	rm -rf $(BUILD_DIR)
