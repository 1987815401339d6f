# ---------------------------------------------------------------------------
# Stage collide: the collision campaign (docs/campaign.md).
#
# Scientifically, this is the experiment: thousands of single impacts of ice
# monomers and small aggregates into rim patches, each followed with the
# granular-mechanics engine for run.t_end of simulated time (the paper: 5 us),
# each analysed right away for what it did to the rim (displaced and lost
# grains, their range, the rim's thickness, porosity and mass before and
# after).  Collision i draws its pile, projectile, speed (log-uniform),
# incidence angle and aim point from its own random stream, so any subset
# can be rerun alone and the campaign can grow without changing earlier
# collisions.
#
# It reads the two libraries, the engine's configuration (collide.conf and
# the material file it names) and the campaign's (campaign.conf), and
# writes K shard files $(DATA)/collisions/shard-K.h5 (schema dustrim-shard:
# one record per collision, src/formats/record.h).  Shards are independent make
# targets: `make -j2` runs two side by side; on a cluster each is one job of
# an array.  An interrupted shard keeps its finished collisions in
# shard-K.h5.part and resumes from there when make runs again.
#
# COLLIDE_CONF, CAMPAIGN_CONF and the values make asks dustrim-campaign for
# (NSHARDS, SHARD_IDS, COLLIDE_MATERIAL, COST_MODEL) are set in
# pipeline/0-pipeline.mk, for every stage that reads the collide configs.
SHARDS := $(foreach k,$(SHARD_IDS),$(DATA)/collisions/shard-$(k).h5)
COLLIDE_PLAN := $(DATA)/collisions/plan.txt

# The plan: every collision priced by the cost model (src/campaign/cost.h, the file
# campaign.cost_model names) and given to a shard, longest predicted first
# onto the least loaded shard (campaign.balance = cost), so that the shards
# end together and the campaign's wall time on P cores approaches its CPU
# time / P.  Which shard runs a collision changes no outcome: collision i
# depends only on the configuration, the seed and i.
$(COLLIDE_PLAN): $(BIN)/dustrim-campaign $(COLLIDE_CONF) $(CAMPAIGN_CONF) $(COLLIDE_MATERIAL) \
                 $(COST_MODEL) $(DATA)/piles.h5 $(DATA)/projectiles.h5
	@mkdir -p $(@D)
	$(STAGE) "$^" "$@" -- $(BIN)/dustrim-campaign --make-plan --config $(COLLIDE_CONF) \
	  --campaign $(CAMPAIGN_CONF) --piles $(DATA)/piles.h5 --projectiles $(DATA)/projectiles.h5 \
	  -o $@

# Each shard runs single-threaded (parallelism comes from running shards
# side by side; the results do not depend on it).
$(DATA)/collisions/shard-%.h5: $(BIN)/dustrim-campaign $(COLLIDE_CONF) $(CAMPAIGN_CONF) \
                               $(COLLIDE_MATERIAL) $(DATA)/piles.h5 $(DATA)/projectiles.h5 \
                               $(COLLIDE_PLAN)
	@mkdir -p $(@D)
	OMP_NUM_THREADS=1 $(STAGE) "$^" "$@" -- $(BIN)/dustrim-campaign --config $(COLLIDE_CONF) \
	  --campaign $(CAMPAIGN_CONF) --piles $(DATA)/piles.h5 --projectiles $(DATA)/projectiles.h5 \
	  --plan $(COLLIDE_PLAN) --shard $* -o $@

.PHONY: collide
## collide: run (or resume) every shard of the collision campaign
collide: $(SHARDS)

# ---------------------------------------------------------------------------
# The stage table's row of this file: the one description of what the stage reads
# and runs (`make stage-table` prints every row; tests/test_pipeline.sh checks
# them against the rules above and make's plans).  Columns: own configs |
# programs | other recipes (figure scripts, products) | stages read from |
# configs of other stages ("material": the file collide.conf names).
STAGE_MK := $(notdir $(lastword $(MAKEFILE_LIST)))
STAGES += collide
STAGE_ROW_collide := $(STAGE_MK) | collide.conf campaign.conf material | dustrim-campaign | - | pile agg | -
