# Stage pile: the library of porous dust piles (docs/piles.md).
PIPELINE_OUT += $(DATA)/piles.h5 $(DATA)/tables/piles.dat \
                $(FIG)/pile-library.png $(FIG)/pile-library.pdf

# The pile library: rim patches on the chondrule surface (a sphere of
# R_ch = 500 um), each a cylinder of radius 50 um filled by ballistic
# deposition of ice monomers with n(r) ~ r^-3.5 over 0.5-10 um.  Each pile
# uses one method (hit-and-stick bpd; rolling to two or three contacts, bam1
# and bam2; deposition of small BPCA or fluffy BCCA aggregates) and grows
# until its 95 %-mass thickness reaches its target; its porosity is measured
# in the coaxial cylinder of half the pile radius.  Together the methods span
# the paper's porosity 0.73-0.98 and thickness 10-118 um.  Reads only the
# program and this run's pile.conf; writes piles.h5 (the grains of every
# pile plus its method, seed, porosity, thickness, mass) and a text table
# with one row per pile for gnuplot, from one run (a grouped target).
# Pile k has its own random stream: same config => byte-identical outputs for
# any thread count, and adding piles never changes earlier ones.
# The collide stage seats every pile before its impact (pile.seat: each
# deposit contact brought to its adhesive equilibrium overlap); the library
# stage seats each pile the same way, with the collide stage's contact law
# and material, and fails when a grain would no longer be linked to the
# chondrule surface, so a pile that seating would break never reaches the
# campaign.  The table gets the seating's numbers per pile.
# (COLLIDE_CONF and COLLIDE_MATERIAL, the collide stage's config and the
# material file it names as dustrim-campaign resolves it: pipeline/0-pipeline.mk.)
# A config folder without collide.conf (the stage tried alone) builds the
# library without the seating check.
PILE_SEAT_CONF := $(wildcard $(COLLIDE_CONF))
$(DATA)/piles.h5 $(DATA)/tables/piles.dat &: $(BIN)/dustrim-pile $(CONF)/pile.conf \
        $(PILE_SEAT_CONF) $(if $(PILE_SEAT_CONF),$(COLLIDE_MATERIAL))
	@mkdir -p $(DATA)/tables
	$(STAGE) "$^" "$(DATA)/piles.h5 $(DATA)/tables/piles.dat" -- \
	  $(BIN)/dustrim-pile --config $(CONF)/pile.conf -o $(DATA)/piles.h5 \
	    --table $(DATA)/tables/piles.dat $(if $(PILE_SEAT_CONF),--seat-config $(COLLIDE_CONF))

# Figure: porosity against thickness, one point per pile, one colour per
# deposition method, with the paper's ranges as a dashed box.  PNG for
# people, PDF for the paper, from the table only.
$(FIG)/pile-library.png $(FIG)/pile-library.pdf &: figures/pile-library.gp figures/style.gp \
        $(DATA)/tables/piles.dat
	@mkdir -p $(FIG)
	gnuplot -e "out='$(FIG)/pile-library'; fmt='png'; table='$(DATA)/tables/piles.dat'" figures/pile-library.gp
	gnuplot -e "out='$(FIG)/pile-library'; fmt='pdf'; table='$(DATA)/tables/piles.dat'" figures/pile-library.gp
	$(FIGCHECK) $(FIG)/pile-library.png $(FIG)/pile-library.pdf

# ---------------------------------------------------------------------------
# The stage table's row of this file: the one description of what the stage reads
# and runs (`make stage-table` prints every row; tests/test_pipeline.sh checks
# them against the rules above and make's plans).  Columns: own configs |
# programs | other recipes (figure scripts, products) | stages read from |
# configs of other stages ("material": the file collide.conf names).
STAGE_MK := $(notdir $(lastword $(MAKEFILE_LIST)))
STAGES += pile
STAGE_ROW_pile := $(STAGE_MK) | pile.conf | dustrim-pile | pile-library | - | collide.conf material
