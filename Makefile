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
export LSAN_OPTIONS := suppressions=$(CURDIR)/scripts/lsan.supp
export UBSAN_OPTIONS := print_stacktrace=1
endif

.PHONY: all deps configure build demo test test-all bench clean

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

bench: build
	@bash scripts/bench.sh $(BUILD)

clean:
	rm -rf build build-asan build.configure.log build-asan.configure.log
