# Stage agg: the projectile library (docs/projectiles.md).
PIPELINE_OUT += $(DATA)/projectiles.h5 $(DATA)/tables/projectiles.dat \
                $(FIG)/projectile-library.png $(FIG)/projectile-library.pdf

# The projectile library: single ice monomers and ballistic aggregates
# (BPCA, BCCA, compacted BAM1), each with its monomers relative to the centre
# of mass, mass, radius of gyration and R_sigma from the orientation-averaged
# projected area.  It depends only on the program and this run's agg.conf;
# both files come from one run (a grouped target), the table for gnuplot.
# Same config => byte-identical outputs for any thread count.
$(DATA)/projectiles.h5 $(DATA)/tables/projectiles.dat &: $(BIN)/dustrim-agg $(CONF)/agg.conf
	@mkdir -p $(DATA)/tables
	$(STAGE) "$^" "$(DATA)/projectiles.h5 $(DATA)/tables/projectiles.dat" -- \
	  $(BIN)/dustrim-agg --config $(CONF)/agg.conf -o $(DATA)/projectiles.h5 \
	    --table $(DATA)/tables/projectiles.dat

# Figure: R_sigma against mass, log-log, one colour per kind, with the two
# limiting slopes (compact spheres R ∝ m^1/3; monomer chains R ∝ m^1/2) for
# reference.  PNG for people, PDF for the paper, from the table only.
$(FIG)/projectile-library.png $(FIG)/projectile-library.pdf &: figures/projectile-library.gp \
        figures/style.gp $(DATA)/tables/projectiles.dat
	@mkdir -p $(FIG)
	gnuplot -e "out='$(FIG)/projectile-library'; fmt='png'; table='$(DATA)/tables/projectiles.dat'" figures/projectile-library.gp
	gnuplot -e "out='$(FIG)/projectile-library'; fmt='pdf'; table='$(DATA)/tables/projectiles.dat'" figures/projectile-library.gp
	$(FIGCHECK) $(FIG)/projectile-library.png $(FIG)/projectile-library.pdf

# ---------------------------------------------------------------------------
# The stage table's row of this file: the one description of what the stage reads
# and runs (`make stage-table` prints every row; tests/test_pipeline.sh checks
# them against the rules above and make's plans).  Columns: own configs |
# programs | other recipes (figure scripts, products) | stages read from |
# configs of other stages ("material": the file collide.conf names).
STAGE_MK := $(notdir $(lastword $(MAKEFILE_LIST)))
STAGES += agg
STAGE_ROW_agg := $(STAGE_MK) | agg.conf | dustrim-agg | projectile-library | - | -
