# Stage 5b, grow: the rim-growth Monte Carlo (paper sec. 4, docs/growth.md).
#
# A bare chondrule sweeps up dust drawn from the projectile library with
# n(r) ~ r^-3.5; collision partners and waiting times come from the
# Gillespie method with rates sigma Delta v / V in MMSN turbulence, and each
# collision's outcome from the predictor named in grow.conf.  One rule makes
# growth.h5 and the four text tables the figures read (a grouped target: one
# run of the program writes them all, the tables last), through $(STAGE) so
# that a rebuilt but identical program or a re-saved config reruns nothing.
#
# It reads the projectile library (the dust population), the trained
# forests of the forest stage (the outcome of each collision: predictor.name
# = forest in grow.conf), its own config and the binary.
GROW_TABLES := $(addprefix $(DATA)/tables/growth-,mass.dat rate.dat velocity.dat time.dat domain.dat \
                                                 mechanism.dat)

$(DATA)/growth.h5 $(GROW_TABLES) &: $(DATA)/projectiles.h5 $(DATA)/forest.h5 $(CONF)/grow.conf \
                                   $(BIN)/dustrim-grow
	@mkdir -p $(DATA)/tables
	$(STAGE) "$^" "$(DATA)/growth.h5 $(GROW_TABLES)" -- \
	  $(BIN)/dustrim-grow --config $(CONF)/grow.conf --projectiles $(DATA)/projectiles.h5 \
	  --forest $(DATA)/forest.h5 -o $(DATA)/growth.h5 --tables $(DATA)/tables

# Figures of the stage.  Each is drawn from its table by its gnuplot script
# with the shared style, once as PNG (for people) and once as PDF (for the
# paper):
#  - growth-collisions: the paper's Fig. 13, rim mass against collision
#    number (a: all collisions, b: the first 150), mean and spread over the
#    realisations, one curve per alpha;
#  - growth-rate: the paper's Fig. 14, the mean rim mass change per collision
#    in ten bins of the collision sequence, against alpha;
#  - relative-velocity: the paper's formula against Ormel & Cuzzi 2007 for a
#    bare chondrule and dust of radius r, per alpha;
#  - growth-mechanism: what drives growth and erosion against alpha (no
#    figure of the paper's): the share of collisions the forest calls a loss,
#    with the mean impact speed on the top axis, and the mean predicted mass
#    change per gain, per loss and per collision (docs/growth.md).
$(FIG)/growth-collisions.png $(FIG)/growth-collisions.pdf &: $(DATA)/tables/growth-mass.dat \
    figures/growth-collisions.gp figures/style.gp
	$(call FIG_FROM_TABLE,growth-collisions)

$(FIG)/growth-rate.png $(FIG)/growth-rate.pdf &: $(DATA)/tables/growth-rate.dat \
    figures/growth-rate.gp figures/style.gp
	$(call FIG_FROM_TABLE,growth-rate)

$(FIG)/relative-velocity.png $(FIG)/relative-velocity.pdf &: $(DATA)/tables/growth-velocity.dat \
    figures/relative-velocity.gp figures/style.gp
	$(call FIG_FROM_TABLE,relative-velocity)

$(FIG)/growth-mechanism.png $(FIG)/growth-mechanism.pdf &: $(DATA)/tables/growth-mechanism.dat \
    figures/growth-mechanism.gp figures/style.gp
	$(call FIG_FROM_TABLE,growth-mechanism)

PIPELINE_OUT += $(DATA)/growth.h5 \
  $(foreach f,growth-collisions growth-rate relative-velocity growth-mechanism,$(FIG)/$(f).png $(FIG)/$(f).pdf)

# Stage mlclaims: the claims of the paper's learning section and conclusions
# (docs/analysis.md, "Claims of the learning and growth sections"), tested on
# the forest stage's models and test rows and on the growth runs: classifier
# accuracy, the mass regressors' errors and largest test changes, the rank
# of the impact energy among the classifier's features, and growth against
# alpha, each with a bootstrap interval, n and a verdict.  dustrim-mlclaims
# reads the outcome table (the test rows' records), forest.h5, growth.h5 and
# stats.conf (the [claims] keys: bootstrap, seed, min_n); it refuses a
# forest.h5 whose stored test metrics it cannot recompute from the outcome
# table.  One run writes the table and its macros (a grouped target).
MLCLAIMS_OUT := $(DATA)/tables/mlclaims.dat $(DATA)/mlclaims-macros.tex

$(MLCLAIMS_OUT) &: $(BIN)/dustrim-mlclaims $(CONF)/stats.conf $(DATA)/outcomes.h5 \
                   $(DATA)/forest.h5 $(DATA)/growth.h5
	@mkdir -p $(DATA)/tables
	$(STAGE) "$^" "$(MLCLAIMS_OUT)" -- \
	  $(BIN)/dustrim-mlclaims --stats $(CONF)/stats.conf --outcomes $(DATA)/outcomes.h5 \
	  --forest $(DATA)/forest.h5 --growth $(DATA)/growth.h5 \
	  --table $(DATA)/tables/mlclaims.dat --macros $(DATA)/mlclaims-macros.tex

.PHONY: mlclaims
## mlclaims: test the learning section's and conclusions' claims (tables/mlclaims.dat)
mlclaims: $(MLCLAIMS_OUT)

PIPELINE_OUT += $(MLCLAIMS_OUT)

# ---------------------------------------------------------------------------
# The stage table's rows of this file: the one description of what its stages read
# and run (`make stage-table` prints every row; tests/test_pipeline.sh checks
# them against the rules above and make's plans).  Columns: own configs |
# programs | other recipes (figure scripts, products) | stages read from |
# configs of other stages ("material": the file collide.conf names).
STAGE_MK := $(notdir $(lastword $(MAKEFILE_LIST)))
STAGES += grow
STAGE_ROW_grow := $(STAGE_MK) | grow.conf | dustrim-grow | growth-collisions growth-rate relative-velocity growth-mechanism | agg forest | -
STAGES += mlclaims
STAGE_ROW_mlclaims := $(STAGE_MK) | - | dustrim-mlclaims | - | stats forest grow | stats.conf
