# fuzz.mk - libFuzzer targets (clang, ASan + UBSan). Included by the top Makefile.
#   make fuzz                 build every host_tests/fuzz/fuzz_*.c in both real types
#                             (build/fuzz/fuzz_<name> double, build/fuzz/fuzz_<name>_float built
#                             from the same source with -DGK_REAL_FLOAT) and run each binary for
#                             its fixed run count (FUZZ_RUNS_MAP, else FUZZ_RUNS) or FUZZ_SECONDS
#                             seconds, whichever comes first
#   make fuzz FUZZ_TOTAL_SECONDS=T   the same with the time cap shared: each of the N binaries
#                             gets T/N seconds at most (CI: the stage stays within T however
#                             many targets there are)
#   make fuzz-build           only build them
# Seed corpora: host_tests/fuzz/corpus/<name>/, shared by both real types (copied to
# build/fuzz/corpus/<name>/ and build/fuzz/corpus/<name>_float/ before a run, so the committed
# seeds stay unchanged). Crashes land in build/fuzz/artifacts/ and fail the run; each one found
# becomes a regression seed host_tests/fuzz/corpus/<name>/regress-*.
FUZZ_CC ?= clang
FUZZ_RUNS ?= 1000000
FUZZ_TOTAL_SECONDS ?=
FUZZ_SRCS := $(sort $(wildcard host_tests/fuzz/fuzz_*.c))
FUZZ_BINS_DBL := $(patsubst host_tests/fuzz/%.c,build/fuzz/%,$(FUZZ_SRCS))
FUZZ_BINS_FLT := $(patsubst host_tests/fuzz/%.c,build/fuzz/%_float,$(FUZZ_SRCS))
FUZZ_BINS := $(FUZZ_BINS_DBL) $(FUZZ_BINS_FLT)
ifneq ($(FUZZ_TOTAL_SECONDS),)
FUZZ_SECONDS := $(shell expr $(FUZZ_TOTAL_SECONDS) / $(words $(FUZZ_BINS)))
else
FUZZ_SECONDS ?= 60
endif
# Fixed seed and fixed run counts per binary (about 12 s each on a 2-core machine shared by
# six jobs, so the 16 binaries fit the CI cap of 480 s, 30 s each, with room), so that a CI run replays exactly a run that
# passed here: reproducible, not at the mercy of machine speed. A binary that reaches its time
# cap first is reported as "ok (time cap)". FUZZ_SEED=0 picks a random seed for exploratory
# runs. Keys: the binary name without fuzz_ (<name> double, <name>_float float).
FUZZ_SEED ?= 1
FUZZ_RUNS_MAP ?= cli_cvg=120000,cli_cvg_float=150000,cli_fm=80000,cli_fm_float=70000,\
  cli_tfg_demod=80000,cli_tfg_demod_float=60000,cli_util=300000,cli_util_float=300000,\
  cvg=100000,cvg_float=90000,fm=300000,fm_float=200000,frame=50000,frame_float=40000,\
  tfg=45000,tfg_float=25000
# The project's sanitizer set (SAN_FLAGS, top Makefile) plus libFuzzer. The library and CLI
# objects are compiled once per real type with coverage instrumentation (fuzzer-no-link).
FUZZ_SAN := -fsanitize=fuzzer $(SAN_FLAGS)
FUZZ_OBJ_SAN := -fsanitize=fuzzer-no-link $(SAN_FLAGS)
FUZZ_CFLAGS := -g -O1 -std=c99 -D_POSIX_C_SOURCE=200809L -Iinclude -Ilib -Iport/cli -MMD -MP
# port/linux/*.c is compiled into cmd_can_stream.c (#include), so it is not listed again.
FUZZ_CLI_SRCS := $(filter-out port/cli/main.c,$(CLI_SRCS))
FUZZ_OBJS_DBL := $(patsubst %.c,build/fuzz/obj/double/%.o,$(LIB_SRCS) $(FUZZ_CLI_SRCS))
FUZZ_OBJS_FLT := $(patsubst %.c,build/fuzz/obj/float/%.o,$(LIB_SRCS) $(FUZZ_CLI_SRCS))

build/fuzz/obj/double/%.o: %.c
	@mkdir -p $(@D)
	$(FUZZ_CC) $(FUZZ_CFLAGS) $(FUZZ_OBJ_SAN) -c $< -o $@

build/fuzz/obj/float/%.o: %.c
	@mkdir -p $(@D)
	$(FUZZ_CC) $(FUZZ_CFLAGS) -DGK_REAL_FLOAT $(FUZZ_OBJ_SAN) -c $< -o $@

$(FUZZ_BINS_DBL): build/fuzz/%: host_tests/fuzz/%.c $(FUZZ_OBJS_DBL)
	@mkdir -p $(@D)
	$(FUZZ_CC) $(FUZZ_CFLAGS) $(FUZZ_SAN) -o $@ $< $(FUZZ_OBJS_DBL) -lm

$(FUZZ_BINS_FLT): build/fuzz/%_float: host_tests/fuzz/%.c $(FUZZ_OBJS_FLT)
	@mkdir -p $(@D)
	$(FUZZ_CC) $(FUZZ_CFLAGS) -DGK_REAL_FLOAT $(FUZZ_SAN) -o $@ $< $(FUZZ_OBJS_FLT) -lm

.PHONY: fuzz fuzz-build
fuzz-build: $(FUZZ_BINS)

fuzz: fuzz-build
	@$(PYTHON) host_tests/fuzz/run_fuzz.py --runs $(FUZZ_RUNS) --seconds $(FUZZ_SECONDS) \
	  --seed $(FUZZ_SEED) --runs-map "$(FUZZ_RUNS_MAP)" $(FUZZ_BINS)

# Plain replay of the corpora (gcc + ASan/UBSan, no libFuzzer), both real types:
# build/fuzz-replay/fuzz_<name> (double) and build/fuzz-replay-float/fuzz_<name> (float) run
# LLVMFuzzerTestOneInput over files or directories given as arguments (replay_main.c).
# `make fuzz-replay` replays every committed corpus in both types;
# host_tests/py/test_fuzz_regressions.py does the same in the fast test suite.
REPLAY_CC ?= gcc
REPLAY_DIR := build/fuzz-replay
REPLAY_DIR_FLT := build/fuzz-replay-float
REPLAY_CFLAGS := -std=c99 -O1 -g $(SAN_FLAGS) -fsanitize=float-cast-overflow \
  -fno-omit-frame-pointer -D_POSIX_C_SOURCE=200809L -Iinclude -Ilib -Iport/cli -MMD -MP
REPLAY_OBJS := $(patsubst %.c,$(REPLAY_DIR)/obj/%.o,$(LIB_SRCS) $(FUZZ_CLI_SRCS))
REPLAY_OBJS_FLT := $(patsubst %.c,$(REPLAY_DIR_FLT)/obj/%.o,$(LIB_SRCS) $(FUZZ_CLI_SRCS))
REPLAY_BINS := $(patsubst host_tests/fuzz/%.c,$(REPLAY_DIR)/%,$(FUZZ_SRCS))
REPLAY_BINS_FLT := $(patsubst host_tests/fuzz/%.c,$(REPLAY_DIR_FLT)/%,$(FUZZ_SRCS))

.PHONY: fuzz-replay fuzz-replay-build
$(REPLAY_DIR)/obj/%.o: %.c
	@mkdir -p $(@D)
	$(REPLAY_CC) $(REPLAY_CFLAGS) -c $< -o $@

$(REPLAY_DIR_FLT)/obj/%.o: %.c
	@mkdir -p $(@D)
	$(REPLAY_CC) $(REPLAY_CFLAGS) -DGK_REAL_FLOAT -c $< -o $@

$(REPLAY_BINS): $(REPLAY_DIR)/%: host_tests/fuzz/%.c host_tests/fuzz/replay_main.c $(REPLAY_OBJS)
	@mkdir -p $(@D)
	$(REPLAY_CC) $(REPLAY_CFLAGS) -o $@ $< host_tests/fuzz/replay_main.c $(REPLAY_OBJS) -lm

$(REPLAY_BINS_FLT): $(REPLAY_DIR_FLT)/%: host_tests/fuzz/%.c host_tests/fuzz/replay_main.c \
                    $(REPLAY_OBJS_FLT)
	@mkdir -p $(@D)
	$(REPLAY_CC) $(REPLAY_CFLAGS) -DGK_REAL_FLOAT -o $@ $< host_tests/fuzz/replay_main.c \
	  $(REPLAY_OBJS_FLT) -lm

fuzz-replay-build: $(REPLAY_BINS) $(REPLAY_BINS_FLT)

fuzz-replay: fuzz-replay-build
	@for b in $(REPLAY_BINS) $(REPLAY_BINS_FLT); do n=$${b##*/fuzz_}; echo "== $$b"; \
	  $$b host_tests/fuzz/corpus/$$n >/dev/null || exit 1; done

-include $(wildcard build/fuzz/*.d build/fuzz/obj/*/*/*.d build/fuzz/obj/*/*/*/*.d)
-include $(wildcard $(REPLAY_DIR)/obj/*/*.d $(REPLAY_DIR)/obj/*/*/*.d $(REPLAY_DIR)/*.d)
-include $(wildcard $(REPLAY_DIR_FLT)/obj/*/*.d $(REPLAY_DIR_FLT)/obj/*/*/*.d $(REPLAY_DIR_FLT)/*.d)

# Only the float binaries (the same seed, run counts and corpora as in `make fuzz`).
.PHONY: fuzz-float
fuzz-float: $(FUZZ_BINS_FLT)
	@$(PYTHON) host_tests/fuzz/run_fuzz.py --runs $(FUZZ_RUNS) --seconds $(FUZZ_SECONDS) \
	  --seed $(FUZZ_SEED) --runs-map "$(FUZZ_RUNS_MAP)" $(FUZZ_BINS_FLT)
