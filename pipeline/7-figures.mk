# ---------------------------------------------------------------------------
# Figures of the paper's section 3 (its Figs. 3-12: Figs. 1-2 are collision renders), one gnuplot script each,
# named by what it shows.  Every script loads figures/style.gp and reads the
# tables of the stats stage from $(DATA)/tables; it is run twice, once for
# the PNG (for people) and once for the PDF (for the paper).  While the
# stats stage runs on synthetic shards (STATS_SYNTHETIC, pipeline/3-stats.mk)
# every figure carries a large "SYNTHETIC DATA" mark.
SECTION3_FIGS := affected-fraction affected-range monomer-vs-aggregate range-normalised \
                 rim-pre-post rim-change thickness-change-map porosity-change-map \
                 lost-kept-size incidence-angle
SECTION3_PNG := $(patsubst %,$(FIG)/%.png,$(SECTION3_FIGS))
SECTION3_PDF := $(patsubst %,$(FIG)/%.pdf,$(SECTION3_FIGS))
FIG_GNUPLOT_VARS = tables='$(DATA)/tables'; synthetic=$(STATS_SYNTHETIC)

# Which tables each figure reads (Fig. numbers of the paper).
S3_TAB := $(DATA)/tables
$(FIG)/affected-fraction.png $(FIG)/affected-fraction.pdf: $(S3_TAB)/affected.dat          # Fig. 3
$(FIG)/affected-range.png $(FIG)/affected-range.pdf: $(S3_TAB)/range.dat                    # Fig. 4
$(FIG)/monomer-vs-aggregate.png $(FIG)/monomer-vs-aggregate.pdf: $(S3_TAB)/monomer-aggregate.dat # Fig. 5
$(FIG)/range-normalised.png $(FIG)/range-normalised.pdf: $(S3_TAB)/range-normalised.dat     # Fig. 6
$(FIG)/rim-pre-post.png $(FIG)/rim-pre-post.pdf: $(S3_TAB)/rim-points.dat                   # Fig. 7
$(FIG)/rim-change.png $(FIG)/rim-change.pdf: $(S3_TAB)/rim-change.dat $(S3_TAB)/rim-points.dat   # Fig. 8
$(FIG)/lost-kept-size.png $(FIG)/lost-kept-size.pdf: $(S3_TAB)/lost-kept-size.dat           # Fig. 9
$(FIG)/thickness-change-map.png $(FIG)/thickness-change-map.pdf: figures/change-map.gp \
    $(S3_TAB)/map-ke-porosity.dat $(S3_TAB)/map-ke-thickness.dat                                 # Fig. 10
$(FIG)/porosity-change-map.png $(FIG)/porosity-change-map.pdf: figures/change-map.gp \
    $(S3_TAB)/map-ke-porosity.dat $(S3_TAB)/map-ke-thickness.dat                                 # Fig. 11
$(FIG)/incidence-angle.png $(FIG)/incidence-angle.pdf: $(S3_TAB)/incidence-angle.dat        # Fig. 12

# The PNG of a figure: its script, the shared style and its tables (above).
$(SECTION3_PNG): $(FIG)/%.png: figures/%.gp figures/style.gp
	@mkdir -p $(@D)
	gnuplot -e "out='$(FIG)/$*'; fmt='png'; $(FIG_GNUPLOT_VARS)" figures/$*.gp
	$(FIGCHECK) $@

# The PDF of a figure, from the same script.
$(SECTION3_PDF): $(FIG)/%.pdf: figures/%.gp figures/style.gp
	@mkdir -p $(@D)
	gnuplot -e "out='$(FIG)/$*'; fmt='pdf'; $(FIG_GNUPLOT_VARS)" figures/$*.gp
	$(FIGCHECK) $@

.PHONY: figures-section3
## figures-section3: the paper's Figs. 3-12 (PNG and PDF) from the stats tables
figures-section3: $(SECTION3_PNG) $(SECTION3_PDF)

PIPELINE_OUT += $(SECTION3_PNG) $(SECTION3_PDF)

# ---------------------------------------------------------------------------
# The stage table's row of this file: the one description of what the stage reads
# and runs (`make stage-table` prints every row; tests/test_pipeline.sh checks
# them against the rules above and make's plans).  Columns: own configs |
# programs | other recipes (figure scripts, products) | stages read from |
# configs of other stages ("material": the file collide.conf names).
STAGE_MK := $(notdir $(lastword $(MAKEFILE_LIST)))
STAGES += figures
STAGE_ROW_figures := $(STAGE_MK) | - | - | affected-fraction affected-range monomer-vs-aggregate range-normalised rim-pre-post rim-change thickness-change-map porosity-change-map lost-kept-size incidence-angle | stats | -
