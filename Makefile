# gyrokit - top-level Makefile.
#
#   make                     double build: build/lib/libgyrokit.{a,so}, build/bin/gyrokit
#   make GK_REAL=float       float build into build/float/
#   make test                everything the CI checks on the host (see README.md)
#   make test-long           the slow tests
#   make target              Cortex-M4F (float) and Cortex-M7 (double) static libraries
#   make target-test | target-bench | size | stack   (port/cortex-m/target.mk)
#   make format-check | docs     clang-format check, Doxygen API reference (build/docs/)
#   make install PREFIX=...  headers, static library, gyrokit.pc
#   make report [QUICK=1]    validation report build/report/index.html (+ report-check: browser)
#   make bench | demo | venv | clean
#
# Variables honoured: CC, CFLAGS, LDFLAGS, CROSS_COMPILE, PREFIX, DESTDIR, GK_REAL, UNITY_DIR.

FLOAT_FLAGS := -DGK_REAL_FLOAT -Wdouble-promotion
GK_REAL ?= double
ifeq ($(GK_REAL),float)
DEFAULT_BUILD := build/float
REAL_FLAGS := $(FLOAT_FLAGS)
else ifeq ($(GK_REAL),double)
DEFAULT_BUILD := build
REAL_FLAGS :=
else
$(error GK_REAL must be float or double, not '$(GK_REAL)')
endif
BUILD ?= $(DEFAULT_BUILD)

CROSS_COMPILE ?=
ifeq ($(origin CC),default)
CC := $(CROSS_COMPILE)gcc
endif
ifeq ($(origin AR),default)
AR := $(CROSS_COMPILE)ar
endif
NM ?= $(CROSS_COMPILE)nm
SIZE ?= $(CROSS_COMPILE)size
PYTHON ?= python3
PREFIX ?= /usr/local
DESTDIR ?=
UNITY_DIR ?= host_tests/unity
VENV := .venv
VPY := $(VENV)/bin/python

CFLAGS ?= -O2 -g
LDFLAGS ?=
TARGET_FLAGS ?=
INC := -Iinclude -Ilib
WARN := -std=c99 -Wall -Wextra -Wpedantic -Wconversion -Wshadow -Wvla -Wmissing-prototypes \
        -Wstrict-prototypes -Werror
ifeq ($(CROSS_COMPILE),)
PIC := -fPIC
else
PIC :=
endif
# Sanitizers (one definition: the ASan/UBSan test build here, the fuzzers and their replay build
# in host_tests/fuzz/fuzz.mk).
SAN_FLAGS := -fsanitize=address,undefined -fno-sanitize-recover=all
ASAN_CFLAGS := -O1 -g $(SAN_FLAGS) -fno-omit-frame-pointer
ASAN_LDFLAGS := $(SAN_FLAGS)

LIB_SRCS := $(sort $(wildcard lib/*.c))
CLI_SRCS := $(sort $(wildcard port/cli/*.c))
TEST_SRCS := $(sort $(wildcard host_tests/test_*.c))
TEST_NAMES := $(patsubst host_tests/%.c,%,$(TEST_SRCS))
UNITY_SRC := $(UNITY_DIR)/unity.c
BENCH_SRCS := $(sort $(wildcard host_tests/bench/bench_*.c))
HEADERS := $(sort $(wildcard include/gyrokit/*.h))
CPPCHECK ?= cppcheck
CPPCHECK_FLAGS := --std=c99 --enable=warning,performance,portability --error-exitcode=1 --quiet \
                  --inline-suppr -Iinclude -Ilib

.PHONY: all lib tests benches check-c test test-asan test-long cppcheck symcheck \
        install venv bench demo clean help
.DEFAULT_GOAL := all

# ---- one host build variant: library, shared library, cffi declarations, CLI, tests, benches ----
# $(1) name, $(2) build directory, $(3) real-type flags, $(4) CFLAGS, $(5) LDFLAGS.
# Variants: dbl (build/), flt (build/float/), asan (build/asan/, double under ASan/UBSan) and,
# when BUILD names another directory, cur (the GK_REAL build in $(BUILD)).
define GK_VARIANT
$(1)_DIR := $(2)
$(1)_OBJS := $$(patsubst lib/%.c,$(2)/obj/lib/%.o,$$(LIB_SRCS))
$(1)_CLI_OBJS := $$(patsubst port/cli/%.c,$(2)/obj/cli/%.o,$$(CLI_SRCS))
$(1)_A := $(2)/lib/libgyrokit.a
$(1)_SO := $(2)/lib/libgyrokit.so
$(1)_CDEF := $(2)/lib/gyrokit.cdef
$(1)_CLI := $(2)/bin/gyrokit
$(1)_UNITY := $(2)/obj/unity/unity.o
$(1)_TESTS := $$(patsubst %,$(2)/tests/%,$$(TEST_NAMES))
$(1)_BENCHES := $$(patsubst host_tests/bench/%.c,$(2)/bench/%,$$(BENCH_SRCS))
$(1)_LIB_CFLAGS := $$(WARN) $(3) $$(INC) $$(TARGET_FLAGS) $$(PIC) $(4) -MMD -MP
# Tests and host tools: C99 and warnings as errors, without -Wconversion (test macros).
$(1)_TEST_CFLAGS := -std=c99 -Wall -Wextra -Werror -D_POSIX_C_SOURCE=200809L \
  $$(filter -DGK_REAL_FLOAT,$(3)) $$(INC) -I$$(UNITY_DIR) -Iport/cli $$(UNITY_DEFS) $(4) -MMD -MP
$(1)_LDFLAGS := $(5)

$(2)/obj/lib/%.o: lib/%.c
	@mkdir -p $$(@D)
	$$(CC) $$($(1)_LIB_CFLAGS) -c $$< -o $$@

$$($(1)_A): $$($(1)_OBJS)
	@mkdir -p $$(@D)
	rm -f $$@
	$$(AR) rcs $$@ $$^

$$($(1)_SO): $$($(1)_OBJS)
	@mkdir -p $$(@D)
	$$(CC) -shared $$($(1)_LDFLAGS) -o $$@ $$^ -lm

# The public headers preprocessed for the library's real type: the only description of the ABI
# the Python binding (cffi, tools/gyrosim/binding.py) and the export check read. System headers
# are replaced by empty ones (cffi knows the <stdint.h>/<stddef.h> types); -dD keeps the GK_
# constants.
$$($(1)_CDEF): $$(HEADERS)
	@mkdir -p $$(@D) $(2)/cdef-sys
	@touch $(2)/cdef-sys/stdint.h $(2)/cdef-sys/stddef.h
	gcc -E -P -dD -nostdinc -I$(2)/cdef-sys -Iinclude $$(filter -DGK_REAL_FLOAT,$(3)) \
	  include/gyrokit/gyrokit.h > $$@.tmp && mv $$@.tmp $$@

$(2)/obj/cli/%.o: port/cli/%.c
	@mkdir -p $$(@D)
	$$(CC) $$($(1)_TEST_CFLAGS) -c $$< -o $$@

$$($(1)_CLI): $$($(1)_CLI_OBJS) $$($(1)_A)
	@mkdir -p $$(@D)
	$$(CC) $$($(1)_LDFLAGS) -o $$@ $$($(1)_CLI_OBJS) $$($(1)_A) -lm

$$($(1)_UNITY): $$(UNITY_SRC)
	@mkdir -p $$(@D)
	$$(CC) $$(filter-out -Werror,$$($(1)_TEST_CFLAGS)) -c $$< -o $$@

$(2)/tests/%: host_tests/%.c $$($(1)_UNITY) $$($(1)_A)
	@mkdir -p $$(@D)
	$$(CC) $$($(1)_TEST_CFLAGS) $$($(1)_LDFLAGS) -o $$@ $$< $$($(1)_UNITY) $$($(1)_A) -lm

$(2)/bench/%: host_tests/bench/%.c $$($(1)_A)
	@mkdir -p $$(@D)
	$$(CC) $$($(1)_TEST_CFLAGS) $$($(1)_LDFLAGS) -o $$@ $$< $$($(1)_A) -lm

ifeq ($$(CROSS_COMPILE),)
$(1)_ALL := $$($(1)_A) $$($(1)_SO) $$($(1)_CDEF) $$($(1)_CLI)
else
$(1)_ALL := $$($(1)_A)
endif
.PHONY: all-$(1) tests-$(1)
all-$(1): $$($(1)_ALL)
tests-$(1): $$($(1)_TESTS)

-include $$(wildcard $(2)/obj/*/*.d $(2)/tests/*.d $(2)/bench/*.d)
endef

UNITY_DEFS :=
ifneq ($(UNITY_DIR),host_tests/unity)
UNITY_DEFS := -DUNITY_INCLUDE_DOUBLE
endif

$(eval $(call GK_VARIANT,dbl,build,,$(CFLAGS),$(LDFLAGS)))
$(eval $(call GK_VARIANT,flt,build/float,$(FLOAT_FLAGS),$(CFLAGS),$(LDFLAGS)))
$(eval $(call GK_VARIANT,asan,build/asan,,$(ASAN_CFLAGS),$(ASAN_LDFLAGS)))
ifeq ($(BUILD),$(DEFAULT_BUILD))
CUR := $(if $(filter float,$(GK_REAL)),flt,dbl)
else ifneq ($(filter $(BUILD),build build/float build/asan),)
$(error BUILD=$(BUILD) is the directory of another build variant)
else
CUR := cur
$(eval $(call GK_VARIANT,cur,$(BUILD),$(REAL_FLAGS),$(CFLAGS),$(LDFLAGS)))
endif

# The variant of this invocation (GK_REAL, BUILD).
LIB_OBJS := $($(CUR)_OBJS)
LIB_A := $($(CUR)_A)
CDEF := $($(CUR)_CDEF)
TEST_BINS := $($(CUR)_TESTS)
all: all-$(CUR)
lib: $(LIB_A)
tests: $(TEST_BINS)
benches: $($(CUR)_BENCHES)

# Run the C tests of this build (one real type).
check-c: tests
	@fail=0; for t in $(TEST_BINS); do echo "== $$t"; $$t || fail=1; done; exit $$fail

test-asan: tests-asan
	@fail=0; for t in $(asan_TESTS); do echo "== $$t"; $$t || fail=1; done; exit $$fail

# ---- the full host test (the README's test command) ----
$(VENV)/.stamp: tools/requirements.txt tools/constraints.txt tools/pyproject.toml
	@echo "== first run: creating the Python environment $(VENV) from tools/requirements.txt" \
	  "(pinned; downloads about 150 MB, takes a few minutes; needs python3-venv on Debian)"
	$(PYTHON) -m venv $(VENV) || { echo "python3 -m venv failed: on Debian install python3-venv"; exit 1; }
	$(VPY) -m pip install --disable-pip-version-check --progress-bar off -r tools/requirements.txt -c tools/constraints.txt
	$(VPY) -m pip install --disable-pip-version-check -q --no-deps --no-build-isolation -e tools
	@echo "== Python environment ready"
	touch $@

venv: $(VENV)/.stamp

# Every stage is a target that runs its checks through host_tests/run_tests.py, which writes
# the stage's counts to build/results/<stage>.json (a stage records its failures and does not
# stop make); `test` then adds them up and prints `N passed, M failed` (exit 1 on any failure).
# The stages are independent: `make -j2 test` runs them in parallel.
RESULTS := build/results
RUN := $(VPY) host_tests/run_tests.py
PYTEST := $(VPY) -m pytest -q --import-mode=importlib -p no:cacheprovider host_tests/py tools/tests
TEST_STAGES := c-double c-float c-asan symcheck exports cppcheck pytest
TEST_LONG_STAGES := c-double c-float pytest-long
.PHONY: $(addprefix test-stage-,$(TEST_STAGES) pytest-long)

# Unity suites: every test case counts; a crash or a missing summary counts as one failure.
test-stage-c-double: tests-dbl $(VENV)/.stamp
	@$(RUN) unity --out $(RESULTS)/c-double.json $(dbl_TESTS)
test-stage-c-float: tests-flt $(VENV)/.stamp
	@$(RUN) unity --out $(RESULTS)/c-float.json $(flt_TESTS)
test-stage-c-asan: tests-asan $(VENV)/.stamp
	@$(RUN) unity --out $(RESULTS)/c-asan.json $(asan_TESTS)

# No heap, stdio or process exit in the library objects (both real types), and the negative
# control: symcheck_bad.o (malloc, printf) must be rejected.
SYMCHECK_BAD := build/symcheck/symcheck_bad.o
$(SYMCHECK_BAD): host_tests/symcheck_bad.c
	@mkdir -p $(@D)
	$(CC) -std=c99 -c $< -o $@
test-stage-symcheck: $(dbl_OBJS) $(flt_OBJS) $(SYMCHECK_BAD) $(VENV)/.stamp
	@$(RUN) check --out $(RESULTS)/symcheck.json \
	  --name "forbidden symbols, double objects" -- sh host_tests/symcheck.sh $(NM) $(dbl_OBJS) \
	  --name "forbidden symbols, float objects" -- sh host_tests/symcheck.sh $(NM) $(flt_OBJS) \
	  --name "forbidden symbols, negative control rejected" --expect-fail --expect-output malloc \
	    -- sh host_tests/symcheck.sh $(NM) $(SYMCHECK_BAD)

# Exports: every global symbol defined by the library is gk_* declared in a public header
# (read from the preprocessed headers, gyrokit.cdef) or gki_* (internal); the negative control
# symcheck_bad.o (exports gk_not_declared and an unprefixed function) must be rejected.
EXPORTCHECK := $(VPY) host_tests/exportcheck.py --nm $(NM)
test-stage-exports: $(dbl_OBJS) $(flt_OBJS) $(dbl_CDEF) $(flt_CDEF) $(SYMCHECK_BAD) $(VENV)/.stamp
	@$(RUN) check --out $(RESULTS)/exports.json \
	  --name "exports, double objects" -- $(EXPORTCHECK) --cdef $(dbl_CDEF) $(dbl_OBJS) \
	  --name "exports, float objects" -- $(EXPORTCHECK) --cdef $(flt_CDEF) $(flt_OBJS) \
	  --name "exports, negative control rejected" --expect-fail --expect-output gk_not_declared \
	    --expect-output symcheck_bad -- $(EXPORTCHECK) --cdef $(dbl_CDEF) $(SYMCHECK_BAD)

test-stage-cppcheck: $(VENV)/.stamp
	@$(RUN) check --out $(RESULTS)/cppcheck.json --skip-unless $(CPPCHECK) \
	  --name "cppcheck lib/ (double)" -- $(CPPCHECK) $(CPPCHECK_FLAGS) lib/ \
	  --name "cppcheck lib/ (float)" -- $(CPPCHECK) $(CPPCHECK_FLAGS) -DGK_REAL_FLOAT lib/

# pytest uses both real types' shared libraries, cffi declarations and CLIs.
test-stage-pytest: all-dbl all-flt $(VENV)/.stamp
	@$(RUN) pytest --out $(RESULTS)/pytest.json --junit $(RESULTS)/pytest.xml -- $(PYTEST) -m "not slow"
test-stage-pytest-long: all-dbl all-flt $(VENV)/.stamp
	@$(RUN) pytest --out $(RESULTS)/pytest-long.json --junit $(RESULTS)/pytest-long.xml -- $(PYTEST) -m slow

test: $(addprefix test-stage-,$(TEST_STAGES))
	@$(RUN) summary $(patsubst %,$(RESULTS)/%.json,$(TEST_STAGES))

test-long: $(addprefix test-stage-,$(TEST_LONG_STAGES))
	@$(RUN) summary $(patsubst %,$(RESULTS)/%.json,$(TEST_LONG_STAGES))

cppcheck:
	$(CPPCHECK) $(CPPCHECK_FLAGS) lib/
	$(CPPCHECK) $(CPPCHECK_FLAGS) -DGK_REAL_FLOAT lib/

# No heap, stdio or process exit in the library's objects (this build).
symcheck: $(LIB_OBJS)
	sh host_tests/symcheck.sh $(NM) $(LIB_OBJS)

# ---- C style and API reference ----
CLANG_FORMAT ?= clang-format
DOXYGEN ?= doxygen
# The project's C sources and headers; the bundled Unity (host_tests/unity/) keeps its own style.
FORMAT_SRCS := $(filter-out host_tests/unity/%,$(sort $(wildcard lib/*.[ch] include/gyrokit/*.h \
                 port/*/*.[ch] host_tests/*.[ch] host_tests/*/*.[ch])))
.PHONY: format-check format docs
format-check:
	$(CLANG_FORMAT) --style=file --dry-run -Werror $(FORMAT_SRCS)
	@echo "format-check: $(words $(FORMAT_SRCS)) files follow .clang-format"
format:
	$(CLANG_FORMAT) --style=file -i $(FORMAT_SRCS)

# API reference from the public headers into build/docs/html (warnings are errors).
docs: $(HEADERS) tools/docs/Doxyfile
	@mkdir -p build/docs
	$(DOXYGEN) tools/docs/Doxyfile
	@echo "docs: build/docs/html/index.html"

# ---- install ----
install: $(LIB_A)
	install -d $(DESTDIR)$(PREFIX)/include/gyrokit $(DESTDIR)$(PREFIX)/lib/pkgconfig
	install -m 644 $(HEADERS) $(DESTDIR)$(PREFIX)/include/gyrokit/
	install -m 644 $(LIB_A) $(DESTDIR)$(PREFIX)/lib/
	sed -e 's|@PREFIX@|$(PREFIX)|' -e 's|@VERSION@|'`sed -n 's/^#define GK_VERSION_STRING "\([^"]*\)".*/\1/p' include/gyrokit/gk_common.h`'|' \
	  -e 's|@CFLAGS@|$(filter -DGK_REAL_FLOAT,$(REAL_FLAGS))|' port/gyrokit.pc.in \
	  > $(DESTDIR)$(PREFIX)/lib/pkgconfig/gyrokit.pc

# ---- benchmarks and demo ----
.PHONY: bench-host
bench: bench-host target-bench
bench-host: $(VENV)/.stamp all-dbl all-flt $(dbl_BENCHES) $(flt_BENCHES)
	@for s in $(sort $(wildcard host_tests/bench/*.py)); do echo "== $$s"; $(VPY) $$s || exit 1; done

demo: $(VENV)/.stamp all-dbl
	$(VPY) -m gyrosim demo

# Validation report (build/report/index.html) from live runs; QUICK=1 for the reduced one.
.PHONY: report report-check
report: $(VENV)/.stamp all-dbl all-flt $(dbl_TESTS) $(flt_TESTS) $(dbl_BENCHES) $(flt_BENCHES)
	$(VPY) -m gyrosim report $(if $(QUICK),--quick)

# The report opened in headless Chromium: every section, table and image rendered.
report-check: report
	GK_REPORT_BROWSER=1 $(VPY) -m pytest -q -p no:cacheprovider host_tests/py/test_report_browser.py

clean:
	rm -rf build

help:
	@sed -n '2,15p' Makefile

include port/cortex-m/target.mk
include host_tests/fuzz/fuzz.mk
