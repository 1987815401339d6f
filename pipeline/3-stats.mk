# ---------------------------------------------------------------------------
# Stage stats: merge the collision shards into one outcome table and write
# the tables, summary and LaTeX macros behind the paper's section 3
# (docs/analysis.md).
#
# Input switch.  The collide stage (pipeline/2-collide.mk, read before this
# file) defines SHARDS, the list of its shard files
# $(DATA)/collisions/shard-K.h5.  While SHARDS is empty, the stats stage
# takes SYNTHETIC shards from dustrim-synth-shards instead, so that the
# statistics and the figures can be built and looked at before a campaign
# exists; everything made from them says "SYNTHETIC".  To switch the
# synthetic input off for good, set STATS_SYNTHETIC := 0 (then an empty
# SHARDS is an error), or simply define SHARDS.
SHARDS ?=
STATS_SYNTHETIC ?= $(if $(strip $(SHARDS)),0,1)
STATS_TABLE_NAMES := affected range monomer-aggregate range-normalised rim-change \
                     lost-kept-size rim-points map-ke-porosity map-ke-thickness incidence-angle \
                     claims
STATS_TABLES := $(patsubst %,$(DATA)/tables/%.dat,$(STATS_TABLE_NAMES))
STATS_OUT := $(DATA)/outcomes.h5 $(STATS_TABLES) $(DATA)/stats-summary.txt \
             $(DATA)/stats-macros.tex

ifeq ($(STATS_SYNTHETIC),1)
# Synthetic shards: one run of dustrim-synth-shards writes every shard of
# the [synthetic] section of stats.conf into $(DATA)/synthetic/ (never into
# collisions/, so they cannot be mistaken for simulated ones); the stamp
# stands for the folder and holds the sha256 of every shard, so that the
# content check of the stats rule below sees a change in the shards (an
# empty stamp would look the same whatever the shards hold).  Old shards are
# removed first so fewer shards leave no stale ones.  Through $(STAGE): a
# rebuilt but identical generator does not rewrite the shards.
STATS_INPUT := $(DATA)/synthetic/done.stamp
STATS_ARGS := $(DATA)/synthetic
$(DATA)/synthetic/done.stamp: $(BIN)/dustrim-synth-shards $(CONF)/stats.conf
	@mkdir -p $(@D)
	$(STAGE) "$^" "$@" -- bash -c 'rm -f $(@D)/shard-*.h5 && \
	  $(BIN)/dustrim-synth-shards --config $(CONF)/stats.conf -o $(@D) && \
	  (cd $(@D) && sha256sum shard-*.h5) > $@.tmp && mv $@.tmp $@'
else
ifeq ($(strip $(SHARDS)),)
$(error STATS_SYNTHETIC is 0 but the collide stage defined no SHARDS)
endif
STATS_INPUT := $(SHARDS)
STATS_ARGS := $(SHARDS)
endif

# The merge and every table come from one run of dustrim-stats (a grouped
# target: one recipe makes them all).  It depends on its own config, its
# program and the shards only.  Where the Makefile provides the
# content-checked runner $(STAGE) (pipeline/stage.sh), the recipe goes
# through it, so a rebuilt but identical program does not rerun the stage.
$(STATS_OUT) &: $(BIN)/dustrim-stats $(CONF)/stats.conf $(STATS_INPUT)
	@mkdir -p $(DATA)
	$(if $(STAGE),$(STAGE) "$^" "$(STATS_OUT)" --) \
	  $(BIN)/dustrim-stats --config $(CONF)/stats.conf -o $(DATA)/outcomes.h5 $(STATS_ARGS)

.PHONY: stats
## stats: merge the collision shards, write outcomes.h5 and the section-3 tables
stats: $(STATS_OUT)

PIPELINE_OUT += $(STATS_OUT)
