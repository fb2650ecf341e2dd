# luxfield: the two commands a new user needs are `make demo` and `make test`.
# Each installs missing system packages, configures and builds in build/ first.
MAKEFLAGS += --no-print-directory
BUILD    ?= build
TYPE     ?= Release
JOBS     ?= $(shell nproc)
OUT      ?= out
# Warnings are errors in CI (CI=true) and whenever WERROR=ON.
WERROR   ?= $(if $(CI),ON,OFF)
# `make test SANITIZE=1`: AddressSanitizer + UndefinedBehaviorSanitizer build in build-asan/.
ifdef SANITIZE
BUILD    := build-asan
TYPE     := RelWithDebInfo
SANFLAGS := -DLUXFIELD_SANITIZE=ON
export LSAN_OPTIONS := suppressions=$(CURDIR)/scripts/lsan.supp:print_suppressions=0
export UBSAN_OPTIONS := print_stacktrace=1
endif

.PHONY: all deps configure build demo test test-all bench fuzz fuzz-build clean install format

all: build

deps:
	@bash scripts/install-deps.sh

configure: deps
	@cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=$(TYPE) -DLUXFIELD_WERROR=$(WERROR) $(SANFLAGS) > $(BUILD).configure.log 2>&1 \
	  || (cat $(BUILD).configure.log; exit 1)

build: configure
	@cmake --build $(BUILD) -j $(JOBS)

demo: build
	@$(BUILD)/bin/luxfield demo --out $(OUT)

# The default suite: every test labelled `unit` (quick) and the report check (`report`: the quick
# demo's out/report.html in headless Chromium).
test: build
	@cd $(BUILD) && ctest -L 'unit|report' --output-on-failure -j $(JOBS)

# Everything, including the heavy statistical tests.
test-all: build
	@cd $(BUILD) && ctest --output-on-failure -j $(JOBS)

# Every C++ source formatted by .clang-format (Debian's clang-format); the default suite checks it
# (Format.TreeIsFormatted).
format: deps
	@bash scripts/format.sh

# The Python package into /usr/bin/python3's site-packages (docs/PYTHON.md).
install: build
	@cmake --install $(BUILD)

bench: build
	@bash scripts/bench.sh $(BUILD)

# libFuzzer harnesses (fuzz/, docs/RELIABILITY.md), built with clang, ASan and UBSan in build-fuzz/;
# not part of `make test`. `make fuzz` builds them and runs each for FUZZ_SECONDS (default 60) on
# its seed corpus; scripts/fuzz.sh HARNESS SECONDS runs one for a campaign.
FUZZ_SECONDS ?= 60
fuzz-build:
	@bash scripts/install-deps.sh --fuzz
	@CC=clang CXX=clang++ cmake -S . -B build-fuzz -DCMAKE_BUILD_TYPE=RelWithDebInfo -DLUXFIELD_FUZZ=ON \
	  -DLUXFIELD_BUILD_TESTS=OFF -DLUXFIELD_BUILD_BENCH=OFF > build-fuzz.configure.log 2>&1 \
	  || (cat build-fuzz.configure.log; exit 1)
	@cmake --build build-fuzz -j $(JOBS)

fuzz: fuzz-build
	@for h in lightfield sampler_table tm25 ies ldt scene capture image reference response capture_process; do \
	  bash scripts/fuzz.sh $$h $(FUZZ_SECONDS) || exit 1; done

clean:
	rm -rf build build-asan build-fuzz build.configure.log build-asan.configure.log build-fuzz.configure.log
