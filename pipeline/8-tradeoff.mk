# ---------------------------------------------------------------------------
# Stage tradeoff: speed against accuracy (issue 7, docs/tradeoff.md).
#
# The campaign runs thousands of collisions; what each costs is set by the
# engine's knobs (timestep factor, neighbour skin, stiffness, simulated time,
# and any shortcut the engine gains later).  This stage measures the trade:
# a small reference set of collisions, chosen deterministically from the two
# libraries (piles by porosity and thickness quantile, monomers and
# aggregates by mass quantile, speeds log-spaced over the campaign's range),
# is run once at reference accuracy (collide.conf plus tradeoff.conf's
# reference --set list: a four times smaller timestep factor, no shortcuts)
# and once at every named setting of tradeoff.conf (each a list of --set
# assignments on top of collide.conf; "default" is collide.conf itself).
# Every run is analysed like a campaign collision; the stage reports, per
# setting, the cost (CPU seconds, particle-steps) and the error of every
# outcome against the reference, per collision and as campaign-weighted
# means in bins of impact energy, and marks the Pareto front.
#
# It reads its program, tradeoff.conf, the run's collide.conf and the
# material it names, campaign.conf (speed range, monomer share, outcome
# thresholds) and the two libraries.  It writes tradeoff.h5 (schema
# dustrim-tradeoff v1), the table of the figure and LaTeX macros for the
# paper's cost section: a grouped target.  The reference runs are also kept
# in $(DATA)/tradeoff-reference.h5, keyed by configuration and collision, so
# that adding a setting reruns the new setting only.  Collisions run in
# parallel over OpenMP threads, one collision per thread (outcomes do not
# depend on the thread count; CPU seconds are per thread).
TRADEOFF_CONF := $(CONF)/tradeoff.conf
TRADEOFF_OUT := $(DATA)/tradeoff.h5 $(DATA)/tables/tradeoff.dat $(DATA)/tradeoff-macros.tex

$(TRADEOFF_OUT) &: $(BIN)/dustrim-tradeoff $(TRADEOFF_CONF) $(COLLIDE_CONF) $(COLLIDE_MATERIAL) \
                   $(CAMPAIGN_CONF) $(DATA)/piles.h5 $(DATA)/projectiles.h5
	@mkdir -p $(DATA)/tables
	$(STAGE) "$^" "$(TRADEOFF_OUT)" -- $(BIN)/dustrim-tradeoff --config $(TRADEOFF_CONF) \
	  --collide $(COLLIDE_CONF) --campaign $(CAMPAIGN_CONF) --piles $(DATA)/piles.h5 \
	  --projectiles $(DATA)/projectiles.h5 -o $(DATA)/tradeoff.h5 \
	  --table $(DATA)/tables/tradeoff.dat --macros $(DATA)/tradeoff-macros.tex \
	  --cache $(DATA)/tradeoff-reference.h5

# The figure: error against cost, one point per setting, the Pareto front
# joined and marked; PNG for people and PDF for the paper from one script
# (figures/tradeoff.gp, which loads figures/style.gp).
TRADEOFF_FIGS := $(FIG)/tradeoff.png $(FIG)/tradeoff.pdf
$(FIG)/tradeoff.png $(FIG)/tradeoff.pdf: $(FIG)/tradeoff.%: figures/tradeoff.gp figures/style.gp \
                                         $(DATA)/tables/tradeoff.dat
	@mkdir -p $(@D)
	gnuplot -e "out='$(FIG)/tradeoff'; fmt='$*'; table='$(DATA)/tables/tradeoff.dat'" \
	  figures/tradeoff.gp
	$(FIGCHECK) $@

.PHONY: tradeoff
## tradeoff: measure speed against accuracy (tradeoff.h5, table, macros, figure)
tradeoff: $(TRADEOFF_OUT) $(TRADEOFF_FIGS)

PIPELINE_OUT += $(TRADEOFF_OUT) $(TRADEOFF_FIGS)

# ---------------------------------------------------------------------------
# The stage table's row of this file: the one description of what the stage reads
# and runs (`make stage-table` prints every row; tests/test_pipeline.sh checks
# them against the rules above and make's plans).  Columns: own configs |
# programs | other recipes (figure scripts, products) | stages read from |
# configs of other stages ("material": the file collide.conf names).
STAGE_MK := $(notdir $(lastword $(MAKEFILE_LIST)))
STAGES += tradeoff
STAGE_ROW_tradeoff := $(STAGE_MK) | tradeoff.conf | dustrim-tradeoff | tradeoff | pile agg | collide.conf campaign.conf material
