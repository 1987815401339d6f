# ---------------------------------------------------------------------------
# The campaign priced and run past one machine (docs/pipeline.md, "Cost
# estimate" and "Slurm").  Not a pipeline stage: these targets read the
# configs and the plan of the collide stage and write nothing the pipeline
# reads.  Included by the Makefile after the stage files.

# The price before the run: dustrim-cost fits nothing here; it prices every
# collision of the run with the shipped cost model (campaign.cost_model,
# pipeline/config/cost.conf) and prints the CPU hours, the fit's held-out
# error and the wall time on each of ESTIMATE_CORES cores for the run's
# shard count (or ESTIMATE_SHARDS).  Needs the run's two libraries (built if missing), runs no
# collision.
ESTIMATE_CORES ?= 2,64,512
ESTIMATE_SHARDS ?=
.PHONY: estimate fit-cost progress slurm
## estimate: predicted CPU hours and wall time on 2, 64, 512 cores (ESTIMATE_CORES), without running
estimate: $(BIN)/dustrim-cost $(COLLIDE_CONF) $(CAMPAIGN_CONF) $(DATA)/piles.h5 $(DATA)/projectiles.h5
	@$(BIN)/dustrim-cost --estimate --config $(COLLIDE_CONF) --campaign $(CAMPAIGN_CONF) \
	  --piles $(DATA)/piles.h5 --projectiles $(DATA)/projectiles.h5 --cores $(ESTIMATE_CORES) \
	  $(if $(ESTIMATE_SHARDS),--shards $(ESTIMATE_SHARDS))

# The cost after the run: the measured CPU of the run's collisions (finished
# shards and checkpoints) by decade of impact energy, and the price of the
# strata of campaign.conf at those means (issue 13, item 7; the README's
# "Cost per KE stratum").  A stratified design can be priced from an
# unstratified run's records: MEASURED_CAMPAIGN names its campaign.conf.
MEASURED_CAMPAIGN ?= $(CAMPAIGN_CONF)
.PHONY: measured-cost
## measured-cost: the run's measured CPU by KE decade, and a stratified design priced at it (MEASURED_CAMPAIGN)
measured-cost: $(BIN)/dustrim-cost
	@$(BIN)/dustrim-cost --measured --data $(DATA) --campaign $(MEASURED_CAMPAIGN)

# Refit the shipped cost model to the records of earlier runs (COST_TRAIN:
# CONFDIR:DATADIR pairs; the finished shards and the checkpoints of
# DATADIR/collisions are read).  The model file is
# committed, so that a campaign's plan depends on it and the configs only,
# never on whatever records happen to lie in data/.
COST_TRAIN ?= pipeline/config/smoke:data/smoke pipeline/config/default:data/calib-default
## fit-cost: refit pipeline/config/cost.conf to the records of COST_TRAIN (CONFDIR:DATADIR pairs)
fit-cost: $(BIN)/dustrim-cost
	$(BIN)/dustrim-cost --fit $(foreach r,$(COST_TRAIN),--train $(r)) -o pipeline/config/cost.conf

# A calibration sample of a run, for fit-cost: of the run's collisions
# predicted to take at most CALIB_MAX_S CPU seconds, every CALIB_EVERY-th by
# predicted cost (so cheap and dear ones alike), run as shard 0 of a copy of
# the run's plan into data/calib-RUN/ (the libraries are linked, not copied).
# The shipped model was fitted on the smoke run and `make RUN=default
# calibrate` (30 collisions; docs/pipeline.md lists them): make fit-cost.
CALIB_EVERY ?= 8
CALIB_MAX_S ?= 30
CALIB_DIR := data/calib-$(RUN)
.PHONY: calibrate
## calibrate: run a cost-stratified sample of the run's collisions into data/calib-RUN (for fit-cost)
calibrate: $(BIN)/dustrim-campaign $(COLLIDE_PLAN)
	@mkdir -p $(CALIB_DIR)/collisions
	ln -sf $(abspath $(DATA)/piles.h5) $(CALIB_DIR)/piles.h5
	ln -sf $(abspath $(DATA)/projectiles.h5) $(CALIB_DIR)/projectiles.h5
	head -1 $(COLLIDE_PLAN) > $(CALIB_DIR)/plan.txt.tmp
	tail -n +2 $(COLLIDE_PLAN) | sort -g -k3 | \
	  awk -v m=$(CALIB_MAX_S) -v e=$(CALIB_EVERY) '$$3 <= m && (n++ % e) == 0 {print $$1}' | \
	  sort -n > $(CALIB_DIR)/selected.txt
	awk 'NR == FNR {s[$$1] = 1; next} FNR > 1 {print $$1, ($$1 in s) ? 0 : 1, $$3, $$4}' \
	  $(CALIB_DIR)/selected.txt $(COLLIDE_PLAN) >> $(CALIB_DIR)/plan.txt.tmp
	mv $(CALIB_DIR)/plan.txt.tmp $(CALIB_DIR)/plan.txt
	OMP_NUM_THREADS=1 $(BIN)/dustrim-campaign --config $(COLLIDE_CONF) --campaign $(CAMPAIGN_CONF) \
	  --piles $(DATA)/piles.h5 --projectiles $(DATA)/projectiles.h5 --plan $(CALIB_DIR)/plan.txt \
	  --shard 0 -o $(CALIB_DIR)/collisions/shard-0.h5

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
