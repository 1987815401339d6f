# ---------------------------------------------------------------------------
# Stage forest: learn the collision outcomes with random forests (paper
# section 4, docs/forest.md).  dustrim-forest reads the merged outcome table
# of the stats stage, keeps the collisions with status 0, splits them 80/20
# with the run seed, picks the hyperparameters of five forests (the gain/loss
# classifier on class-balanced rows, the mass-change regressor of each class,
# the thickness- and porosity-change regressors) by k-fold cross-validation
# on the training part, and measures them on the test part.
#
# One run writes the models (forest.h5, read by the growth stage), the
# metrics and feature importances as a text table for gnuplot, and the
# numbers as LaTeX macros for the paper: a grouped target.  It depends on
# its program, its own config and outcomes.h5 only.  The same run draws the
# learning curve (the classifier's accuracy and the mass regressors' errors
# against the number of training collisions, with its extrapolation and the
# balance and feature checks): its table and its macros.
FOREST_OUT := $(DATA)/forest.h5 $(DATA)/tables/forest-metrics.dat $(DATA)/forest-macros.tex \
              $(DATA)/tables/forest-learning.dat $(DATA)/learning-macros.tex

$(FOREST_OUT) &: $(BIN)/dustrim-forest $(CONF)/forest.conf $(DATA)/outcomes.h5
	@mkdir -p $(DATA)/tables
	$(if $(STAGE),$(STAGE) "$^" "$(FOREST_OUT)" --) \
	  $(BIN)/dustrim-forest --config $(CONF)/forest.conf --outcomes $(DATA)/outcomes.h5 \
	    -o $(DATA)/forest.h5 --metrics $(DATA)/tables/forest-metrics.dat \
	    --macros $(DATA)/forest-macros.tex --learning $(DATA)/tables/forest-learning.dat \
	    --learning-macros $(DATA)/learning-macros.tex

# The learning curve's figure: accuracy against training collisions, with
# the extrapolation, and the mass regressors' errors.
$(FIG)/learning-curve.png $(FIG)/learning-curve.pdf &: $(DATA)/tables/forest-learning.dat \
    figures/learning-curve.gp figures/style.gp
	$(call FIG_FROM_TABLE,learning-curve)

# Input: outcomes.h5 of the stats stage (pipeline/3-stats.mk, read before
# this file).  A synthetic outcome table for trying the stage alone is
# dustrim-synth-outcomes's (tests/prog/; docs/forest.md).

.PHONY: forest
## forest: train the outcome forests, write forest.h5, metrics and macros
forest: $(FOREST_OUT)

PIPELINE_OUT += $(FOREST_OUT) $(FIG)/learning-curve.png $(FIG)/learning-curve.pdf

# ---------------------------------------------------------------------------
# The stage table's row of this file: the one description of what the stage reads
# and runs (`make stage-table` prints every row; tests/test_pipeline.sh checks
# them against the rules above and make's plans).  Columns: own configs |
# programs | other recipes (figure scripts, products) | stages read from |
# configs of other stages ("material": the file collide.conf names).
STAGE_MK := $(notdir $(lastword $(MAKEFILE_LIST)))
STAGES += forest
STAGE_ROW_forest := $(STAGE_MK) | forest.conf | dustrim-forest | learning-curve | stats | -
