# port/cortex-m/target.mk - Cortex-M cross builds and firmware fitness: the Unity suite on
# emulated Cortex-M, size and stack reports, instruction counts and their budgets. Included by
# the top-level Makefile (uses its WARN, INC, FLOAT_FLAGS, TEST_NAMES, UNITY_DIR and the host
# variants dbl/flt). One library per board, built once into build/cortex-m4f/ (float) and
# build/cortex-m7/ (double), used by every target below.
#
#   make target         both libraries, the forbidden-symbol check on them, object sizes
#   make target-test    C unit tests on qemu-system-arm -icount: Cortex-M4F float (mps2-an386)
#                       and Cortex-M7 double (mps2-an500), each test case bounded by its
#                       instruction budget (test_budgets.txt); results compared with the host
#                       builds; plus the mechanical library checks (target-check)
#   make size           text/data/bss per module, linked flash incl. libm, sizeof of instance structs
#   make stack          -fstack-usage per function, worst-case stack of each public function
#   make target-bench   instructions per call of the hot paths (qemu -icount shift=0), checked
#                       against budgets.txt (hot-path instructions, M4F library flash)
#   make target-check   no heap/stdio/exit symbols, no .data/.bss, no VLA/alloca, no recursion
#   make target-app     the reference firmware application (port/cortex-m/app_tfg) on mps2-an386:
#                       int16 sense record -> DMA halves -> demodulator -> CAN frames -> candump log
#
# See tools/docs/firmware.md.

TGT_DIR := port/cortex-m
TGT_PREFIX ?= arm-none-eabi-
TGT_CC := $(TGT_PREFIX)gcc
TGT_AR := $(TGT_PREFIX)ar
TGT_NM := $(TGT_PREFIX)nm
TGT_SIZE := $(TGT_PREFIX)size
TGT_PY ?= $(PYTHON)
QEMU_ARM ?= qemu-system-arm
# Wall-clock limit of one emulator run. It is only the backstop for a guest that cannot stop
# itself: the test images stop on their instruction budgets (watchdog.c, test_budgets.txt) and
# the bench images are deterministic under -icount, so this never has to fit a loaded machine.
TGT_TIMEOUT ?= 600
TGT_BUDGETS := $(TGT_DIR)/budgets.txt
TGT_TEST_BUDGETS := $(TGT_DIR)/test_budgets.txt

TGT_UNITY_DIR := $(UNITY_DIR)

# Tests left out on a target because their data does not fit its memory (explicit lists).
# Test programs get 4 MiB SSRAM (.data, heap, stack) plus 16 MiB PSRAM (their .bss).
# (None at present: test_tfg's buffers are 7.5 MB double / 3.8 MB float.)
TGT_EXCLUDE_m4f :=
TGT_EXCLUDE_m7 :=

TGT_TESTS_m4f = $(filter-out $(TGT_EXCLUDE_m4f),$(TEST_NAMES))
TGT_TESTS_m7 = $(filter-out $(TGT_EXCLUDE_m7),$(TEST_NAMES))

# The two boards: output directory (the one place of each cross build), CPU, real type, QEMU
# machine, linker script, and the host build of the same real type (outcome comparison).
TGT_OUT_m4f := build/cortex-m4f
TGT_OUT_m7 := build/cortex-m7
TGT_CPU_m4f := -mthumb -mcpu=cortex-m4 -mfpu=fpv4-sp-d16 -mfloat-abi=hard
TGT_CPU_m7 := -mthumb -mcpu=cortex-m7 -mfpu=fpv5-d16 -mfloat-abi=hard
# -fno-math-errno (M4F float build): sqrtf becomes the FPU's VSQRT instead of a call that may set
# errno (the library never reads errno; sqrt is correctly rounded either way, so results are
# unchanged): -500 B of library flash. Not on the M7 double build: there it moves the CVG Taylor
# path's frames 8 B over the 512 B stack limit (gk_cvg_step 512 -> 520 B).
TGT_REAL_m4f := $(FLOAT_FLAGS) -fno-math-errno
TGT_REAL_m7 :=
TGT_MACHINE_m4f := mps2-an386
TGT_MACHINE_m7 := mps2-an500
TGT_LD_m4f := mps2_an386.ld
TGT_LD_m7 := mps2_an500.ld
TGT_HOST_m4f := flt
TGT_HOST_m7 := dbl
TGT_LABEL_m4f := Cortex-M4F float
TGT_LABEL_m7 := Cortex-M7 double
TGT_NAMES := m4f m7
TGT_BAD := build/cortex-m-bad

# Library flags (the only set, used by every cross target): the project's warning set at -Os
# with debug information, per-function sections, stack usage (.su) and call graph (.ci).
TGT_LIB_FLAGS = $(WARN) $(INC) -Os -g -ffunction-sections -fdata-sections \
                -fstack-usage -fcallgraph-info=su -MMD -MP
TGT_TEST_FLAGS = -std=c99 -Wall -Wextra -Werror -D_POSIX_C_SOURCE=200809L $(INC) \
                 -I$(TGT_UNITY_DIR) -Iport/cli -I$(TGT_DIR) $(UNITY_DEFS) -O2 -g \
                 -ffunction-sections -fdata-sections
TGT_LINK = --specs=rdimon.specs -nostartfiles -L$(TGT_DIR) -Wl,--gc-sections
# Unity test images: RUN_TEST goes through the watchdog (per-test instruction budgets).
TGT_TEST_LINK = $(TGT_LINK) -Wl,--wrap=UnityDefaultTestRun
QEMU_FLAGS = -nographic -monitor none -serial none -semihosting-config enable=on,target=native
TGT_RUN = $(TGT_PY) $(TGT_DIR)/run_target_tests.py --qemu $(QEMU_ARM) --timeout $(TGT_TIMEOUT)
TGT_SELFTEST_KINDS := PASS FAIL FAULT HANG STUCK

.PHONY: target target-test target-build target-check size stack target-bench target-bench-trace \
        target-parity target-clean target-app

define TGT_RULES
TGT_$(1)_OBJS = $$(patsubst lib/%.c,$(TGT_OUT_$(1))/lib/%.o,$$(LIB_SRCS))
TGT_$(1)_LIB := $(TGT_OUT_$(1))/libgyrokit.a
TGT_$(1)_ELFS = $$(patsubst %,$(TGT_OUT_$(1))/tests/%.elf,$$(TGT_TESTS_$(1)))
TGT_$(1)_RT := $(TGT_OUT_$(1))/rt/startup.o $(TGT_OUT_$(1))/rt/semihost.o
TGT_$(1)_SELFTESTS := $$(patsubst %,$(TGT_OUT_$(1))/tests/selftest_%.elf,$(TGT_SELFTEST_KINDS))
TGT_$(1)_TESTC = $(TGT_CC) $(TGT_CPU_$(1)) $(filter -DGK_REAL_FLOAT,$(TGT_REAL_$(1))) $$(TGT_TEST_FLAGS)

$(TGT_OUT_$(1))/lib/%.o: lib/%.c
	@mkdir -p $$(@D)
	$(TGT_CC) $(TGT_CPU_$(1)) $(TGT_REAL_$(1)) $$(TGT_LIB_FLAGS) -c $$< -o $$@

$$(TGT_$(1)_LIB): $$(TGT_$(1)_OBJS)
	@rm -f $$@
	$(TGT_AR) rcs $$@ $$^

$(TGT_OUT_$(1))/rt/%.o: $(TGT_DIR)/%.c $(TGT_DIR)/semihost.h $(TGT_DIR)/watchdog.h
	@mkdir -p $$(@D)
	$(TGT_CC) $(TGT_CPU_$(1)) -std=c99 -Wall -Wextra -Werror -Os -g -ffunction-sections -c $$< -o $$@

$(TGT_OUT_$(1))/obj/unity.o: $$(UNITY_SRC)
	@mkdir -p $$(@D)
	$$(filter-out -Werror,$$(TGT_$(1)_TESTC)) -c $$< -o $$@

# GK_TARGET_WATCHDOG: a test may include "watchdog.h" (exact instruction counts, its own
# budget) when built for a target; the host build of the same file has no such define.
$(TGT_OUT_$(1))/obj/%.o: host_tests/%.c
	@mkdir -p $$(@D)
	$$(TGT_$(1)_TESTC) -DGK_TARGET_WATCHDOG -MMD -MP -c $$< -o $$@

$(TGT_OUT_$(1))/obj/selftest_%.o: $(TGT_DIR)/selftest.c
	@mkdir -p $$(@D)
	$$(TGT_$(1)_TESTC) -DGK_SELFTEST_$$* -c $$< -o $$@

$(TGT_OUT_$(1))/tests/%.elf: $(TGT_OUT_$(1))/obj/%.o $(TGT_OUT_$(1))/obj/unity.o \
                             $$(TGT_$(1)_RT) $(TGT_OUT_$(1))/rt/watchdog.o $$(TGT_$(1)_LIB) \
                             $(TGT_DIR)/$(TGT_LD_$(1)) $(TGT_DIR)/sections.ld
	@mkdir -p $$(@D)
	$(TGT_CC) $(TGT_CPU_$(1)) $$(TGT_TEST_LINK) -T$(TGT_LD_$(1)) -Wl,-Map=$$(@:.elf=.map) -o $$@ \
	  $$< $(TGT_OUT_$(1))/obj/unity.o $$(TGT_$(1)_RT) $(TGT_OUT_$(1))/rt/watchdog.o \
	  $$(TGT_$(1)_LIB) -lm

# Probe image for size/stack: every global library function kept alive, libm linked in.
$(TGT_OUT_$(1))/probe.elf: $$(TGT_$(1)_LIB) $(TGT_DIR)/probe_main.c
	@mkdir -p $$(@D)
	$(TGT_CC) $(TGT_CPU_$(1)) -std=c99 -Os -c $(TGT_DIR)/probe_main.c -o $(TGT_OUT_$(1))/probe_main.o
	$(TGT_CC) $(TGT_CPU_$(1)) $(TGT_LINK) -T$(TGT_LD_$(1)) -Wl,-Map=$(TGT_OUT_$(1))/probe.map \
	  $$$$($(TGT_NM) -g --defined-only $$(TGT_$(1)_OBJS) | awk '$$$$2=="T"{printf "-Wl,-u,%s ", $$$$3}') \
	  -o $$@ $(TGT_OUT_$(1))/probe_main.o $$(TGT_$(1)_LIB) -lm

# Benchmark image (instruction counts).
$(TGT_OUT_$(1))/bench.elf: $(TGT_DIR)/bench_main.c $$(TGT_$(1)_RT) $$(TGT_$(1)_LIB) \
                           $(TGT_DIR)/$(TGT_LD_$(1)) $(TGT_DIR)/sections.ld $$(HEADERS)
	@mkdir -p $$(@D)
	$$(TGT_$(1)_TESTC) $(TGT_LINK) -T$(TGT_LD_$(1)) -Wl,-Map=$(TGT_OUT_$(1))/bench.map -o $$@ \
	  $(TGT_DIR)/bench_main.c $$(TGT_$(1)_RT) $$(TGT_$(1)_LIB) -lm

# Float/double parity image: the same calls on host and target, compared bit for bit.
$(TGT_OUT_$(1))/parity.elf: $(TGT_DIR)/parity_main.c $$(TGT_$(1)_RT) $$(TGT_$(1)_LIB)
	@mkdir -p $$(@D)
	$$(TGT_$(1)_TESTC) $(TGT_LINK) -T$(TGT_LD_$(1)) -o $$@ $$< $$(TGT_$(1)_RT) $$(TGT_$(1)_LIB) -lm

$(TGT_OUT_$(1))/bench.txt: $(TGT_OUT_$(1))/bench.elf
	@echo "== instruction counts: $(1) on $(TGT_MACHINE_$(1)) (qemu -icount shift=0)"
	@timeout $(TGT_TIMEOUT) $(QEMU_ARM) -M $(TGT_MACHINE_$(1)) -icount shift=0 $(QEMU_FLAGS) \
	  -kernel $$< > $$@.tmp; st=$$$$?; cat $$@.tmp; \
	  [ $$$$st -eq 0 ] || { echo "target-bench: $(1) failed (status $$$$st)"; exit 1; }; mv $$@.tmp $$@

-include $$(wildcard $(TGT_OUT_$(1))/lib/*.d $(TGT_OUT_$(1))/obj/*.d)
endef
$(foreach t,$(TGT_NAMES),$(eval $(call TGT_RULES,$(t))))

# ---- make target: the two libraries ----
target: $(TGT_m4f_LIB) $(TGT_m7_LIB)
	sh host_tests/symcheck.sh $(TGT_NM) $(TGT_m4f_OBJS)
	sh host_tests/symcheck.sh $(TGT_NM) $(TGT_m7_OBJS)
	@echo "== Cortex-M4F (float, -Os) object sizes"; $(TGT_SIZE) -t $(TGT_m4f_OBJS)
	@echo "== Cortex-M7 (double, -Os) object sizes"; $(TGT_SIZE) -t $(TGT_m7_OBJS)

target-build: $(foreach t,$(TGT_NAMES),$(TGT_$(t)_ELFS) $(TGT_$(t)_SELFTESTS))

# Host builds of the same tests (float with M4F, double with M7) are prerequisites, so the
# comparison never runs a stale host binary.
target-test: target-build tests-flt tests-dbl target-check
	@$(TGT_RUN) --budgets $(TGT_TEST_BUDGETS) \
	  $(foreach t,$(TGT_NAMES),--target "$(t):$(TGT_MACHINE_$(t)):$(TGT_OUT_$(t))/tests:$($(TGT_HOST_$(t))_DIR)/tests:$(TGT_LABEL_$(t))" \
	  --tests "$(TGT_TESTS_$(t))" --excluded "$(TGT_EXCLUDE_$(t))")

# The checker must be able to fail: run it on a deliberately bad object first (check_bad.c)
# and require a failure naming every planted violation.
$(TGT_BAD)/lib/check_bad.o: $(TGT_DIR)/check_bad.c
	@mkdir -p $(@D)
	$(TGT_CC) $(TGT_CPU_m4f) -std=c99 -Os -ffunction-sections -fdata-sections -fstack-usage \
	  -fcallgraph-info=su -c $< -o $@

$(TGT_BAD)/probe.elf: $(TGT_BAD)/lib/check_bad.o $(TGT_DIR)/probe_main.c
	$(TGT_CC) $(TGT_CPU_m4f) -std=c99 -Os -c $(TGT_DIR)/probe_main.c -o $(TGT_BAD)/probe_main.o
	$(TGT_CC) $(TGT_CPU_m4f) $(TGT_LINK) -T$(TGT_LD_m4f) -Wl,-Map=$(TGT_BAD)/probe.map \
	  -Wl,-u,bad_heap -Wl,-u,bad_vla -Wl,-u,bad_fact -Wl,-u,bad_even -o $@ \
	  $(TGT_BAD)/probe_main.o $(TGT_BAD)/lib/check_bad.o -lm

FW_REPORT = $(TGT_PY) $(TGT_DIR)/fw_report.py --prefix $(TGT_PREFIX) \
            --forbidden host_tests/forbidden_symbols.txt --budgets $(TGT_BUDGETS)
FW_TARGETS = $(foreach t,$(TGT_NAMES),--target $(t):$(TGT_OUT_$(t)))
FW_PROBES = $(foreach t,$(TGT_NAMES),$(TGT_$(t)_LIB) $(TGT_OUT_$(t))/probe.elf)

target-check: $(FW_PROBES) $(TGT_BAD)/probe.elf
	@out=$$($(FW_REPORT) check --target bad:$(TGT_BAD)); st=$$?; \
	 for w in malloc printf exit .bss .data "dynamic stack" "recursion in lib/: bad_fact" \
	          "recursion in lib/: bad_even -> bad_odd"; do \
	   case "$$out" in *"$$w"*) ;; *) echo "target-check: checker missed '$$w' in check_bad.c"; \
	     echo "$$out"; exit 1;; esac; done; \
	 [ $$st -ne 0 ] || { echo "target-check: checker passed check_bad.c"; exit 1; }; \
	 echo "check self-test: check_bad.c rejected (heap, stdio, exit, .data, .bss, VLA, recursion)"
	@$(FW_REPORT) check $(FW_TARGETS)

size: $(FW_PROBES)
	@$(FW_REPORT) size $(FW_TARGETS) \
	  --cpu-m4f "$(TGT_CPU_m4f) -DGK_REAL_FLOAT" --cpu-m7 "$(TGT_CPU_m7)" --struct-limit 256

stack: $(FW_PROBES)
	@$(FW_REPORT) stack $(FW_TARGETS) --stack-limit 512 --gate-boards m4f,m7 \
	  --unreachable __kernel_rem_pio2f,__kernel_rem_pio2 \
	  --bounded-files lib/tfg_demod.c,lib/tfg_cap.c,lib/fm_track.c

# Instruction counts of the hot paths on both boards, then the budgets (budgets.txt): every
# budgeted hot path must be measured and within its budget, the M4F library within its flash.
target-bench: $(foreach t,$(TGT_NAMES),$(TGT_OUT_$(t))/bench.txt) $(TGT_m4f_LIB) target-bench-trace
	@$(FW_REPORT) budgets $(foreach t,$(TGT_NAMES),--target $(t):$(TGT_OUT_$(t)) \
	  --bench $(t):$(TGT_OUT_$(t))/bench.txt)

# Independent check of the counts: one gk_frame_pack call, single-stepped and logged.
$(TGT_OUT_m4f)/trace.elf: $(TGT_DIR)/trace_main.c $(TGT_m4f_RT) $(TGT_m4f_LIB)
	@mkdir -p $(@D)
	$(TGT_m4f_TESTC) $(TGT_LINK) -T$(TGT_LD_m4f) -o $@ $< $(TGT_m4f_RT) $(TGT_m4f_LIB) -lm

target-bench-trace: $(TGT_OUT_m4f)/trace.elf
	@echo "== cross-check (m4f): gk_frame_pack counted by single-stepping (qemu -singlestep -d exec)"
	@rm -f $(TGT_OUT_m4f)/trace.log
	@timeout $(TGT_TIMEOUT) $(QEMU_ARM) -M $(TGT_MACHINE_m4f) -singlestep -d exec,nochain \
	  -D $(TGT_OUT_m4f)/trace.log $(QEMU_FLAGS) -kernel $<
	@$(TGT_PY) $(TGT_DIR)/trace_count.py $< $(TGT_OUT_m4f)/trace.log $(TGT_NM)

# Float parity: the same calls on host and target, results compared bit for bit.
TGT_PARITY_HOST := build/parity-host
$(TGT_PARITY_HOST)/parity_%: $(TGT_DIR)/parity_main.c
	@mkdir -p $(@D)
	gcc -std=c99 -O2 $(if $(filter float,$*),-DGK_REAL_FLOAT) $(INC) -o $@ $< \
	  $($(if $(filter float,$*),flt,dbl)_A) -lm
$(TGT_PARITY_HOST)/parity_float: $(flt_A)
$(TGT_PARITY_HOST)/parity_double: $(dbl_A)

target-parity: $(TGT_OUT_m4f)/parity.elf $(TGT_OUT_m7)/parity.elf \
               $(TGT_PARITY_HOST)/parity_float $(TGT_PARITY_HOST)/parity_double
	@$(TGT_PARITY_HOST)/parity_float > $(TGT_PARITY_HOST)/parity_float.txt
	@$(TGT_PARITY_HOST)/parity_double > $(TGT_PARITY_HOST)/parity_double.txt
	@timeout $(TGT_TIMEOUT) $(QEMU_ARM) -M $(TGT_MACHINE_m4f) $(QEMU_FLAGS) \
	  -kernel $(TGT_OUT_m4f)/parity.elf > $(TGT_OUT_m4f)/parity.txt
	@timeout $(TGT_TIMEOUT) $(QEMU_ARM) -M $(TGT_MACHINE_m7) $(QEMU_FLAGS) \
	  -kernel $(TGT_OUT_m7)/parity.elf > $(TGT_OUT_m7)/parity.txt
	@st=0; $(TGT_PY) $(TGT_DIR)/parity_compare.py $(TGT_PARITY_HOST)/parity_float.txt \
	  $(TGT_OUT_m4f)/parity.txt "m4f float" || st=1; \
	$(TGT_PY) $(TGT_DIR)/parity_compare.py $(TGT_PARITY_HOST)/parity_double.txt \
	  $(TGT_OUT_m7)/parity.txt "m7 double" || st=1; exit $$st

target-clean:
	rm -rf $(foreach t,$(TGT_NAMES),$(TGT_OUT_$(t))) $(TGT_BAD) $(TGT_PARITY_HOST)

# Keep the test objects (otherwise removed as intermediates of the .elf rules).
.SECONDARY: $(foreach t,$(TGT_NAMES),$(patsubst %,$(TGT_OUT_$(t))/obj/%.o,$(TEST_NAMES) \
              $(addprefix selftest_,$(TGT_SELFTEST_KINDS))) $(TGT_OUT_$(t))/rt/watchdog.o)

# ---- make target-app: the reference firmware application (port/cortex-m/app_tfg) ----
# The record (gyrosim's TFG plant model, int16) is generated into the build tree; the image
# reads it and writes its candump -L log through semihosting (paths relative to the repo root).
APP_DIR := $(TGT_DIR)/app_tfg
APP_OUT := $(TGT_OUT_m4f)/app_tfg
$(APP_OUT)/record.h: $(APP_DIR)/gen_record.py $(VENV)/.stamp
	@mkdir -p $(@D)
	$(VPY) $(APP_DIR)/gen_record.py $(APP_OUT)

$(APP_OUT)/app_tfg.elf: $(APP_DIR)/app_main.c $(APP_OUT)/record.h $(TGT_m4f_RT) $(TGT_m4f_LIB) \
                        $(TGT_DIR)/$(TGT_LD_m4f) $(TGT_DIR)/sections.ld $(HEADERS)
	$(TGT_m4f_TESTC) -I$(APP_OUT) -DAPP_RECORD='"$(APP_OUT)/record.i16"' \
	  -DAPP_LOG='"$(APP_OUT)/candump.log"' $(TGT_LINK) -T$(TGT_LD_m4f) -o $@ $< $(TGT_m4f_RT) \
	  $(TGT_m4f_LIB) -lm

target-app: $(APP_OUT)/app_tfg.elf
	@echo "== reference firmware application: TFG sense channel on $(TGT_MACHINE_m4f) (qemu -icount shift=0)"
	@timeout $(TGT_TIMEOUT) $(QEMU_ARM) -M $(TGT_MACHINE_m4f) -icount shift=0 $(QEMU_FLAGS) \
	  -kernel $< > $(APP_OUT)/app.txt; st=$$?; cat $(APP_OUT)/app.txt; \
	  [ $$st -eq 0 ] || { echo "target-app: failed (status $$st)"; exit 1; }; \
	  echo "log: $(APP_OUT)/candump.log ($$(wc -l < $(APP_OUT)/candump.log) frames)"
