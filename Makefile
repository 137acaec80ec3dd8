# The two commands of the README: `make demo` and `make test`. Each installs what it needs first.
# JOBS defaults to the machine's cores (2 on the project's machines).
JOBS ?= $(shell nproc)
# demo and bench use the optimised build; tests use the same optimisation with assertions on.
PRESET ?= release
TEST_PRESET ?= checked
BUILD := build/$(PRESET)
TEST_BUILD := build/$(TEST_PRESET)

.PHONY: all deps configure build demo test test-asan bench clean

all: build

deps:
	@bash scripts/install-deps.sh

# `make demo` configures the release build without the tests and benchmarks; these presets build
# them, so `make build` and `make test` turn them back on (the other presets choose for themselves).
FULL_PRESETS := dev checked release
full_config = $(if $(filter $(1),$(FULL_PRESETS)),-DSIGNCOM_BUILD_TESTS=ON -DSIGNCOM_BUILD_BENCH=ON)

configure: deps
	@cmake --preset $(PRESET) $(call full_config,$(PRESET)) >/dev/null

build: configure
	@cmake --build $(BUILD) -j $(JOBS)

# Builds only what scripts/demo.sh runs (the player, the dbtool and signcom-render-check: target
# signcom_demo_programs, player/app/CMakeLists.txt), with the release preset and no tests or
# benchmarks, after installing only the packages those need (install-deps.sh demo; GoogleTest, Google
# Benchmark and the Python test tools stay with `make test`). Then packs the bundled sample corpus,
# shows what it holds, renders the first sentence of the cocktail story and says how to watch it.
# Each stage prints a line with the time since `make demo` started.
DEMO_CONFIG := -DSIGNCOM_BUILD_TESTS=OFF -DSIGNCOM_BUILD_BENCH=OFF
demo:
	@t0=$$(date +%s); stage() { echo "== make demo [$$(( $$(date +%s) - t0 )) s]: $$*"; }; \
	stage "Debian packages of the player and the dbtool (scripts/install-deps.sh demo)" && \
	bash scripts/install-deps.sh demo && \
	stage "configure $(BUILD) (cmake --preset $(PRESET), no tests, no benchmarks)" && \
	cmake --preset $(PRESET) $(DEMO_CONFIG) >/dev/null && \
	stage "build signcom-player, signcom-dbtool and signcom-render-check in $(BUILD) ([done/total elapsed])" && \
	NINJA_STATUS="[%f/%t %es] " cmake --build $(BUILD) -j $(JOBS) --target signcom_demo_programs && \
	stage "pack, query, verify and render (scripts/demo.sh $(BUILD))" && \
	SIGNCOM_DEMO_T0=$$t0 bash scripts/demo.sh $(BUILD)

test: deps
	@cmake --preset $(TEST_PRESET) $(call full_config,$(TEST_PRESET)) >/dev/null
	@cmake --build $(TEST_BUILD) -j $(JOBS)
	@bash scripts/test-python-env.sh
	@bash scripts/eval-env.sh
	@ctest --test-dir $(TEST_BUILD) -j $(JOBS) --output-on-failure

# The suite under ASan + UBSan (g++ 12; docs/reliability.md): any report fails its test, leaks included.
# verify_asan_link_order=0: the tests' LD_PRELOAD fakes (tests/fakes) and the Mesa driver below come
# before the ASan runtime in the library list. Mesa's software driver (swrast_dri.so) is unloaded at
# eglTerminate while blocks it allocated are still referenced from its own globals, which LSan then
# reports as leaks from "<unknown module>"; preloading it keeps it mapped (its globals stay roots), so
# nothing is suppressed and leak detection stays on for our code. Only ctest runs with the preload.
ASAN_OPTIONS ?= detect_leaks=1:halt_on_error=1:abort_on_error=1:strict_string_checks=1:check_initialization_order=1:verify_asan_link_order=0
UBSAN_OPTIONS ?= halt_on_error=1:print_stacktrace=1
ASAN_PRELOAD ?= $(wildcard /usr/lib/$(shell gcc -dumpmachine)/dri/swrast_dri.so)
test-asan: deps
	@cmake --preset asan-ubsan >/dev/null
	@cmake --build build/asan-ubsan -j $(JOBS)
	@bash scripts/test-python-env.sh
	@bash scripts/eval-env.sh
	@ASAN_OPTIONS=$(ASAN_OPTIONS) UBSAN_OPTIONS=$(UBSAN_OPTIONS) LD_PRELOAD=$(ASAN_PRELOAD) \
	  ctest --test-dir build/asan-ubsan -j $(JOBS) --output-on-failure

# The evaluation kit (docs/evaluation.md): the demo's release programs, then every real sign and
# letter rendered, estimated by MediaPipe Holistic and scored, with the calibration and the stimuli;
# writes build/eval/report.md, report.json and img/. About 5 minutes after the build on 2 cores.
.PHONY: eval
eval:
	@bash scripts/install-deps.sh eval
	@cmake --preset $(PRESET) $(DEMO_CONFIG) >/dev/null
	@cmake --build $(BUILD) -j $(JOBS) --target signcom_demo_programs
	@bash scripts/eval.sh $(BUILD) build/eval
# The avatars as a pose estimator sees them (docs/avatar.md, "Seen by a pose estimator"): each
# bundled and test avatar signs a story sentence and fingerspells; Holistic finds (or not) the face,
# the arms, the right hand and the facing. About 9 minutes for the five on 2 cores.
EVAL_AVATARS ?= assets/avatars/VALID_White_F_1_Casual.glb assets/avatars/VALID_Black_M_1_Busi.glb \
  assets/avatar/signer.glb tests/data/gltf/Godette_vrm_v4.vrm tests/data/gltf/RobotExpressive.glb
.PHONY: eval-avatars
eval-avatars:
	@bash scripts/install-deps.sh eval
	@cmake --preset $(PRESET) $(DEMO_CONFIG) >/dev/null
	@cmake --build $(BUILD) -j $(JOBS) --target signcom_demo_programs
	@bash scripts/eval-env.sh
	@cd tests/eval && GLOG_minloglevel=2 ../../build/evalenv/bin/python -m signcom_eval.avatars \
	  --build ../../$(BUILD) --out ../../build/eval-avatars $(addprefix ../../,$(EVAL_AVATARS))

bench: build
	@bash scripts/bench.sh $(BUILD)

clean:
	rm -rf build

# The C++ layout: .clang-format as clang-format 14 lays it out (scripts/format.sh). `make format`
# rewrites the tracked sources; `make format-check` fails listing those that differ (CI's first stage).
.PHONY: format format-check
format:
	@bash scripts/install-deps.sh format
	@bash scripts/format.sh
format-check:
	@bash scripts/install-deps.sh format
	@bash scripts/format.sh --check

# libFuzzer targets (clang 16, ASan + UBSan): each runs FUZZ_SECONDS seconds from its seeds
# (docs/reliability.md); fails when one crashes. `scripts/fuzz.sh SECONDS TARGET...` runs some.
FUZZ_SECONDS ?= 60
.PHONY: fuzz
fuzz:
	@bash scripts/install-deps.sh fuzz
	@cmake --preset fuzz >/dev/null
	@cmake --build build/fuzz -j $(JOBS) --target fuzz_targets
	@bash scripts/fuzz.sh $(FUZZ_SECONDS)

# aarch64 (docs/arm64.md): installs the cross toolchain and qemu-user (install-deps.sh arm64), makes
# the arm64 sysroot (scripts/arm64-sysroot.sh), configures and builds the cross-arm64 preset, and
# runs the arm64 binaries under qemu-user (scripts/smoke-arm64.sh; SMOKE_RENDER=0 skips the frames).
.PHONY: cross-arm64
cross-arm64:
	@bash scripts/install-deps.sh arm64
	@bash scripts/arm64-sysroot.sh build/sysroot-arm64
	@cmake --preset cross-arm64 >/dev/null
	@cmake --build build/cross-arm64 -j $(JOBS)
	@bash scripts/smoke-arm64.sh build/cross-arm64 build/sysroot-arm64

# Soak (docs/reliability.md "Soak"): the player with --socket --realtime --display none
# under several talking clients, a flooder and a client that never reads, for SOAK_SECONDS; fails
# on an underrun, a crash, or RSS / fd growth beyond the bounds (scripts/soak_driver.py). It uses
# SOAK_BUILD's binaries; by default the release build, built first. CI, after make test:
# `make soak SOAK_SECONDS=60 SOAK_BUILD=build/checked`.
SOAK_SECONDS ?= 600
SOAK_BUILD ?= $(BUILD)
.PHONY: soak
soak:
	@if [ "$(SOAK_BUILD)" = "$(BUILD)" ]; then $(MAKE) --no-print-directory build; fi
	@bash scripts/soak.sh $(SOAK_BUILD) $(SOAK_SECONDS)

# Debian package (docs/kiosk.md "Installing"): `make package` builds build/package/signcom-player_*.deb
# (Release, prefix /usr, no tests); `make package-check` also installs it here with dpkg -i (root),
# runs the installed binaries, checks the units with systemd-analyze, purges it and checks that
# nothing is left (scripts/package-check.sh). `make package-arm64`: the same package for the boards.
PACKAGE_BUILD ?= build/package
.PHONY: package package-check
package:
	@JOBS=$(JOBS) bash scripts/package-check.sh --build-only $(PACKAGE_BUILD)
package-check:
	@JOBS=$(JOBS) bash scripts/package-check.sh $(PACKAGE_BUILD)
# The arm64 package (build/package-arm64/signcom-player_*_arm64.deb): the cross-arm64 preset's
# toolchain and sysroot (docs/arm64.md) with prefix /usr; the default pack is made by the arm64
# signcom-dbtool under qemu-user (CMAKE_CROSSCOMPILING_EMULATOR).
CCACHE_FLAGS := $(if $(shell command -v ccache),-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
.PHONY: package-arm64
package-arm64:
	@bash scripts/install-deps.sh arm64
	@bash scripts/install-deps.sh package
	@bash scripts/arm64-sysroot.sh build/sysroot-arm64
	@cmake --preset cross-arm64 -B build/package-arm64 -DCMAKE_INSTALL_PREFIX=/usr $(CCACHE_FLAGS) >/dev/null
	@cmake --build build/package-arm64 -j $(JOBS) --target package
