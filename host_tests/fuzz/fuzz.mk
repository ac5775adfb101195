# fuzz.mk - libFuzzer targets (clang, ASan + UBSan). Included by the top Makefile.
#   make fuzz                 build every host_tests/fuzz/fuzz_*.c and run each one for
#                             FUZZ_RUNS executions or FUZZ_SECONDS seconds, whichever comes first
#   make fuzz FUZZ_TOTAL_SECONDS=T   the same with the time cap shared: each of the N targets
#                             gets T/N seconds at most (CI: the stage stays within T however
#                             many targets there are)
#   make fuzz-build           only build them (build/fuzz/fuzz_<name>)
# Seed corpora: host_tests/fuzz/corpus/<name>/ (copied to build/fuzz/corpus/<name>/ before a run,
# so the committed seeds stay unchanged). Crashes land in build/fuzz/ and fail the run; each one
# found becomes a regression test.
FUZZ_CC ?= clang
FUZZ_RUNS ?= 1000000
FUZZ_TOTAL_SECONDS ?=
ifneq ($(FUZZ_TOTAL_SECONDS),)
FUZZ_SECONDS := $(shell expr $(FUZZ_TOTAL_SECONDS) / $(words $(sort $(wildcard host_tests/fuzz/fuzz_*.c))))
else
FUZZ_SECONDS ?= 60
endif
# Fixed seed and, for the slower targets, fixed run counts (about what 60 s gives on a loaded
# 2-core machine), so that a CI run replays exactly a run that passed here: reproducible, not
# at the mercy of machine speed. FUZZ_SEED=0 picks a random seed for exploratory runs.
FUZZ_SEED ?= 1
FUZZ_RUNS_MAP ?= cli_cvg=40000,tfg=150000
# The project's sanitizer set (SAN_FLAGS, top Makefile) plus libFuzzer.
FUZZ_SAN := -fsanitize=fuzzer $(SAN_FLAGS)
FUZZ_SRCS := $(sort $(wildcard host_tests/fuzz/fuzz_*.c))
FUZZ_BINS := $(patsubst host_tests/fuzz/%.c,build/fuzz/%,$(FUZZ_SRCS))
# port/linux/*.c is compiled into cmd_can_stream.c (#include), so it is not listed again.
FUZZ_CLI_SRCS := $(filter-out port/cli/main.c,$(CLI_SRCS))

.PHONY: fuzz fuzz-build
fuzz-build: $(FUZZ_BINS)

build/fuzz/%: host_tests/fuzz/%.c $(LIB_SRCS) $(FUZZ_CLI_SRCS)
	@mkdir -p $(@D)
	$(FUZZ_CC) -g -O1 $(FUZZ_SAN) -std=c99 -D_POSIX_C_SOURCE=200809L -Iinclude -Ilib -Iport/cli \
	  -o $@ $< $(LIB_SRCS) $(FUZZ_CLI_SRCS) -lm

fuzz: fuzz-build
	@$(PYTHON) host_tests/fuzz/run_fuzz.py --runs $(FUZZ_RUNS) --seconds $(FUZZ_SECONDS) \
	  --seed $(FUZZ_SEED) --runs-map "$(FUZZ_RUNS_MAP)" $(FUZZ_BINS)

# Plain replay of the corpora (gcc + ASan/UBSan, no libFuzzer): build/fuzz-replay/fuzz_<name>
# runs LLVMFuzzerTestOneInput over files or directories given as arguments (replay_main.c).
# `make fuzz-replay` replays every committed corpus; host_tests/py/test_fuzz_regressions.py
# does the same in the fast test suite.
REPLAY_CC ?= gcc
REPLAY_DIR := build/fuzz-replay
REPLAY_CFLAGS := -std=c99 -O1 -g $(SAN_FLAGS) -fsanitize=float-cast-overflow \
  -fno-omit-frame-pointer -D_POSIX_C_SOURCE=200809L -Iinclude -Ilib -Iport/cli -MMD -MP
REPLAY_OBJS := $(patsubst %.c,$(REPLAY_DIR)/obj/%.o,$(LIB_SRCS) $(FUZZ_CLI_SRCS))
REPLAY_BINS := $(patsubst host_tests/fuzz/%.c,$(REPLAY_DIR)/%,$(FUZZ_SRCS))

.PHONY: fuzz-replay fuzz-replay-build
$(REPLAY_DIR)/obj/%.o: %.c
	@mkdir -p $(@D)
	$(REPLAY_CC) $(REPLAY_CFLAGS) -c $< -o $@

$(REPLAY_DIR)/fuzz_%: host_tests/fuzz/fuzz_%.c host_tests/fuzz/replay_main.c $(REPLAY_OBJS)
	@mkdir -p $(@D)
	$(REPLAY_CC) $(REPLAY_CFLAGS) -o $@ $< host_tests/fuzz/replay_main.c $(REPLAY_OBJS) -lm

fuzz-replay-build: $(REPLAY_BINS)

fuzz-replay: fuzz-replay-build
	@for b in $(REPLAY_BINS); do n=$${b##*/fuzz_}; echo "== $$n"; \
	  $$b host_tests/fuzz/corpus/$$n >/dev/null || exit 1; done

-include $(wildcard $(REPLAY_DIR)/obj/*/*.d $(REPLAY_DIR)/obj/*/*/*.d $(REPLAY_DIR)/*.d)

# ---- float variants (GK_REAL_FLOAT) of the numerical targets -------------------------------
# build/fuzz/float/fuzz_<name>: the same target compiled with the float real type; `make
# fuzz-float` runs them like `make fuzz` (same seed, runs and corpora).
FUZZ_FLOAT_BINS := build/fuzz/float/fuzz_fm
.PHONY: fuzz-float
build/fuzz/float/fuzz_%: host_tests/fuzz/fuzz_%.c $(LIB_SRCS) $(FUZZ_CLI_SRCS)
	@mkdir -p $(@D)
	$(FUZZ_CC) -g -O1 $(FUZZ_SAN) -std=c99 -DGK_REAL_FLOAT -D_POSIX_C_SOURCE=200809L -Iinclude -Ilib \
	  -Iport/cli -o $@ $< $(LIB_SRCS) $(FUZZ_CLI_SRCS) -lm

fuzz-float: $(FUZZ_FLOAT_BINS)
	@$(PYTHON) host_tests/fuzz/run_fuzz.py --runs $(FUZZ_RUNS) --seconds $(FUZZ_SECONDS) \
	  --seed $(FUZZ_SEED) --runs-map "$(FUZZ_RUNS_MAP)" $(FUZZ_FLOAT_BINS)
