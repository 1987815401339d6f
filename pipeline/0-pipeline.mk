# The pipeline entry point.  Each later pipeline/N-stage.mk appends its final
# products to PIPELINE_OUT; the Makefile defines `pipeline` after including
# every stage, so `make RUN=name pipeline` builds them all.
PIPELINE_OUT :=

# The recipe of a figure drawn from one table: figures/NAME.gp run on the
# rule's first prerequisite ($<), once for the PNG and once for the PDF,
# then both checked.  Used as $(call FIG_FROM_TABLE,NAME) by the grow and
# forest stages' figures (the section-3 figures read the whole tables
# folder instead: pipeline/7-figures.mk).
define FIG_FROM_TABLE
@mkdir -p $(FIG)
for fmt in png pdf; do gnuplot -e "in='$<'; out='$(FIG)/$(1)'; fmt='$$fmt'" \
  figures/$(1).gp || exit 1; done
$(FIGCHECK) $(FIG)/$(1).png $(FIG)/$(1).pdf
endef

# ---------------------------------------------------------------------------
# The collide stage's configs, which the pile stage (seating check), the
# campaign, the render replay and the paper read.
#
# Make reads no config itself: the number of shards, the material file and
# the cost model come from dustrim-campaign --print-make, which parses
# collide.conf and campaign.conf with the project's own parser (so
# `shards = 010` is the decimal 10, `0x64` is an error, and a missing line
# is the documented default, never a silent switch).  Its output is the
# makefile $(DATA)/collisions/collide.mk, remade whenever either config or
# the program changes (make then restarts with the new values).  Goals that
# run no stage (check, programs, clean, ...) do not read it, so they neither
# build nor write anything for a run.
COLLIDE_CONF := $(CONF)/collide.conf
CAMPAIGN_CONF := $(CONF)/campaign.conf
COLLIDE_MK := $(DATA)/collisions/collide.mk
COLLIDE_NO_RUN_GOALS := all smoke check programs tests clean distclean help docs bench stress check-cluster \
                        check-fresh install uninstall stage-table
# A config folder without the collide stage's configs (a single stage tried
# alone) has no collide stage: nothing to ask.
ifneq ($(filter-out $(COLLIDE_NO_RUN_GOALS),$(or $(MAKECMDGOALS),all)),)
ifneq ($(wildcard $(COLLIDE_CONF)),)
ifneq ($(wildcard $(CAMPAIGN_CONF)),)
include $(COLLIDE_MK)
endif
endif
endif
$(COLLIDE_MK): $(BIN)/dustrim-campaign $(COLLIDE_CONF) $(CAMPAIGN_CONF)
	@mkdir -p $(@D)
	@$(BIN)/dustrim-campaign --config $(COLLIDE_CONF) --campaign $(CAMPAIGN_CONF) --print-make \
	  > $@.tmp && mv $@.tmp $@ || { rm -f $@.tmp; exit 1; }
