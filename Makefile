# The two commands of the README: `make demo` and `make test`. Each installs what it needs first.
# JOBS defaults to the machine's cores (2 on the project's machines).
JOBS ?= $(shell nproc)
PRESET ?= release
BUILD := build/$(PRESET)
DBTOOL := $(BUILD)/dbtool/tool/signcom-dbtool

.PHONY: all deps configure build demo test test-asan bench clean

all: build

deps:
	@bash scripts/install-deps.sh

configure: deps
	@cmake --preset $(PRESET) >/dev/null

build: configure
	@cmake --build $(BUILD) -j $(JOBS)

# Packs the bundled sample corpus into the default pack and shows what it holds.
demo: build
	@bash scripts/demo.sh $(BUILD)

test: build
	@bash scripts/test-python-env.sh
	@ctest --test-dir $(BUILD) -j $(JOBS) --output-on-failure

test-asan:
	@$(MAKE) --no-print-directory test PRESET=asan-ubsan

bench: build
	@bash scripts/bench.sh $(BUILD)

clean:
	rm -rf build
