# ---------------------------------------------------------------------------
# The campaign priced and run past one machine (docs/pipeline.md, "Cost
# estimate" and "Slurm").  Not a pipeline stage: these targets read the
# configs and the plan of the collide stage and write nothing the pipeline
# reads.  Included by the Makefile after the stage files.

# The price before the run: dustrim-cost fits nothing here; it prices every
# collision of the run with the shipped cost model (campaign.cost_model,
# pipeline/config/cost.conf) and prints the CPU hours, the fit's held-out
# error and the wall time on each of ESTIMATE_CORES cores for the run's
# shard count.  Needs the run's two libraries (built if missing), runs no
# collision.
ESTIMATE_CORES ?= 2,64,512
.PHONY: estimate fit-cost progress slurm
## estimate: predicted CPU hours and wall time on 2, 64, 512 cores (ESTIMATE_CORES), without running
estimate: $(BIN)/dustrim-cost $(COLLIDE_CONF) $(CAMPAIGN_CONF) $(DATA)/piles.h5 $(DATA)/projectiles.h5
	@$(BIN)/dustrim-cost --estimate --config $(COLLIDE_CONF) --campaign $(CAMPAIGN_CONF) \
	  --piles $(DATA)/piles.h5 --projectiles $(DATA)/projectiles.h5 --cores $(ESTIMATE_CORES)

# Refit the shipped cost model to the records of finished runs (COST_TRAIN:
# run names whose data/RUN/collisions/shard-*.h5 exist).  The model file is
# committed, so that a campaign's plan depends on it and the configs only,
# never on whatever records happen to lie in data/.
COST_TRAIN ?= smoke
## fit-cost: refit pipeline/config/cost.conf to the records of COST_TRAIN runs (default smoke)
fit-cost: $(BIN)/dustrim-cost
	$(BIN)/dustrim-cost --fit $(foreach r,$(COST_TRAIN),--train pipeline/config/$(r):data/$(r)) \
	  -o pipeline/config/cost.conf

# One line for the whole campaign: finished shards and checkpoints, the
# share of the predicted CPU done and a cost-weighted ETA on JOBS cores.
## progress: one time-stamped line for the whole campaign (all shards, checkpoints included)
progress: $(BIN)/dustrim-cost $(COLLIDE_PLAN)
	@$(BIN)/dustrim-cost --status --campaign $(CAMPAIGN_CONF) --plan $(COLLIDE_PLAN) \
	  --data $(DATA) --cores $(JOBS)

# Slurm: the resources come from the [cluster] section of the run's
# cluster.conf and, for the time limits, from the plan's predicted shard
# costs, both printed by dustrim-cost --print-slurm; pipeline/slurm.sh
# writes the job array, the final job, the (re)submission script and the
# one-allocation srun variant into $(DATA)/slurm/.
CLUSTER_CONF := $(CONF)/cluster.conf
SLURM_DIR := $(DATA)/slurm
$(SLURM_DIR)/resources.sh: $(BIN)/dustrim-cost $(CAMPAIGN_CONF) $(CLUSTER_CONF) $(COLLIDE_PLAN)
	@mkdir -p $(@D)
	$(BIN)/dustrim-cost --print-slurm --campaign $(CAMPAIGN_CONF) --plan $(COLLIDE_PLAN) \
	  --cluster $(CLUSTER_CONF) > $@.tmp && mv $@.tmp $@ || { rm -f $@.tmp; exit 1; }
## slurm: write the Slurm job array, final job, submit.sh and srun.sh into data/RUN/slurm/
slurm: $(SLURM_DIR)/resources.sh pipeline/slurm.sh
	@pipeline/slurm.sh $(SLURM_DIR) $(SLURM_DIR)/resources.sh -- RUN=$(RUN) CONF=$(CONF) \
	  DATA=$(DATA) FIG=$(FIG) PAPER_DIR=$(PAPER_DIR)
