# ---------------------------------------------------------------------------
# Stand-ins made by the test-only programs (tests/prog/), for the tests and
# for looking at a stage before its real inputs exist.  Nothing of the
# pipeline asks for them unless a switch below does; everything made from
# them says "SYNTHETIC".  The Makefile reads this file before the stage
# files (pipeline/*.mk).

# The stats stage on synthetic shards: make STATS_SYNTHETIC=1 stats (or any
# product after it).  One run of dustrim-synth-shards writes every shard of
# the [synthetic] section of stats.conf into $(DATA)/synthetic/ (never into
# collisions/, so they cannot be mistaken for simulated ones); the stamp
# stands for the folder and holds the sha256 of every shard, so that the
# content check of the stats rule (pipeline/3-stats.mk) sees a change in the
# shards (an empty stamp would look the same whatever the shards hold).  Old
# shards are removed first so fewer shards leave no stale ones.  Through
# $(STAGE): a rebuilt but identical generator does not rewrite the shards.
# The figures read STATS_SYNTHETIC too (pipeline/7-figures.mk: the mark).
STATS_SYNTHETIC ?= 0
ifeq ($(STATS_SYNTHETIC),1)
STATS_INPUT := $(DATA)/synthetic/done.stamp
STATS_ARGS := $(DATA)/synthetic
STATS_SENS :=
$(DATA)/synthetic/done.stamp: $(BIN)/dustrim-synth-shards $(CONF)/stats.conf
	@mkdir -p $(@D)
	$(STAGE) "$^" "$@" -- bash -c 'rm -f $(@D)/shard-*.h5 && \
	  $(BIN)/dustrim-synth-shards --config $(CONF)/stats.conf -o $(@D) && \
	  (cd $(@D) && sha256sum shard-*.h5) > $@.tmp && mv $@.tmp $@'
endif

# The synthetic collision, rendered instead of the campaign's replay with
# make RENDER_COLLISION=$(DATA)/render/testscene.h5 render: a ballistic-
# deposition pile on the chondrule cap, a BPCA aggregate and a kinematic
# impact (grains pushed down and away, some knocked out), with the kept
# frames first_contact, mid, end and seq_000... for the animation.  Not a
# simulation: a stand-in of the right shape and sizes, marked "synthetic"
# in its root attributes.
$(DATA)/render/testscene.h5: $(BIN)/dustrim-testscene $(CONF)/testscene.conf
	@mkdir -p $(@D)
	$(STAGE) "$^" "$@" -- $(BIN)/dustrim-testscene --config $(CONF)/testscene.conf -o $@
