# port/cortex-m/target.mk - Cortex-M firmware fitness: the Unity suite on emulated Cortex-M,
# size and stack reports, instruction counts. Included by the top-level Makefile.
#
#   make target-test    C unit tests on qemu-system-arm: Cortex-M4F float (mps2-an386) and
#                       Cortex-M7 double (mps2-an500); results compared with the host builds;
#                       plus the mechanical library checks (target-check)
#   make size           text/data/bss per module, linked flash incl. libm, sizeof of instance structs
#   make stack          -fstack-usage per function, worst-case stack of each public function
#   make target-bench   instructions per call of the hot paths (qemu -icount shift=0)
#   make target-check   no heap/stdio/exit symbols, no .data/.bss, no VLA/alloca, no recursion
#
# See tools/docs/firmware.md.

TGT_DIR := port/cortex-m
TGT_OUT := build/target
TGT_PREFIX ?= arm-none-eabi-
TGT_CC := $(TGT_PREFIX)gcc
TGT_AR := $(TGT_PREFIX)ar
TGT_PY ?= python3
QEMU_ARM ?= qemu-system-arm
TGT_TIMEOUT ?= 60

# Sources: the top Makefile's variables when present, otherwise the same wildcards.
TGT_LIB_SRCS = $(if $(LIB_SRCS),$(LIB_SRCS),$(sort $(wildcard lib/*.c)))
TGT_ALL_TESTS = $(if $(TEST_SRCS),$(TEST_SRCS),$(sort $(wildcard host_tests/test_*.c)))
TGT_UNITY = $(if $(UNITY_SRC),$(UNITY_SRC),host_tests/unity/unity.c)
TGT_UNITY_DIR = $(dir $(TGT_UNITY))

# Tests left out on a target because their data does not fit its memory (explicit lists).
# Test programs get 4 MiB SSRAM (.data, heap, stack) plus 16 MiB PSRAM (their .bss).
# (None at present: test_tfg's buffers are 7.5 MB double / 3.8 MB float.)
TGT_EXCLUDE_m4f :=
TGT_EXCLUDE_m7 :=

TGT_TEST_NAMES = $(patsubst host_tests/%.c,%,$(TGT_ALL_TESTS))
TGT_TESTS_m4f = $(filter-out $(TGT_EXCLUDE_m4f),$(TGT_TEST_NAMES))
TGT_TESTS_m7 = $(filter-out $(TGT_EXCLUDE_m7),$(TGT_TEST_NAMES))

TGT_CPU_m4f := -mthumb -mcpu=cortex-m4 -mfpu=fpv4-sp-d16 -mfloat-abi=hard
TGT_CPU_m7 := -mthumb -mcpu=cortex-m7 -mfpu=fpv5-d16 -mfloat-abi=hard
TGT_REAL_m4f := -DGK_REAL_FLOAT -Wdouble-promotion
TGT_REAL_m7 :=
TGT_MACHINE_m4f := mps2-an386
TGT_MACHINE_m7 := mps2-an500
TGT_LD_m4f := mps2_an386.ld
TGT_LD_m7 := mps2_an500.ld
TGT_HOST_m4f := build/float/tests
TGT_HOST_m7 := build/tests
TGT_NAMES := m4f m7

# Library flags: the project's warning set (the top Makefile's WARN when defined) at -Os, with
# per-function sections, stack usage (.su) and call-graph (.ci) output.
TGT_WARN = $(if $(WARN),$(WARN),-std=c99 -Wall -Wextra -Wpedantic -Wconversion -Wshadow -Wvla \
           -Wmissing-prototypes -Wstrict-prototypes -Werror)
TGT_LIB_FLAGS = $(TGT_WARN) -Iinclude -Ilib -Os -g -ffunction-sections -fdata-sections \
                -fstack-usage -fcallgraph-info=su -MMD -MP
TGT_TEST_FLAGS = -std=c99 -Wall -Wextra -Werror -D_POSIX_C_SOURCE=200809L -Iinclude -Ilib \
                 -I$(TGT_UNITY_DIR) -Iport/cli -I$(TGT_DIR) -O2 -g -ffunction-sections -fdata-sections
TGT_LINK = --specs=rdimon.specs -nostartfiles -L$(TGT_DIR) -Wl,--gc-sections
QEMU_FLAGS = -nographic -monitor none -serial none -semihosting-config enable=on,target=native

.PHONY: target-test target-build target-check size stack target-bench target-bench-trace \
        target-parity target-clean tgt-host-tests

define TGT_RULES
TGT_$(1)_OBJS = $$(patsubst lib/%.c,$(TGT_OUT)/$(1)/lib/%.o,$$(TGT_LIB_SRCS))
TGT_$(1)_LIB := $(TGT_OUT)/$(1)/libgyrokit.a
TGT_$(1)_ELFS = $$(patsubst %,$(TGT_OUT)/$(1)/tests/%.elf,$$(TGT_TESTS_$(1)))
TGT_$(1)_RT := $(TGT_OUT)/$(1)/rt/startup.o $(TGT_OUT)/$(1)/rt/semihost.o

$(TGT_OUT)/$(1)/lib/%.o: lib/%.c
	@mkdir -p $$(@D)
	$(TGT_CC) $(TGT_CPU_$(1)) $(TGT_REAL_$(1)) $$(TGT_LIB_FLAGS) -c $$< -o $$@

$$(TGT_$(1)_LIB): $$(TGT_$(1)_OBJS)
	@rm -f $$@
	$(TGT_AR) rcs $$@ $$^

$(TGT_OUT)/$(1)/rt/%.o: $(TGT_DIR)/%.c $(TGT_DIR)/semihost.h
	@mkdir -p $$(@D)
	$(TGT_CC) $(TGT_CPU_$(1)) -std=c99 -Wall -Wextra -Werror -Os -g -ffunction-sections -c $$< -o $$@

$(TGT_OUT)/$(1)/obj/unity.o: $$(TGT_UNITY)
	@mkdir -p $$(@D)
	$(TGT_CC) $(TGT_CPU_$(1)) $(filter -DGK_REAL_FLOAT,$(TGT_REAL_$(1))) \
	  $$(filter-out -Werror,$$(TGT_TEST_FLAGS)) -c $$< -o $$@

$(TGT_OUT)/$(1)/obj/%.o: host_tests/%.c
	@mkdir -p $$(@D)
	$(TGT_CC) $(TGT_CPU_$(1)) $(filter -DGK_REAL_FLOAT,$(TGT_REAL_$(1))) $$(TGT_TEST_FLAGS) \
	  -MMD -MP -c $$< -o $$@

$(TGT_OUT)/$(1)/obj/selftest_%.o: $(TGT_DIR)/selftest.c
	@mkdir -p $$(@D)
	$(TGT_CC) $(TGT_CPU_$(1)) $(filter -DGK_REAL_FLOAT,$(TGT_REAL_$(1))) $$(TGT_TEST_FLAGS) \
	  -DGK_SELFTEST_$$* -c $$< -o $$@

$(TGT_OUT)/$(1)/tests/%.elf: $(TGT_OUT)/$(1)/obj/%.o $(TGT_OUT)/$(1)/obj/unity.o \
                             $$(TGT_$(1)_RT) $$(TGT_$(1)_LIB) $(TGT_DIR)/$(TGT_LD_$(1)) \
                             $(TGT_DIR)/sections.ld
	@mkdir -p $$(@D)
	$(TGT_CC) $(TGT_CPU_$(1)) $(TGT_LINK) -T$(TGT_LD_$(1)) -Wl,-Map=$$(@:.elf=.map) -o $$@ \
	  $$< $(TGT_OUT)/$(1)/obj/unity.o $$(TGT_$(1)_RT) $$(TGT_$(1)_LIB) -lm

# Probe image for size/stack: every global library function kept alive, libm linked in.
$(TGT_OUT)/$(1)/probe.elf: $$(TGT_$(1)_LIB) $(TGT_DIR)/probe_main.c
	@mkdir -p $$(@D)
	$(TGT_CC) $(TGT_CPU_$(1)) -std=c99 -Os -c $(TGT_DIR)/probe_main.c -o $(TGT_OUT)/$(1)/probe_main.o
	$(TGT_CC) $(TGT_CPU_$(1)) $(TGT_LINK) -T$(TGT_LD_$(1)) -Wl,-Map=$(TGT_OUT)/$(1)/probe.map \
	  $$$$($(TGT_PREFIX)nm -g --defined-only $$(TGT_$(1)_OBJS) | awk '$$$$2=="T"{printf "-Wl,-u,%s ", $$$$3}') \
	  -o $$@ $(TGT_OUT)/$(1)/probe_main.o $$(TGT_$(1)_LIB) -lm

# Benchmark image (instruction counts).
$(TGT_OUT)/$(1)/bench.elf: $(TGT_DIR)/bench_main.c $$(TGT_$(1)_RT) $$(TGT_$(1)_LIB) \
                           $(TGT_DIR)/$(TGT_LD_$(1)) $(TGT_DIR)/sections.ld $$(wildcard include/gyrokit/*.h)
	@mkdir -p $$(@D)
	$(TGT_CC) $(TGT_CPU_$(1)) $(filter -DGK_REAL_FLOAT,$(TGT_REAL_$(1))) $$(TGT_TEST_FLAGS) -O2 \
	  $(TGT_LINK) -T$(TGT_LD_$(1)) -Wl,-Map=$(TGT_OUT)/$(1)/bench.map -o $$@ \
	  $(TGT_DIR)/bench_main.c $$(TGT_$(1)_RT) $$(TGT_$(1)_LIB) -lm
endef
$(foreach t,$(TGT_NAMES),$(eval $(call TGT_RULES,$(t))))

TGT_SELFTESTS = $(foreach t,$(TGT_NAMES),$(TGT_OUT)/$(t)/tests/selftest_PASS.elf \
                  $(TGT_OUT)/$(t)/tests/selftest_FAIL.elf $(TGT_OUT)/$(t)/tests/selftest_FAULT.elf \
                  $(TGT_OUT)/$(t)/tests/selftest_HANG.elf)

target-build: $(TGT_m4f_ELFS) $(TGT_m7_ELFS) $(TGT_SELFTESTS)

# Host builds of the same tests, for the outcome comparison (float with M4F, double with M7).
tgt-host-tests:
	@$(MAKE) --no-print-directory tests GK_REAL=float
	@$(MAKE) --no-print-directory tests GK_REAL=double

target-test: target-build tgt-host-tests target-check
	@$(TGT_PY) $(TGT_DIR)/run_target_tests.py --qemu $(QEMU_ARM) --timeout $(TGT_TIMEOUT) \
	  --target "m4f:$(TGT_MACHINE_m4f):$(TGT_OUT)/m4f/tests:$(TGT_HOST_m4f):Cortex-M4F float" \
	  --tests "$(TGT_TESTS_m4f)" --excluded "$(TGT_EXCLUDE_m4f)" \
	  --target "m7:$(TGT_MACHINE_m7):$(TGT_OUT)/m7/tests:$(TGT_HOST_m7):Cortex-M7 double" \
	  --tests "$(TGT_TESTS_m7)" --excluded "$(TGT_EXCLUDE_m7)"

# The checker must be able to fail: run it on a deliberately bad object first (check_bad.c)
# and require a failure naming every planted violation.
$(TGT_OUT)/bad/lib/check_bad.o: $(TGT_DIR)/check_bad.c
	@mkdir -p $(@D)
	$(TGT_CC) $(TGT_CPU_m4f) -std=c99 -Os -ffunction-sections -fdata-sections -fstack-usage \
	  -fcallgraph-info=su -c $< -o $@

$(TGT_OUT)/bad/probe.elf: $(TGT_OUT)/bad/lib/check_bad.o $(TGT_DIR)/probe_main.c
	$(TGT_CC) $(TGT_CPU_m4f) -std=c99 -Os -c $(TGT_DIR)/probe_main.c -o $(TGT_OUT)/bad/probe_main.o
	$(TGT_CC) $(TGT_CPU_m4f) $(TGT_LINK) -T$(TGT_LD_m4f) -Wl,-Map=$(TGT_OUT)/bad/probe.map \
	  -Wl,-u,bad_heap -Wl,-u,bad_vla -Wl,-u,bad_fact -Wl,-u,bad_even -o $@ \
	  $(TGT_OUT)/bad/probe_main.o $(TGT_OUT)/bad/lib/check_bad.o -lm

target-check: $(TGT_m4f_LIB) $(TGT_m7_LIB) $(TGT_OUT)/m4f/probe.elf $(TGT_OUT)/m7/probe.elf \
              $(TGT_OUT)/bad/probe.elf
	@out=$$($(TGT_PY) $(TGT_DIR)/fw_report.py check --prefix $(TGT_PREFIX) \
	        --target bad:$(TGT_OUT)/bad); st=$$?; \
	 for w in malloc printf exit .bss .data "dynamic stack" "recursion in lib/: bad_fact" \
	          "recursion in lib/: bad_even -> bad_odd"; do \
	   case "$$out" in *"$$w"*) ;; *) echo "target-check: checker missed '$$w' in check_bad.c"; \
	     echo "$$out"; exit 1;; esac; done; \
	 [ $$st -ne 0 ] || { echo "target-check: checker passed check_bad.c"; exit 1; }; \
	 echo "check self-test: check_bad.c rejected (heap, stdio, exit, .data, .bss, VLA, recursion)"
	@$(TGT_PY) $(TGT_DIR)/fw_report.py check --prefix $(TGT_PREFIX) \
	  --target m4f:$(TGT_OUT)/m4f --target m7:$(TGT_OUT)/m7

size: $(TGT_m4f_LIB) $(TGT_m7_LIB) $(TGT_OUT)/m4f/probe.elf $(TGT_OUT)/m7/probe.elf
	@$(TGT_PY) $(TGT_DIR)/fw_report.py size --prefix $(TGT_PREFIX) \
	  --target m4f:$(TGT_OUT)/m4f --target m7:$(TGT_OUT)/m7 \
	  --cpu-m4f "$(TGT_CPU_m4f) -DGK_REAL_FLOAT" --cpu-m7 "$(TGT_CPU_m7)" \
	  --flash-limit 24576 --struct-limit 256

stack: $(TGT_m4f_LIB) $(TGT_m7_LIB) $(TGT_OUT)/m4f/probe.elf $(TGT_OUT)/m7/probe.elf
	@$(TGT_PY) $(TGT_DIR)/fw_report.py stack --prefix $(TGT_PREFIX) \
	  --target m4f:$(TGT_OUT)/m4f --target m7:$(TGT_OUT)/m7 --stack-limit 512 \
	  --unreachable __kernel_rem_pio2f,__kernel_rem_pio2 \
	  --bounded-files lib/tfg_demod.c,lib/tfg_cap.c

target-bench: $(TGT_OUT)/m4f/bench.elf $(TGT_OUT)/m7/bench.elf $(TGT_OUT)/m4f/trace.elf
	@for t in m4f:$(TGT_MACHINE_m4f) m7:$(TGT_MACHINE_m7); do \
	  n=$${t%%:*}; m=$${t#*:}; echo "== instruction counts: $$n on $$m (qemu -icount shift=0)"; \
	  timeout $(TGT_TIMEOUT) $(QEMU_ARM) -M $$m -icount shift=0 $(QEMU_FLAGS) \
	    -kernel $(TGT_OUT)/$$n/bench.elf || { echo "target-bench: $$n failed (status $$?)"; exit 1; }; \
	done
	@$(MAKE) --no-print-directory target-bench-trace

# Independent check of the counts: one gk_frame_pack call, single-stepped and logged.
$(TGT_OUT)/m4f/trace.elf: $(TGT_DIR)/trace_main.c $(TGT_m4f_RT) $(TGT_m4f_LIB)
	@mkdir -p $(@D)
	$(TGT_CC) $(TGT_CPU_m4f) -DGK_REAL_FLOAT $(TGT_TEST_FLAGS) $(TGT_LINK) -T$(TGT_LD_m4f) -o $@ \
	  $< $(TGT_m4f_RT) $(TGT_m4f_LIB) -lm

target-bench-trace: $(TGT_OUT)/m4f/trace.elf
	@echo "== cross-check (m4f): gk_frame_pack counted by single-stepping (qemu -singlestep -d exec)"
	@rm -f $(TGT_OUT)/m4f/trace.log
	@timeout $(TGT_TIMEOUT) $(QEMU_ARM) -M $(TGT_MACHINE_m4f) -singlestep -d exec,nochain \
	  -D $(TGT_OUT)/m4f/trace.log $(QEMU_FLAGS) -kernel $<
	@$(TGT_PY) $(TGT_DIR)/trace_count.py $< $(TGT_OUT)/m4f/trace.log $(TGT_PREFIX)nm

# Float parity: the same calls on host and target, results compared bit for bit.
$(TGT_OUT)/m4f/parity.elf: $(TGT_DIR)/parity_main.c $(TGT_m4f_RT) $(TGT_m4f_LIB)
	@mkdir -p $(@D)
	$(TGT_CC) $(TGT_CPU_m4f) -DGK_REAL_FLOAT $(TGT_TEST_FLAGS) $(TGT_LINK) -T$(TGT_LD_m4f) -o $@ \
	  $< $(TGT_m4f_RT) $(TGT_m4f_LIB) -lm
$(TGT_OUT)/m7/parity.elf: $(TGT_DIR)/parity_main.c $(TGT_m7_RT) $(TGT_m7_LIB)
	@mkdir -p $(@D)
	$(TGT_CC) $(TGT_CPU_m7) $(TGT_TEST_FLAGS) $(TGT_LINK) -T$(TGT_LD_m7) -o $@ \
	  $< $(TGT_m7_RT) $(TGT_m7_LIB) -lm

target-parity: $(TGT_OUT)/m4f/parity.elf $(TGT_OUT)/m7/parity.elf
	@$(MAKE) --no-print-directory lib GK_REAL=float
	@$(MAKE) --no-print-directory lib GK_REAL=double
	@mkdir -p $(TGT_OUT)/host
	gcc -std=c99 -O2 -DGK_REAL_FLOAT -Iinclude -Ilib -o $(TGT_OUT)/host/parity_float \
	  $(TGT_DIR)/parity_main.c build/float/lib/libgyrokit.a -lm
	gcc -std=c99 -O2 -Iinclude -Ilib -o $(TGT_OUT)/host/parity_double \
	  $(TGT_DIR)/parity_main.c build/lib/libgyrokit.a -lm
	@$(TGT_OUT)/host/parity_float > $(TGT_OUT)/host/parity_float.txt
	@$(TGT_OUT)/host/parity_double > $(TGT_OUT)/host/parity_double.txt
	@timeout $(TGT_TIMEOUT) $(QEMU_ARM) -M $(TGT_MACHINE_m4f) $(QEMU_FLAGS) \
	  -kernel $(TGT_OUT)/m4f/parity.elf > $(TGT_OUT)/m4f/parity.txt
	@timeout $(TGT_TIMEOUT) $(QEMU_ARM) -M $(TGT_MACHINE_m7) $(QEMU_FLAGS) \
	  -kernel $(TGT_OUT)/m7/parity.elf > $(TGT_OUT)/m7/parity.txt
	@st=0; $(TGT_PY) $(TGT_DIR)/parity_compare.py $(TGT_OUT)/host/parity_float.txt \
	  $(TGT_OUT)/m4f/parity.txt "m4f float" || st=1; \
	$(TGT_PY) $(TGT_DIR)/parity_compare.py $(TGT_OUT)/host/parity_double.txt \
	  $(TGT_OUT)/m7/parity.txt "m7 double" || st=1; exit $$st

target-clean:
	rm -rf $(TGT_OUT)

-include $(wildcard $(TGT_OUT)/*/lib/*.d) $(wildcard $(TGT_OUT)/*/obj/*.d)
# Keep the test objects (otherwise removed as intermediates of the .elf rules).
.SECONDARY: $(foreach t,$(TGT_NAMES),$(patsubst %,$(TGT_OUT)/$(t)/obj/%.o,$(TGT_TEST_NAMES) \
              selftest_PASS selftest_FAIL selftest_FAULT selftest_HANG))
