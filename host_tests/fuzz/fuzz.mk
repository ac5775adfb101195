# fuzz.mk - libFuzzer targets (clang, ASan + UBSan). Included by the top Makefile.
#   make fuzz                 build every host_tests/fuzz/fuzz_*.c and run each one for
#                             FUZZ_RUNS executions or FUZZ_SECONDS seconds, whichever comes first
#   make fuzz-build           only build them (build/fuzz/fuzz_<name>)
# Seed corpora: host_tests/fuzz/corpus/<name>/ (copied to build/fuzz/corpus/<name>/ before a run,
# so the committed seeds stay unchanged). Crashes land in build/fuzz/ and fail the run; each one
# found becomes a regression test.
FUZZ_CC ?= clang
FUZZ_RUNS ?= 1000000
FUZZ_SECONDS ?= 60
FUZZ_SAN := -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all
FUZZ_SRCS := $(sort $(wildcard host_tests/fuzz/fuzz_*.c))
FUZZ_BINS := $(patsubst host_tests/fuzz/%.c,build/fuzz/%,$(FUZZ_SRCS))
FUZZ_CLI_SRCS := $(filter-out port/cli/main.c,$(CLI_SRCS)) $(sort $(wildcard port/linux/*.c))

.PHONY: fuzz fuzz-build
fuzz-build: $(FUZZ_BINS)

build/fuzz/%: host_tests/fuzz/%.c $(LIB_SRCS) $(FUZZ_CLI_SRCS)
	@mkdir -p $(@D)
	$(FUZZ_CC) -g -O1 $(FUZZ_SAN) -std=c99 -D_POSIX_C_SOURCE=200809L -Iinclude -Ilib -Iport/cli \
	  -o $@ $< $(LIB_SRCS) $(FUZZ_CLI_SRCS) -lm

fuzz: fuzz-build
	@$(PYTHON) host_tests/fuzz/run_fuzz.py --runs $(FUZZ_RUNS) --seconds $(FUZZ_SECONDS) $(FUZZ_BINS)
