# gyrokit - top-level Makefile.
#
#   make                     double build: build/lib/libgyrokit.{a,so}, build/bin/gyrokit
#   make GK_REAL=float       float build into build/float/
#   make test                everything the CI checks on the host (see README.md)
#   make test-long           the slow tests
#   make target              Cortex-M4F (float) and Cortex-M7 (double) static libraries
#   make install PREFIX=...  headers, static library, gyrokit.pc
#   make bench | demo | venv | clean
#
# Variables honoured: CC, CFLAGS, LDFLAGS, CROSS_COMPILE, PREFIX, DESTDIR, GK_REAL, UNITY_DIR.

GK_REAL ?= double
ifeq ($(GK_REAL),float)
BUILD ?= build/float
REAL_FLAGS := -DGK_REAL_FLOAT -Wdouble-promotion
else ifeq ($(GK_REAL),double)
BUILD ?= build
REAL_FLAGS :=
else
$(error GK_REAL must be float or double, not '$(GK_REAL)')
endif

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
LIB_CFLAGS = $(WARN) $(REAL_FLAGS) $(INC) $(TARGET_FLAGS) $(PIC) $(CFLAGS) -MMD -MP
# Tests and host tools: C99 and warnings as errors, without -Wconversion (test macros).
TEST_CFLAGS = -std=c99 -Wall -Wextra -Werror -D_POSIX_C_SOURCE=200809L \
              $(filter -DGK_REAL_FLOAT,$(REAL_FLAGS)) $(INC) -I$(UNITY_DIR) -Iport/cli $(CFLAGS) \
              -MMD -MP
ifneq ($(UNITY_DIR),host_tests/unity)
TEST_CFLAGS += -DUNITY_INCLUDE_DOUBLE
endif

LIB_SRCS := $(sort $(wildcard lib/*.c))
LIB_OBJS := $(patsubst lib/%.c,$(BUILD)/obj/lib/%.o,$(LIB_SRCS))
LIBDIR ?= $(BUILD)/lib
LIB_A := $(LIBDIR)/libgyrokit.a
LIB_SO := $(LIBDIR)/libgyrokit.so
CLI_SRCS := $(sort $(wildcard port/cli/*.c))
CLI_OBJS := $(patsubst port/cli/%.c,$(BUILD)/obj/cli/%.o,$(CLI_SRCS))
CLI := $(BUILD)/bin/gyrokit
TEST_SRCS := $(sort $(wildcard host_tests/test_*.c))
TEST_BINS := $(patsubst host_tests/%.c,$(BUILD)/tests/%,$(TEST_SRCS))
UNITY_SRC := $(UNITY_DIR)/unity.c
UNITY_OBJ := $(BUILD)/obj/unity/unity.o
BENCH_SRCS := $(sort $(wildcard host_tests/bench/bench_*.c))
BENCH_BINS := $(patsubst host_tests/bench/%.c,$(BUILD)/bench/%,$(BENCH_SRCS))
HEADERS := $(sort $(wildcard include/gyrokit/*.h))

.PHONY: all lib tests benches check-c test test-c test-asan test-long cppcheck symcheck \
        target target-one install venv bench demo clean help
.DEFAULT_GOAL := all

CDEF := $(LIBDIR)/gyrokit.cdef
ifeq ($(CROSS_COMPILE),)
all: $(LIB_A) $(LIB_SO) $(CDEF) $(CLI)
else
all: $(LIB_A)
endif
lib: $(LIB_A)

$(BUILD)/obj/lib/%.o: lib/%.c
	@mkdir -p $(@D)
	$(CC) $(LIB_CFLAGS) -c $< -o $@

$(LIB_A): $(LIB_OBJS)
	@mkdir -p $(@D)
	rm -f $@
	$(AR) rcs $@ $^

$(LIB_SO): $(LIB_OBJS)
	@mkdir -p $(@D)
	$(CC) -shared $(LDFLAGS) -o $@ $^ -lm

# The public headers preprocessed for the library's real type: the only description of the ABI
# the Python binding (cffi, tools/gyrosim/binding.py) reads. System headers are replaced by empty
# ones (cffi knows the <stdint.h>/<stddef.h> types); -dD keeps the GK_ constants.
$(CDEF): $(HEADERS)
	@mkdir -p $(@D) $(BUILD)/cdef-sys
	@touch $(BUILD)/cdef-sys/stdint.h $(BUILD)/cdef-sys/stddef.h
	gcc -E -P -dD -nostdinc -I$(BUILD)/cdef-sys -Iinclude $(filter -DGK_REAL_FLOAT,$(REAL_FLAGS)) \
	  include/gyrokit/gyrokit.h > $@.tmp && mv $@.tmp $@

$(BUILD)/obj/cli/%.o: port/cli/%.c
	@mkdir -p $(@D)
	$(CC) $(TEST_CFLAGS) -c $< -o $@

$(CLI): $(CLI_OBJS) $(LIB_A)
	@mkdir -p $(@D)
	$(CC) $(LDFLAGS) -o $@ $(CLI_OBJS) $(LIB_A) -lm

$(UNITY_OBJ): $(UNITY_SRC)
	@mkdir -p $(@D)
	$(CC) $(filter-out -Werror,$(TEST_CFLAGS)) -c $< -o $@

$(BUILD)/tests/%: host_tests/%.c $(UNITY_OBJ) $(LIB_A)
	@mkdir -p $(@D)
	$(CC) $(TEST_CFLAGS) $(LDFLAGS) -o $@ $< $(UNITY_OBJ) $(LIB_A) -lm

$(BUILD)/bench/%: host_tests/bench/%.c $(LIB_A)
	@mkdir -p $(@D)
	$(CC) $(TEST_CFLAGS) $(LDFLAGS) -o $@ $< $(LIB_A) -lm

tests: $(TEST_BINS)
benches: $(BENCH_BINS)

# Run the C tests of this build (one real type).
check-c: tests
	@fail=0; for t in $(TEST_BINS); do echo "== $$t"; $$t || fail=1; done; exit $$fail

# ---- the full host test (the README's test command) ----
$(VENV)/.stamp: tools/requirements.txt tools/pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(VPY) -m pip install --disable-pip-version-check -q -r tools/requirements.txt
	$(VPY) -m pip install --disable-pip-version-check -q --no-deps --no-build-isolation -e tools
	touch $@

venv: $(VENV)/.stamp

test: $(VENV)/.stamp
	$(MAKE) --no-print-directory all tests GK_REAL=double
	$(MAKE) --no-print-directory all tests GK_REAL=float
	$(MAKE) --no-print-directory tests BUILD=build/asan CFLAGS="-O1 -g -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all" LDFLAGS="-fsanitize=address,undefined"
	$(VPY) host_tests/run_tests.py

test-asan:
	$(MAKE) --no-print-directory check-c BUILD=build/asan CFLAGS="-O1 -g -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all" LDFLAGS="-fsanitize=address,undefined"

test-long: $(VENV)/.stamp
	$(MAKE) --no-print-directory all tests GK_REAL=double
	$(MAKE) --no-print-directory all tests GK_REAL=float
	$(VPY) host_tests/run_tests.py --long

cppcheck:
	cppcheck --std=c99 --enable=warning,performance,portability --error-exitcode=1 --quiet \
	  --inline-suppr -Iinclude -Ilib lib/
	cppcheck --std=c99 --enable=warning,performance,portability --error-exitcode=1 --quiet \
	  --inline-suppr -DGK_REAL_FLOAT -Iinclude -Ilib lib/

# No heap, stdio or process exit in the library's objects.
symcheck: $(LIB_A)
	sh host_tests/symcheck.sh $(NM) $(LIB_OBJS)

# ---- Cortex-M cross builds ----
M4F_FLAGS := -mcpu=cortex-m4 -mthumb -mfpu=fpv4-sp-d16 -mfloat-abi=hard -ffunction-sections -fdata-sections
M7_FLAGS := -mcpu=cortex-m7 -mthumb -mfpu=fpv5-d16 -mfloat-abi=hard -ffunction-sections -fdata-sections
ARM := arm-none-eabi-
target:
	$(MAKE) --no-print-directory lib CROSS_COMPILE=$(ARM) CC=$(ARM)gcc AR=$(ARM)ar GK_REAL=float \
	  BUILD=build/cortex-m4f LIBDIR=build/cortex-m4f CFLAGS=-Os TARGET_FLAGS="$(M4F_FLAGS)"
	$(MAKE) --no-print-directory lib CROSS_COMPILE=$(ARM) CC=$(ARM)gcc AR=$(ARM)ar GK_REAL=double \
	  BUILD=build/cortex-m7 LIBDIR=build/cortex-m7 CFLAGS=-Os TARGET_FLAGS="$(M7_FLAGS)"
	sh host_tests/symcheck.sh $(ARM)nm build/cortex-m4f/obj/lib/*.o
	sh host_tests/symcheck.sh $(ARM)nm build/cortex-m7/obj/lib/*.o
	@echo "== Cortex-M4F (float, -Os) object sizes"; $(ARM)size -t build/cortex-m4f/obj/lib/*.o
	@echo "== Cortex-M7 (double, -Os) object sizes"; $(ARM)size -t build/cortex-m7/obj/lib/*.o

# ---- install ----
install: $(LIB_A)
	install -d $(DESTDIR)$(PREFIX)/include/gyrokit $(DESTDIR)$(PREFIX)/lib/pkgconfig
	install -m 644 $(HEADERS) $(DESTDIR)$(PREFIX)/include/gyrokit/
	install -m 644 $(LIB_A) $(DESTDIR)$(PREFIX)/lib/
	sed -e 's|@PREFIX@|$(PREFIX)|' -e 's|@VERSION@|'`sed -n 's/^#define GK_VERSION_STRING "\(.*\)"/\1/p' include/gyrokit/gk_common.h`'|' \
	  -e 's|@CFLAGS@|$(filter -DGK_REAL_FLOAT,$(REAL_FLAGS))|' port/gyrokit.pc.in \
	  > $(DESTDIR)$(PREFIX)/lib/pkgconfig/gyrokit.pc

# ---- benchmarks and demo ----
bench: $(VENV)/.stamp
	$(MAKE) --no-print-directory all benches GK_REAL=double
	$(MAKE) --no-print-directory all benches GK_REAL=float
	@for s in $(sort $(wildcard host_tests/bench/*.py)); do echo "== $$s"; $(VPY) $$s || exit 1; done
	@if $(MAKE) -n target-bench >/dev/null 2>&1; then $(MAKE) --no-print-directory target-bench; fi

demo: $(VENV)/.stamp
	$(MAKE) --no-print-directory all GK_REAL=double
	$(VPY) -m gyrosim demo

clean:
	rm -rf build

help:
	@sed -n '2,12p' Makefile

-include port/cortex-m/target.mk
-include host_tests/fuzz/fuzz.mk
-include $(LIB_OBJS:.o=.d) $(CLI_OBJS:.o=.d) $(wildcard $(BUILD)/tests/*.d) $(wildcard $(BUILD)/bench/*.d)
