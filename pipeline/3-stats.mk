# ---------------------------------------------------------------------------
# Stage stats: merge the collision shards into one outcome table and write
# the tables, summary and LaTeX macros behind the paper's section 3
# (docs/analysis.md).
#
# Input.  The collide stage (pipeline/2-collide.mk, read before this file)
# defines SHARDS, the list of its shard files $(DATA)/collisions/shard-K.h5.
# (SHARDS is empty only on make's first reading, before the collide stage's
# collide.mk exists; make then makes it and restarts.)  STATS_SYNTHETIC=1
# reads synthetic shards instead (tests/synthetic.mk, read before the stage
# files, sets STATS_INPUT and STATS_ARGS then).
SHARDS ?=
STATS_INPUT ?= $(SHARDS)
# The sensitivity stage's runs (pipeline/2-sensitivity.mk): every claim is
# also judged under each model variant (claims.dat's columns 28..,
# tables/claims-sensitivity.dat).  Empty (STATS_SYNTHETIC=1 sets it so): no
# variant columns.
STATS_SENS ?= $(DATA)/sensitivity.h5
STATS_ARGS ?= $(SHARDS)
STATS_TABLE_NAMES := affected range monomer-aggregate range-normalised rim-change \
                     lost-kept-size rim-points map-ke-porosity map-ke-thickness incidence-angle \
                     claims claims-sensitivity
STATS_TABLES := $(patsubst %,$(DATA)/tables/%.dat,$(STATS_TABLE_NAMES))
STATS_OUT := $(DATA)/outcomes.h5 $(STATS_TABLES) $(DATA)/stats-summary.txt \
             $(DATA)/stats-macros.tex

# The merge and every table come from one run of dustrim-stats (a grouped
# target: one recipe makes them all).  It depends on its own config, its
# program, the shards and the sensitivity stage's runs only.  Where the Makefile provides the
# content-checked runner $(STAGE) (pipeline/stage.sh), the recipe goes
# through it, so a rebuilt but identical program does not rerun the stage.
$(STATS_OUT) &: $(BIN)/dustrim-stats $(CONF)/stats.conf $(STATS_INPUT) $(STATS_SENS)
	@mkdir -p $(DATA)
	$(if $(STAGE),$(STAGE) "$^" "$(STATS_OUT)" --) \
	  $(BIN)/dustrim-stats --config $(CONF)/stats.conf -o $(DATA)/outcomes.h5 \
	  $(if $(STATS_SENS),--sensitivity $(STATS_SENS)) $(STATS_ARGS)

.PHONY: stats
## stats: merge the collision shards, write outcomes.h5 and the section-3 tables
stats: $(STATS_OUT)

PIPELINE_OUT += $(STATS_OUT)

# ---------------------------------------------------------------------------
# The stage table's row of this file: the one description of what the stage reads
# and runs (`make stage-table` prints every row; tests/test_pipeline.sh checks
# them against the rules above and make's plans).  Columns: own configs |
# programs | other recipes (figure scripts, products) | stages read from |
# configs of other stages ("material": the file collide.conf names).
STAGE_MK := $(notdir $(lastword $(MAKEFILE_LIST)))
STAGES += stats
STAGE_ROW_stats := $(STAGE_MK) | stats.conf | dustrim-stats | - | collide sensitivity | -
