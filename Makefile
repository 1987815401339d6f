# dustrim: the only makefile that includes others.
#
#   make all      the default run, end to end (RUN=default)
#   make smoke    the same pipeline at CI size (RUN=smoke)
#   make check    build and run every test
#   make install  install the programs, materials and docs (PREFIX=/usr/local)
#   make help     list the targets
#
# A run is a named set of per-stage config files under pipeline/config/RUN/.
# Each stage's rules live in pipeline/<stage>.mk with prose before every rule.

RUN ?= default
SHELL := /bin/bash
.DELETE_ON_ERROR:
.SECONDARY:
.SUFFIXES:
.DEFAULT_GOAL := all

BUILD := build
BIN := $(BUILD)/bin
OBJ := $(BUILD)/obj
DEPS_STAMP := $(BUILD)/deps.stamp

# ---------------------------------------------------------------------------
# Set-up: every compile waits for the dependency check (an order-only
# prerequisite, so a new check never forces a rebuild).  pipeline/deps.sh
# installs missing Debian packages as root, or prints the apt-get line and
# stops with exit 2.
$(DEPS_STAMP): pipeline/deps.sh
	@mkdir -p $(@D)
	@pipeline/deps.sh base
	@touch $@

# The paper needs TeX; its check is separate so that the tests and the
# science stages do not wait for (or require) a TeX installation.
TEX_STAMP := $(BUILD)/deps-tex.stamp
$(TEX_STAMP): pipeline/deps.sh
	@mkdir -p $(@D)
	@pipeline/deps.sh tex
	@touch $@

# The tests' own tools (pipeline/deps.sh check).
CHECK_STAMP := $(BUILD)/deps-check.stamp
$(CHECK_STAMP): pipeline/deps.sh
	@mkdir -p $(@D)
	@pipeline/deps.sh check
	@touch $@

# The peers `make bench` compares with (LAMMPS, scikit-learn, hyperfine).
PEERS_STAMP := $(BUILD)/deps-peers.stamp
$(PEERS_STAMP): pipeline/deps.sh
	@mkdir -p $(@D)
	@pipeline/deps.sh peers
	@touch $@

# Stage recipes run through pipeline/stage.sh, which skips a stage whose
# prerequisites changed in time stamp but not in content.
STAGE := pipeline/stage.sh

# gnuplot exits 0 on a full disk and leaves a truncated figure; every figure
# rule checks what it wrote with pipeline/figcheck.sh (a whole PNG ends with
# IEND, a whole PDF with %%EOF), which removes an incomplete one and exits 2.
FIGCHECK := pipeline/figcheck.sh

# ---------------------------------------------------------------------------
# Compiler flags.  Library flags come from pkg-config and are expanded only
# when a recipe runs (after the dependency check).  HDF5's high-level library
# is not in Debian's hdf5.pc, so -lhdf5_hl is added by hand.
PKGS := gsl hdf5 osmesa libpng
CC := gcc
# -Wno-format-truncation: every snprintf into a bounded buffer truncates on
# purpose (messages, paths are length-checked where it matters).
WARN := -Wall -Wextra -Wshadow -Wstrict-prototypes -Wno-format-truncation
ifneq ($(CI),)
WARN += -Werror
endif
CFLAGS ?= -O3 -g -fno-math-errno
# SANITIZE=1 (make check SANITIZE=1): AddressSanitizer (with LeakSanitizer)
# and UndefinedBehaviorSanitizer, every finding fatal; tests/lsan.supp
# silences third-party leaks only (OSMesa and the GL stack).  The build
# records its flags (build/flags.stamp), so switching SANITIZE on or off
# rebuilds everything instead of mixing objects.
ifneq ($(SANITIZE),)
SAN_FLAGS := -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer
export ASAN_OPTIONS := detect_leaks=1:abort_on_error=0:exitcode=86
export UBSAN_OPTIONS := print_stacktrace=1:halt_on_error=1:exitcode=87
export LSAN_OPTIONS := suppressions=$(CURDIR)/tests/lsan.supp:print_suppressions=0
endif
# The library's sources sit in one folder per layer (src/LAYER/*.c; which
# layer may include which: docs/layers.md).  Every layer folder is on the
# include path, so that a file names a header by its module alone.
LAYERS := $(filter-out prog,$(notdir $(patsubst %/,%,$(sort $(dir $(wildcard src/*/*.c))))))
LAYER_INC := $(patsubst %,-Isrc/%,$(LAYERS))
# The include path is part of the flags: when headers move between layer
# folders, the dependency files still name the old paths, and -MP makes
# those phony targets that never force a rebuild (an object compiled against
# a moved header's old layout would be linked silently).
FLAGS_ID := $(CC) $(CFLAGS) $(SAN_FLAGS) $(LAYER_INC)
ifneq ($(filter-out clean distclean help,$(or $(MAKECMDGOALS),all)),)
$(shell mkdir -p $(BUILD); [ "$$(cat $(BUILD)/flags.stamp 2>/dev/null)" = '$(FLAGS_ID)' ] || \
  echo '$(FLAGS_ID)' > $(BUILD)/flags.stamp)
endif
ALL_CFLAGS = -std=c11 -D_XOPEN_SOURCE=700 $(CFLAGS) $(SAN_FLAGS) $(WARN) -fopenmp -MMD -MP \
             $(LAYER_INC) $(shell pkg-config --cflags $(PKGS))
LDLIBS = $(shell pkg-config --libs $(PKGS)) -lhdf5_hl -fopenmp -lm

# The git description travels to programs through the environment, so that a
# new commit does not rebuild (and so rerun) every stage.
export DUSTRIM_GIT := $(shell git describe --always --dirty 2>/dev/null || echo unknown)
VERSION := $(shell cat VERSION)
# It is also written to build/git-describe (only when it changed; nothing
# depends on it), where a program run outside make finds it beside its
# executable (cli_git_recorded in src/core/cli.c; an installed one reads
# PREFIX/share/dustrim/git): provenance outside make without compiling the
# description in, so a commit still rebuilds and reruns nothing.
GIT_RECORD := $(BUILD)/git-describe
$(shell mkdir -p $(BUILD) && { [ "$$(cat $(GIT_RECORD) 2>/dev/null)" = "$(DUSTRIM_GIT)" ] || echo "$(DUSTRIM_GIT)" > $(GIT_RECORD); })

LIB_SRC := $(sort $(foreach l,$(LAYERS),$(wildcard src/$(l)/*.c)))
LIB_OBJ := $(patsubst src/%.c,$(OBJ)/%.o,$(LIB_SRC))
LIB := $(BUILD)/libdustrim.a
PROG_SRC := $(sort $(wildcard src/prog/*.c))
PROGS := $(patsubst src/prog/%.c,$(BIN)/%,$(PROG_SRC))
# Test-only programs (tests/prog/: synthetic shards, a synthetic outcome
# table, a synthetic collision file), run by the tests and by the stand-in
# rules of tests/synthetic.mk; built beside the programs, never installed.
TEST_PROG_SRC := $(sort $(wildcard tests/prog/*.c))
TEST_PROGS := $(patsubst tests/prog/%.c,$(BIN)/%,$(TEST_PROG_SRC))
TEST_SRC := $(sort $(wildcard tests/test_*.c))
TESTS := $(patsubst tests/%.c,$(BUILD)/tests/%,$(TEST_SRC))

$(OBJ)/%.o: src/%.c $(BUILD)/flags.stamp | $(DEPS_STAMP)
	@mkdir -p $(@D)
	$(CC) $(ALL_CFLAGS) -c $< -o $@

$(OBJ)/core/h5io.o: VERSION
$(OBJ)/core/h5io.o: ALL_CFLAGS += -DDUSTRIM_VERSION='"$(VERSION)"'

$(LIB): $(LIB_OBJ)
	@rm -f $@
	ar rcs $@ $^

$(OBJ)/prog/%.o: src/prog/%.c $(BUILD)/flags.stamp | $(DEPS_STAMP)
	@mkdir -p $(@D)
	$(CC) $(ALL_CFLAGS) -c $< -o $@

$(BIN)/%: $(OBJ)/prog/%.o $(LIB)
	@mkdir -p $(@D)
	$(CC) $(ALL_CFLAGS) $< $(LIB) $(LDLIBS) -o $@

$(OBJ)/tests/prog/%.o: tests/prog/%.c $(BUILD)/flags.stamp | $(DEPS_STAMP)
	@mkdir -p $(@D)
	$(CC) $(ALL_CFLAGS) -c $< -o $@

$(TEST_PROGS): $(BIN)/%: $(OBJ)/tests/prog/%.o $(LIB)
	@mkdir -p $(@D)
	$(CC) $(ALL_CFLAGS) $< $(LIB) $(LDLIBS) -o $@

$(OBJ)/tests/%.o: tests/%.c $(BUILD)/flags.stamp | $(DEPS_STAMP)
	@mkdir -p $(@D)
	$(CC) $(ALL_CFLAGS) -Itests -c $< -o $@

$(BUILD)/tests/%: $(OBJ)/tests/%.o $(LIB)
	@mkdir -p $(@D)
	$(CC) $(ALL_CFLAGS) $< $(LIB) $(LDLIBS) -o $@

# ---------------------------------------------------------------------------
# Fuzzing (tests/fuzz): libFuzzer harnesses for the config parser and the
# HDF5 readers.  make fuzz builds each with clang (-fsanitize=fuzzer, address,
# undefined; the library's sources compiled in, so that libFuzzer sees their
# coverage) and runs it for FUZZ_SECONDS from the committed corpus
# tests/fuzz/corpus/NAME; new inputs go to build/fuzz/corpus-NAME, a crash to
# build/fuzz/crash-*.  make check replays the committed corpus through the
# same harnesses built by $(CC) (tests/test_fuzz_corpus.sh).
# UBSan stops the run at its first report (-fno-sanitize-recover: a report
# that only printed, a signed overflow in projectiles_read, left no crash
# file).  tests/fuzz/asan.supp silences reports inside third-party libraries only
# (HDF5's header decoder on damaged files: tests/fuzz/known/), and a malloc
# too large for ASan returns NULL, as it does without it (HDF5 asks for one
# of 2^62 bytes on a damaged header, and copes with the NULL).
FUZZ_NAMES := conf h5
FUZZ_SECONDS ?= 60
FUZZ_CC ?= clang
FUZZ_REPLAY := $(patsubst %,$(BUILD)/fuzz/replay-%,$(FUZZ_NAMES))
$(BUILD)/fuzz/replay-%: tests/fuzz/fuzz_%.c tests/fuzz/replay.c $(LIB)
	@mkdir -p $(@D)
	$(CC) $(ALL_CFLAGS) tests/fuzz/fuzz_$*.c tests/fuzz/replay.c $(LIB) $(LDLIBS) -o $@
$(BUILD)/fuzz/fuzz-%: tests/fuzz/fuzz_%.c $(LIB_SRC) VERSION | $(DEPS_STAMP)
	@mkdir -p $(@D)
	$(FUZZ_CC) -std=c11 -D_XOPEN_SOURCE=700 -DDUSTRIM_VERSION='"$(VERSION)"' -g -O1 -fopenmp \
	  -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined $(LAYER_INC) $(shell pkg-config --cflags $(PKGS)) \
	  $< $(LIB_SRC) $(LDLIBS) -o $@

-include $(shell find $(BUILD) -name '*.d' -type f 2>/dev/null)

.PHONY: programs tests
## programs: build every program (build/bin; with the test-only ones of tests/prog)
## tests: build every test program (build/tests)
programs: $(PROGS) $(TEST_PROGS)
tests: $(TESTS) $(TEST_PROGS)

# ---------------------------------------------------------------------------
# The pipeline stages, one file each, in pipeline order.
CONF := pipeline/config/$(RUN)
DATA := data/$(RUN)
FIG := figures/$(RUN)
# The stand-ins of tests/synthetic.mk (synthetic shards for the stats stage
# with STATS_SYNTHETIC=1, the synthetic collision for render) come first:
# they set the stats stage's input before pipeline/3-stats.mk reads it.
include tests/synthetic.mk
STAGES :=

# Two makes on one run (two terminals) take turns: a goal that builds a
# run's products holds the run folder's lock ($(DATA)/.make.lock) from
# before make reads a time stamp until it exits (pipeline/runlock.sh); a
# second make waits for it, with a note, and then finds the outputs up to
# date.  Not for goals that build no run product (they recurse, like all and
# smoke, or touch no run folder), nor for make -n and make -q (they write
# nothing), nor when make restarts after remaking collide.mk (it holds the
# lock already), nor in a make below one that holds this folder's lock
# (DUSTRIM_RUN_LOCK names the folder held).  A make of campaign shards only
# takes it shared: the Slurm job array runs one make per shard on one run
# folder at once.
RUN_LOCK_FREE_GOALS := all smoke check check-unit check-fresh check-cluster fuzz programs tests clean \
                       distclean help docs bench stress install uninstall
ifneq ($(filter-out $(RUN_LOCK_FREE_GOALS) $(BUILD)/%,$(or $(MAKECMDGOALS),all)),)
ifeq ($(findstring n,$(firstword -$(MAKEFLAGS)))$(findstring q,$(firstword -$(MAKEFLAGS)))$(MAKE_RESTARTS),)
ifneq ($(DUSTRIM_RUN_LOCK),$(abspath $(DATA)))
$(shell pipeline/runlock.sh $(DATA) $$PPID \
  $(if $(filter-out $(DATA)/collisions/shard-%.h5,$(MAKECMDGOALS)),exclusive,shared) >&2)
ifneq ($(.SHELLSTATUS),0)
$(error cannot take the run folder's lock $(DATA)/.make.lock)
endif
export DUSTRIM_RUN_LOCK := $(abspath $(DATA))
endif
endif
endif

include $(sort $(wildcard pipeline/[0-9]*.mk))
include pipeline/cluster.mk

.PHONY: pipeline
## pipeline: every product of RUN (make RUN=name pipeline; all and smoke call it)
pipeline: $(PIPELINE_OUT)

# The stage table: each stage file declares its rows (STAGES, STAGE_ROW_s);
# this prints them, one a line: stage | mk file | own configs | programs |
# other recipes | stages read from | configs of other stages.
.PHONY: stage-table
## stage-table: print the stage table that the stage files declare (read by tests/test_pipeline.sh)
stage-table:
	@$(foreach s,$(STAGES),echo '$(s) | $(STAGE_ROW_$(s))';)

# ---------------------------------------------------------------------------
.PHONY: all smoke check check-unit check-fresh check-cluster fuzz bench stress docs clean distclean help

# The runs use every core unless the caller chose (make -jN): the
# campaign's shards and the stages after it are independent jobs.  JOBS sets
# how many run at once when no -j is given (JOBS=1: one at a time).
JOBS ?= $(shell nproc 2>/dev/null || echo 1)
RUN_JOBS = $(if $(findstring jobserver,$(MAKEFLAGS)),,-j$(JOBS))

## all: the default run end to end (every stage, every figure), on every core
all:
	$(MAKE) $(RUN_JOBS) RUN=default pipeline

## smoke: the whole pipeline at CI size (minutes), on every core
smoke:
	$(MAKE) $(RUN_JOBS) RUN=smoke pipeline

## check: build and run every test (unit, physics, error paths, pipeline)
# The tests build the smoke paper and compile the paper's preamble, so the
# TeX set is checked (and installed as root) first, as for the paper itself.
# (tests/h5edit damages HDF5 files for tests/test_bad_input.sh)
check: $(PROGS) $(TEST_PROGS) $(TESTS) $(BUILD)/tests/h5edit $(FUZZ_REPLAY) | $(TEX_STAMP) $(CHECK_STAMP)
	@tests/run.sh $(TESTS) $(sort $(wildcard tests/test_*.sh))

## check-fresh: make check and make smoke on a bare Debian 12 (debootstrap, root; tests/check_fresh.sh)
check-fresh:
	tests/check_fresh.sh $(FRESH_TARGETS)

## check-cluster: the smoke campaign through a real single-node Slurm (installs slurm-wlm, munge; root)
check-cluster: $(PROGS)
	@bash tests/cluster/check_cluster.sh

## fuzz: run each fuzz harness FUZZ_SECONDS (default 60) from its corpus (clang, libFuzzer)
fuzz: $(patsubst %,$(BUILD)/fuzz/fuzz-%,$(FUZZ_NAMES))
	@for h in $(FUZZ_NAMES); do mkdir -p $(BUILD)/fuzz/corpus-$$h; \
	  echo "== fuzz $$h ($(FUZZ_SECONDS) s)"; \
	  ASAN_OPTIONS=detect_leaks=0:allocator_may_return_null=1:suppressions=$(CURDIR)/tests/fuzz/asan.supp \
	    $(BUILD)/fuzz/fuzz-$$h -max_total_time=$(FUZZ_SECONDS) -max_len=65536 \
	    -artifact_prefix=$(BUILD)/fuzz/crash-$$h- -print_final_stats=1 \
	    $(BUILD)/fuzz/corpus-$$h tests/fuzz/corpus/$$h 2>&1 | grep -E '^(#[0-9]+.*DONE|stat::number_of_executed_units|==[0-9]+==ERROR|SUMMARY)' \
	    || true; \
	  if ls $(BUILD)/fuzz/crash-$$h-* > /dev/null 2>&1; then echo "fuzz $$h: crashes in $(BUILD)/fuzz/"; exit 1; fi; \
	done

## check-unit: the unit tests and the bad-input suite only (CI runs it with SANITIZE=1)
check-unit: $(PROGS) $(TEST_PROGS) $(TESTS) $(BUILD)/tests/h5edit
	@tests/run.sh $(TESTS) tests/test_bad_input.sh

## bench: speed and memory benchmarks (tests/bench/bench_*.sh), not timed tests
bench: $(PROGS) $(TESTS) | $(PEERS_STAMP)
	@for b in $(sort $(wildcard tests/bench/bench_*.sh)); do echo "== $$b"; bash $$b || exit 1; done

## stress: numerical stability at the extremes (tests/stress/stress_*.sh)
stress: $(PROGS) $(TESTS)
	@tests/run.sh $(sort $(wildcard tests/stress/stress_*.sh))

## docs: regenerate docs/config.md from the programs' key tables
docs: $(PROGS) $(TEST_PROGS)
	@tests/config_doc.sh > docs/config.md.tmp && mv docs/config.md.tmp docs/config.md

# ---------------------------------------------------------------------------
# Installation.  Programs go to PREFIX/bin; the materials and the run configs
# to PREFIX/share/dustrim (materials/, default/, smoke/, paper/: a config's
# relative paths resolve against its own folder, then this data folder,
# which a program finds beside its executable, EXE/../share/dustrim); the
# docs, LICENSE, CITATION.cff and CHANGELOG.md to PREFIX/share/doc/dustrim;
# the git description to PREFIX/share/dustrim/git.  DESTDIR stages a package.
PREFIX ?= /usr/local
INSTALL_BIN = $(DESTDIR)$(PREFIX)/bin
INSTALL_DATA = $(DESTDIR)$(PREFIX)/share/dustrim
INSTALL_DOC = $(DESTDIR)$(PREFIX)/share/doc/dustrim
RUN_CONFIGS := $(patsubst pipeline/config/%/,%,$(sort $(dir $(wildcard pipeline/config/*/*.conf))))

.PHONY: install uninstall
## install: the programs, materials, run configs and docs under PREFIX (default /usr/local; DESTDIR stages)
install: $(PROGS)
	install -d $(INSTALL_BIN) $(INSTALL_DATA) $(INSTALL_DOC)
	install -m 755 $(PROGS) $(INSTALL_BIN)/
	for r in $(RUN_CONFIGS); do install -d $(INSTALL_DATA)/$$r && \
	  install -m 644 pipeline/config/$$r/*.conf $(INSTALL_DATA)/$$r/ || exit 1; done
	install -m 644 VERSION $(INSTALL_DATA)/VERSION
	echo "$(DUSTRIM_GIT)" > $(INSTALL_DATA)/git
	install -m 644 README.md LICENSE CITATION.cff CHANGELOG.md docs/*.md $(INSTALL_DOC)/

## uninstall: remove what install put under PREFIX
uninstall:
	rm -f $(addprefix $(INSTALL_BIN)/,$(notdir $(PROGS)))
	rm -rf $(INSTALL_DATA) $(INSTALL_DOC)

## clean: remove builds (keeps data)
clean:
	rm -rf $(BUILD)

## distclean: remove builds, data, figures and generated paper files
distclean: clean
	rm -rf data/*/ figures/*/ paper/*/

## help: list the targets
help:
	@grep -h -E '^## ' $(MAKEFILE_LIST) | sed -e 's/^## /  /' -e 's/: / — /'
