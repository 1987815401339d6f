# ---------------------------------------------------------------------------
# Stage sensitivity: which of the paper's claims survive a change of the
# contact law's poorly constrained constants (issue 13, item 5;
# docs/analysis.md, "Model sensitivity").
#
# The reference set of the trade-off stage (tradeoff.conf's [select]: the
# same piles, projectiles, speeds, angle and seed; run.cases may keep only
# its grid or its high-KE part) is run at the campaign's own settings
# (collide.conf and its material, plus sensitivity.conf's run.common) once
# unchanged, the base, and once per variant of sensitivity.conf ("name:
# key=value key*=factor ...": the damping constant A and the friction
# regularisation eta, each halved and doubled).  Every run is analysed like
# a campaign collision (campaign.conf's outcome thresholds).  The trade-off's
# own default runs are not reused as the base: they stop at the trade-off's
# select.common run.t_end (1 us), while the claims are computed from
# collisions run to collide.conf's t_end.  Finished runs are kept in
# $(DATA)/sensitivity-cache.h5 (the trade-off's cache format), keyed by their
# resolved configuration and case, so that adding a variant runs only it.
#
# It reads its program, sensitivity.conf, tradeoff.conf, collide.conf and
# the material it names, campaign.conf and the two libraries; it writes
# sensitivity.h5 (schema dustrim-sensitivity v1), a table of the runs and
# the macros of their cost: a grouped target.  The stats stage
# (pipeline/3-stats.mk) reads sensitivity.h5 and judges every claim under
# every variant (claims.dat's columns 28..).  Collisions run in parallel
# over OpenMP threads, one collision per thread.
SENS_CONF := $(CONF)/sensitivity.conf
SENS_OUT := $(DATA)/sensitivity.h5 $(DATA)/tables/sensitivity-runs.dat \
            $(DATA)/sensitivity-macros.tex

$(SENS_OUT) &: $(BIN)/dustrim-sensitivity $(SENS_CONF) $(CONF)/tradeoff.conf $(COLLIDE_CONF) \
               $(COLLIDE_MATERIAL) $(CAMPAIGN_CONF) $(DATA)/piles.h5 $(DATA)/projectiles.h5
	@mkdir -p $(DATA)/tables
	$(STAGE) "$^" "$(SENS_OUT)" -- $(BIN)/dustrim-sensitivity --config $(SENS_CONF) \
	  --tradeoff $(CONF)/tradeoff.conf --collide $(COLLIDE_CONF) --campaign $(CAMPAIGN_CONF) \
	  --piles $(DATA)/piles.h5 --projectiles $(DATA)/projectiles.h5 -o $(DATA)/sensitivity.h5 \
	  --runs $(DATA)/tables/sensitivity-runs.dat --macros $(DATA)/sensitivity-macros.tex \
	  --cache $(DATA)/sensitivity-cache.h5

.PHONY: sensitivity
## sensitivity: run the reference set under each model variant (sensitivity.h5)
sensitivity: $(SENS_OUT)

PIPELINE_OUT += $(SENS_OUT)

# ---------------------------------------------------------------------------
# The stage table's row of this file: the one description of what the stage reads
# and runs (`make stage-table` prints every row; tests/test_pipeline.sh checks
# them against the rules above and make's plans).  Columns: own configs |
# programs | other recipes (figure scripts, products) | stages read from |
# configs of other stages ("material": the file collide.conf names).
STAGE_MK := $(notdir $(lastword $(MAKEFILE_LIST)))
STAGES += sensitivity
STAGE_ROW_sensitivity := $(STAGE_MK) | sensitivity.conf | dustrim-sensitivity | - | pile agg | tradeoff.conf collide.conf campaign.conf material
