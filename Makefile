# The entry points of the README. Each installs missing Debian packages first (scripts/install-deps
# is quick when nothing is missing), then configures and builds with the CMake presets.

JOBS ?= 2
SCENARIO ?=

.PHONY: all deps build run test test-debug test-tsan lint fuzz fuzz-smoke bench clean
# One step at a time even under make -j: the steps share build folders (the build itself is
# parallel, JOBS jobs).
.NOTPARALLEL:

all: build

deps:
	@scripts/install-deps
	@scripts/install-web

# Release build: the command line at build/bin/mrs and the benchmark programs in build/bin/.
build: deps
	cmake --preset release >/dev/null
	cmake --build --preset release -j $(JOBS)

run: build
	build/bin/mrs run $(SCENARIO)

# The whole suite: every test with ASan+UBSan, then the concurrency tests with TSan, the format and
# lint checks, and 500 inputs of each fuzz target from a fixed seed.
# Each stage's wall time is printed at the end (scripts/stage), also when one fails.
test: deps
	@scripts/stage --reset
	@$(MAKE) --no-print-directory test-debug test-tsan lint fuzz-smoke; rc=$$?; scripts/stage --report; exit $$rc

# The browser tests (label `browser`) need Chromium and the npm packages, which deps installs:
# here they fail rather than skip when those are missing.
# Tests labelled `corpus` read the outside corpus ($$MRS_SHARED_DATA, else ../shared/data): they
# skip when it is missing, or fail with MRS_REQUIRE_CORPUS=1 (as CI runs them).
test-debug: deps
	cmake --preset debug >/dev/null
	scripts/stage "debug build" cmake --build --preset debug -j $(JOBS)
	@if [ "$${MRS_REQUIRE_CORPUS:-0}" != 0 ]; then scripts/corpus-status build/debug; fi
	@MRS_REQUIRE_BROWSER=1 scripts/stage "debug tests" ctest --preset debug; rc=$$?; scripts/corpus-status build/debug || rc=1; exit $$rc

test-tsan: deps
	cmake --preset tsan >/dev/null
	scripts/stage "tsan build" cmake --build --preset tsan -j $(JOBS) --target mrs_concurrency_tests
	scripts/stage "tsan tests" ctest --preset tsan

# clang-format over the tree and clang-tidy over every source of the debug build.
lint: deps
	cmake --preset debug >/dev/null
	scripts/stage lint scripts/lint build/debug

# The loaders' libFuzzer targets (clang, ASan, UBSan): FUZZ_SECONDS each (default 10 minutes),
# FUZZ_JOBS at a time. `make test` runs 500 inputs of each from a fixed seed (scripts/fuzz --smoke).
FUZZ_SECONDS ?= 600
FUZZ_JOBS ?= 1
fuzz: deps
	FUZZ_JOBS=$(FUZZ_JOBS) scripts/fuzz $(FUZZ_SECONDS)

fuzz-smoke: deps
	scripts/stage "fuzz smoke" scripts/fuzz --smoke

bench: build
	@for b in build/bin/bench_*; do echo "== $$b"; $$b || exit 1; done

clean:
	rm -rf build
