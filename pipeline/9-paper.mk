# ---------------------------------------------------------------------------
# Stage paper: the paper, rebuilt from the data (docs/paper.md).
#
# The text (paper/paper.tex, paper/intro-method.tex, paper/refs.bib) holds no
# number of its own: every number is a LaTeX macro written by a stage
# (stats-macros.tex by stats, forest-macros.tex by forest, mlclaims-macros.tex by
# mlclaims, tradeoff-macros.tex by tradeoff, sensitivity-macros.tex by
# sensitivity) or by
# dustrim-summary (libraries, material, engine settings, campaign cost), and
# every figure is a PDF of figures/RUN/.  The macro files are joined into
# paper/RUN/numbers.tex; pdflatex and bibtex then build paper/RUN/paper.pdf in
# a scratch folder, which is renamed into place only when the build succeeded.

# The macros no single stage owns: read from the libraries, the outcome table,
# the collide-stage configs and stats.conf (its high-energy cut, for the share
# of impacts above it under each speed law).
$(DATA)/summary-macros.tex: $(BIN)/dustrim-summary $(DATA)/piles.h5 $(DATA)/projectiles.h5 \
                            $(DATA)/outcomes.h5 $(COLLIDE_CONF) $(CAMPAIGN_CONF) $(COLLIDE_MATERIAL) \
                            $(CONF)/stats.conf
	$(STAGE) "$^" "$@" -- $(BIN)/dustrim-summary --run $(RUN) --piles $(DATA)/piles.h5 \
	  --projectiles $(DATA)/projectiles.h5 --outcomes $(DATA)/outcomes.h5 \
	  --config $(COLLIDE_CONF) --campaign $(CAMPAIGN_CONF) --stats $(CONF)/stats.conf -o $@

# Every number of the paper, in one file.
PAPER_DIR ?= paper/$(RUN)
PAPER_MACROS := $(DATA)/summary-macros.tex $(DATA)/stats-macros.tex $(DATA)/forest-macros.tex \
                $(DATA)/learning-macros.tex $(DATA)/mlclaims-macros.tex \
                $(DATA)/tradeoff-macros.tex $(DATA)/sensitivity-macros.tex
$(PAPER_DIR)/numbers.tex: $(PAPER_MACROS)
	@mkdir -p $(@D)
	cat $^ > $@.tmp && mv $@.tmp $@

# The figures the paper includes (PDF; the PNG twins are for people).
PAPER_FIGS := $(addprefix $(FIG)/,$(addsuffix .pdf,snapshot-collision snapshot-fates \
  affected-fraction affected-range monomer-vs-aggregate range-normalised rim-pre-post \
  rim-change thickness-change-map porosity-change-map lost-kept-size incidence-angle \
  relative-velocity growth-collisions growth-rate growth-mechanism learning-curve tradeoff))
PAPER_SRC := paper/paper.tex paper/intro-method.tex paper/cost.tex paper/refs.bib

# The PDF.  pdflatex runs three times around bibtex so that citations and
# references settle; -halt-on-error makes a missing macro or figure fail the
# build (and the log names it).
$(PAPER_DIR)/paper.pdf: $(PAPER_SRC) $(PAPER_DIR)/numbers.tex $(PAPER_FIGS) | $(TEX_STAMP)
	rm -rf $(PAPER_DIR)/build && mkdir -p $(PAPER_DIR)/build
	cp $(PAPER_SRC) $(PAPER_DIR)/numbers.tex $(PAPER_DIR)/build/
	echo '\newcommand{\FigDir}{$(abspath $(FIG))}' > $(PAPER_DIR)/build/figdir.tex
	cd $(PAPER_DIR)/build && { pdflatex -interaction=nonstopmode -halt-on-error paper > latex.log && \
	  bibtex paper > bibtex.log && pdflatex -interaction=nonstopmode -halt-on-error paper > latex.log && \
	  pdflatex -interaction=nonstopmode -halt-on-error paper > latex.log; } || \
	  { grep -A3 '^!' latex.log | head -20; echo "paper: see $(PAPER_DIR)/build/latex.log"; exit 1; }
	mv $(PAPER_DIR)/build/paper.pdf $@

.PHONY: paper
## paper: build paper/RUN/paper.pdf from the generated numbers and figures
paper: $(PAPER_DIR)/paper.pdf

PIPELINE_OUT += $(PAPER_DIR)/paper.pdf

# ---------------------------------------------------------------------------
# The stage table's rows of this file: the one description of what its stages read
# and run (`make stage-table` prints every row; tests/test_pipeline.sh checks
# them against the rules above and make's plans).  Columns: own configs |
# programs | other recipes (figure scripts, products) | stages read from |
# configs of other stages ("material": the file collide.conf names).
STAGE_MK := $(notdir $(lastword $(MAKEFILE_LIST)))
STAGES += summary
STAGE_ROW_summary := $(STAGE_MK) | - | dustrim-summary | - | pile agg stats | collide.conf campaign.conf material stats.conf
STAGES += numbers
STAGE_ROW_numbers := $(STAGE_MK) | - | - | numbers.tex | summary stats forest mlclaims tradeoff sensitivity | -
STAGES += paper
STAGE_ROW_paper := $(STAGE_MK) | - | - | pdflatex | numbers forest grow render figures tradeoff | -
