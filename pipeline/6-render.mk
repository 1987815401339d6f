# ---------------------------------------------------------------------------
# Stage render: pictures of one collision (docs/render.md).
#
# The paper shows one collision twice: Fig. 1 as snapshots from the side and
# from above at first contact, mid-collision and the end (the projectile in
# purple), and Fig. 2 as the end state coloured by what happened to each rim
# grain (lost, displaced, undisturbed).  dustrim-render draws the bare panels
# off-screen with OpenGL (OSMesa, sphere impostors, 4x multisampling); gnuplot
# adds panel letters and the scale bar in micrometres and writes PNG and PDF.
# The same collision is also written as a PNG frame sequence for animations.
#
# Only render.conf (and testscene.conf when the synthetic scene, tests/synthetic.mk, is rendered)
# feeds this stage: editing colours or resolution reruns nothing upstream.
PIPELINE_OUT += $(FIG)/snapshot-collision.png $(FIG)/snapshot-collision.pdf \
                $(FIG)/snapshot-fates.png $(FIG)/snapshot-fates.pdf $(FIG)/anim/frames.txt

RENDER_DIR := $(DATA)/render

# Which collision is rendered: the campaign collision that render.conf's
# [select] section picks from the outcome table (by index, or the one
# closest in log KE to a given energy).  The collide stage keeps no grain
# states, so the chosen collision is replayed with dustrim-collide --frames N
# (the named frames and N evenly spaced ones for the animation):
# dustrim-campaign --print-args prints the exact inputs the campaign drew
# for it, and the same configuration gives the same collision.  The replay
# goes through $(STAGE): when a new render.conf selects the same collision,
# nothing is re-simulated.  RENDER_COLLISION=$(RENDER_DIR)/testscene.h5
# renders the synthetic test scene instead (no campaign needed; tests/synthetic.mk).
RENDER_COLLISION ?= $(RENDER_DIR)/collision.h5

$(RENDER_DIR)/selected.txt: $(BIN)/dustrim-render $(CONF)/render.conf $(DATA)/outcomes.h5
	@mkdir -p $(@D)
	$(STAGE) "$^" "$@" -- sh -c '$(BIN)/dustrim-render --select $(DATA)/outcomes.h5 \
	  --config $(CONF)/render.conf > $@.tmp && mv $@.tmp $@'

$(RENDER_DIR)/collision.h5: $(RENDER_DIR)/selected.txt $(RENDER_DIR)/sequence.txt \
        $(BIN)/dustrim-campaign $(BIN)/dustrim-collide \
        $(COLLIDE_CONF) $(COLLIDE_MATERIAL) $(CAMPAIGN_CONF) $(DATA)/piles.h5 $(DATA)/projectiles.h5
	$(STAGE) "$^" "$@" -- sh -c 'args=$$($(BIN)/dustrim-campaign --config $(COLLIDE_CONF) \
	    --campaign $(CAMPAIGN_CONF) --piles $(DATA)/piles.h5 --projectiles $(DATA)/projectiles.h5 \
	    --print-args $$(cat $(RENDER_DIR)/selected.txt)) && \
	  $(BIN)/dustrim-collide --config $(COLLIDE_CONF) --campaign $(CAMPAIGN_CONF) \
	    --piles $(DATA)/piles.h5 --projectiles $(DATA)/projectiles.h5 $$args --frames $$(cat $(RENDER_DIR)/sequence.txt) -o $@'

# How many evenly spaced animation frames the replay keeps: render.conf's
# frames.sequence_count, printed by dustrim-render into sequence.txt through
# $(STAGE), so that editing colours or the resolution rewrites the same
# number and the replay (content-checked) re-simulates nothing.
$(RENDER_DIR)/sequence.txt: $(BIN)/dustrim-render $(CONF)/render.conf
	@mkdir -p $(@D)
	$(STAGE) "$^" "$@" -- sh -c '$(BIN)/dustrim-render --print-sequence-count \
	  --config $(CONF)/render.conf > $@.tmp && mv $@.tmp $@'

# The bare panels of Figs. 1 and 2: panel-a..f.png (side views a-c, top
# views d-f of frames.snapshots), fate-a.png (the outcome analysis's
# classes, the record's, with campaign.conf's thresholds: lost = connected
# to the surface through touching grains at first contact and no longer,
# displaced = moved by > 1 % of its distance to the chondrule centre) and
# fate-b.png (displaced grains removed).  panels.gp, written last, carries the pixel
# size, scale-bar length, colours and counts for the gnuplot scripts.  One
# run writes them all (a grouped target), through $(STAGE) (its record
# beside panels.gp).
RENDER_PANELS := $(addprefix $(RENDER_DIR)/panels/,panels.gp panel-a.png panel-b.png \
                   panel-c.png panel-d.png panel-e.png panel-f.png fate-a.png fate-b.png)
$(RENDER_PANELS) &: $(BIN)/dustrim-render $(CONF)/render.conf $(CAMPAIGN_CONF) \
        $(RENDER_COLLISION)
	@mkdir -p $(RENDER_DIR)/panels
	$(STAGE) "$^" "$(RENDER_PANELS)" -- \
	  $(BIN)/dustrim-render --config $(CONF)/render.conf --campaign $(CAMPAIGN_CONF) \
	    -o $(RENDER_DIR)/panels $(RENDER_COLLISION)

# Fig. 1: six panels in two rows, letters (a)-(f), a scale bar in each.
$(FIG)/snapshot-collision.png $(FIG)/snapshot-collision.pdf &: figures/snapshots.gp \
        figures/style.gp $(RENDER_DIR)/panels/panels.gp
	@mkdir -p $(FIG)
	gnuplot -e "dir='$(RENDER_DIR)/panels'; out='$(FIG)/snapshot-collision'; fmt='png'" figures/snapshots.gp
	gnuplot -e "dir='$(RENDER_DIR)/panels'; out='$(FIG)/snapshot-collision'; fmt='pdf'" figures/snapshots.gp
	$(FIGCHECK) $(FIG)/snapshot-collision.png $(FIG)/snapshot-collision.pdf

# Fig. 2: the fate panels side by side with a legend of the grain counts.
$(FIG)/snapshot-fates.png $(FIG)/snapshot-fates.pdf &: figures/fates.gp figures/style.gp \
        $(RENDER_DIR)/panels/panels.gp
	@mkdir -p $(FIG)
	gnuplot -e "dir='$(RENDER_DIR)/panels'; out='$(FIG)/snapshot-fates'; fmt='png'" figures/fates.gp
	gnuplot -e "dir='$(RENDER_DIR)/panels'; out='$(FIG)/snapshot-fates'; fmt='pdf'" figures/fates.gp
	$(FIGCHECK) $(FIG)/snapshot-fates.png $(FIG)/snapshot-fates.pdf

# The animation: one side-view PNG per stored frame whose name starts with
# frames.sequence_prefix, in time order (frame-0000.png ...); frames.txt,
# written last, lists them with their times.  Old frames are removed first
# so a shorter sequence leaves no stale ones (inside the $(STAGE) command,
# so that a skipped stage keeps its frames).
$(FIG)/anim/frames.txt: $(BIN)/dustrim-render $(CONF)/render.conf $(RENDER_COLLISION)
	@mkdir -p $(@D)
	$(STAGE) "$^" "$@" -- bash -c 'rm -f $(@D)/frame-*.png && \
	  $(BIN)/dustrim-render --sequence --config $(CONF)/render.conf -o $(@D) $(RENDER_COLLISION)'

# A video of the frames, only where a Debian encoder (ffmpeg) is installed;
# without one the PNG frames are the product.  Ten frames per second.
RENDER_FFMPEG := $(shell command -v ffmpeg 2>/dev/null)
ifneq ($(RENDER_FFMPEG),)
PIPELINE_OUT += $(FIG)/anim/collision.mp4
$(FIG)/anim/collision.mp4: $(FIG)/anim/frames.txt
	$(RENDER_FFMPEG) -loglevel error -y -framerate 10 -i $(@D)/frame-%04d.png \
	    -pix_fmt yuv420p -vf "scale=trunc(iw/2)*2:trunc(ih/2)*2" $@.tmp.mp4 && mv $@.tmp.mp4 $@
endif

# Exports for OVITO and ParaView (not part of `pipeline`): the end frame and
# the animation's time series (XDMF temporal collection over one HDF5 file,
# a multi-frame LAMMPS dump with ITEM: TIME):
#   make RUN=default render-export  ->  $(RENDER_DIR)/export/end.{h5,xdmf,dump}
#                                       $(RENDER_DIR)/export/series.{h5,xdmf,dump}
.PHONY: render render-export
## render: the collision snapshots (Figs. 1, 2) and the animation frames of this RUN
render: $(FIG)/snapshot-collision.png $(FIG)/snapshot-collision.pdf $(FIG)/snapshot-fates.png \
        $(FIG)/snapshot-fates.pdf $(FIG)/anim/frames.txt
## render-export: the rendered collision's end frame and its time series as XDMF + HDF5 and LAMMPS dumps
render-export: $(RENDER_DIR)/export/end.dump $(RENDER_DIR)/export/series.dump
RENDER_EXPORT := $(addprefix $(RENDER_DIR)/export/end.,dump h5 xdmf)
$(RENDER_EXPORT) &: $(BIN)/dustrim-export $(CAMPAIGN_CONF) $(RENDER_COLLISION)
	@mkdir -p $(RENDER_DIR)/export
	$(STAGE) "$^" "$(RENDER_EXPORT)" -- \
	  $(BIN)/dustrim-export --set export.frame=end --campaign $(CAMPAIGN_CONF) \
	    -o $(RENDER_DIR)/export/end $(RENDER_COLLISION)
RENDER_SERIES := $(addprefix $(RENDER_DIR)/export/series.,dump h5 xdmf)
$(RENDER_SERIES) &: $(BIN)/dustrim-export $(RENDER_COLLISION) $(CAMPAIGN_CONF)
	@mkdir -p $(RENDER_DIR)/export
	$(STAGE) "$^" "$(RENDER_SERIES)" -- \
	  $(BIN)/dustrim-export --set export.series=seq_ --campaign $(CAMPAIGN_CONF) -o $(RENDER_DIR)/export/series $(RENDER_COLLISION)

# ---------------------------------------------------------------------------
# The stage table's row of this file: the one description of what the stage reads
# and runs (`make stage-table` prints every row; tests/test_pipeline.sh checks
# them against the rules above and make's plans).  Columns: own configs |
# programs | other recipes (figure scripts, products) | stages read from |
# configs of other stages ("material": the file collide.conf names).
STAGE_MK := $(notdir $(lastword $(MAKEFILE_LIST)))
STAGES += render
STAGE_ROW_render := $(STAGE_MK) | render.conf | dustrim-render dustrim-collide | snapshots fates | stats pile agg | collide.conf campaign.conf material
