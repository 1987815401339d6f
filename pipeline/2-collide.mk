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
# one record per collision, src/record.h).  Shards are independent make
# targets: `make -j2` runs two side by side; on a cluster each is one job of
# an array.  An interrupted shard keeps its finished collisions in
# shard-K.h5.part and resumes from there when make runs again.
#
# The number of shards is read from campaign.conf (campaign.shards), so it is
# written in one place only.  Each shard runs single-threaded (parallelism
# comes from running shards side by side; the results do not depend on it).
COLLIDE_CONF := $(CONF)/collide.conf
CAMPAIGN_CONF := $(CONF)/campaign.conf
conf_value = $(shell sed -n 's/^[[:space:]]*$(2)[[:space:]]*=[[:space:]]*\([^[:space:]#]*\).*/\1/p' $(1) 2>/dev/null | head -1)
NSHARDS := $(call conf_value,$(CAMPAIGN_CONF),shards)
# The material file named by model.material (none when "builtin").
# A relative path is relative to the config file's folder, as the programs
# read it (conf_resolve_path in src/conf.c).
COLLIDE_MATERIAL_VALUE := $(filter-out builtin,$(call conf_value,$(COLLIDE_CONF),material))
COLLIDE_MATERIAL := $(foreach m,$(COLLIDE_MATERIAL_VALUE),$(if $(filter /%,$(m)),$(m),$(dir $(COLLIDE_CONF))$(m)))
SHARDS := $(if $(NSHARDS),$(foreach k,$(shell seq 0 $$(( $(NSHARDS) - 1 ))),$(DATA)/collisions/shard-$(k).h5))

$(DATA)/collisions/shard-%.h5: $(BIN)/dustrim-campaign $(COLLIDE_CONF) $(CAMPAIGN_CONF) \
                               $(COLLIDE_MATERIAL) $(DATA)/piles.h5 $(DATA)/projectiles.h5
	@mkdir -p $(@D)
	OMP_NUM_THREADS=1 $(STAGE) "$^" "$@" -- $(BIN)/dustrim-campaign --config $(COLLIDE_CONF) \
	  --campaign $(CAMPAIGN_CONF) --piles $(DATA)/piles.h5 --projectiles $(DATA)/projectiles.h5 \
	  --shard $* -o $@

.PHONY: collide
## collide: run (or resume) every shard of the collision campaign
collide: $(SHARDS)
