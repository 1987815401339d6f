#!/usr/bin/env bash
# make check-cluster (issue 17; docs/pipeline.md, "Slurm, tested"): the smoke
# campaign through a real single-node Slurm on localhost against the same
# campaign on this machine.
#  1. tests/cluster/slurm_local.sh start (installs slurm-wlm and munge with
#     apt-get when missing; root);
#  2. the single-machine run: make -j2 RUN=smoke up to outcomes.h5, in a
#     scratch folder;
#  3. make slurm RUN=smoke (DATA etc. in another scratch folder), submit.sh;
#     as soon as one array task's shard has a checkpoint with at least one
#     finished collision and no shard file, that task is cancelled
#     (scancel JOB_K), and the final job, whose dependency can no longer be
#     met, too;
#  4. submit.sh again: it submits only the killed shard, which resumes from
#     its checkpoint, then the final job (stats and every later stage);
#  5. the merged outcomes are identical to the single-machine ones apart from
#     /collisions/cpu_s and the root's provenance attributes;
#  6. the one-allocation variant (sbatch --wait srun.sh) gives them too.
# Prints ok / not ok lines (the form of tests/run.sh); exits 1 on a failure.
# Leaves Slurm running only if it was running before (DUSTRIM_SLURM_KEEP=1
# keeps it).
set -u
cd "$(dirname "$0")/../.."
n=0 fail=0
ok() { n=$((n + 1)); echo "ok $n - $1"; }
bad() { n=$((n + 1)); fail=1; echo "not ok $n - $1"; }
check() { if eval "$2"; then ok "$1"; else bad "$1"; fi; }
T=$(mktemp -d /tmp/dustrim-check-cluster.XXXXXX)
export SLURM_CONF=${DUSTRIM_SLURM_STATE:-/tmp/dustrim-slurm}/slurm.conf
started=0
finish() {
  [ "$started" = 1 ] && [ -z "${DUSTRIM_SLURM_KEEP:-}" ] && bash tests/cluster/slurm_local.sh stop
  rm -rf "$T"
}
trap finish EXIT
if sinfo -h > /dev/null 2>&1; then ok "Slurm already running"
else
  check "single-node Slurm started (slurm_local.sh)" 'bash tests/cluster/slurm_local.sh start > "$T/start.log" 2>&1' \
    || { cat "$T/start.log"; exit 1; }
  started=1
fi
make -s programs > "$T/build.log" 2>&1 || { cat "$T/build.log"; exit 1; }
M=(make --no-print-directory RUN=smoke)
L=("${M[@]}" DATA="$T/local/data" FIG="$T/local/fig" PAPER_DIR="$T/local/paper")
S=("${M[@]}" DATA="$T/slurm/data" FIG="$T/slurm/fig" PAPER_DIR="$T/slurm/paper")
check "single-machine run: make -j2 RUN=smoke outcomes.h5" '"${L[@]}" -j2 "$T/local/data/outcomes.h5" > "$T/local.log" 2>&1'
check "make slurm RUN=smoke writes array.sh, final.sh, submit.sh, srun.sh" \
  '"${S[@]}" slurm > "$T/slurm.log" 2>&1 && for f in array final submit srun; do [ -x "$T/slurm/data/slurm/$f.sh" ] || exit 1; done'
grep -h '^#SBATCH' "$T/slurm/data/slurm/array.sh" | sed 's/^/# array: /'
sub=$(bash "$T/slurm/data/slurm/submit.sh" 2>&1); echo "$sub" | sed 's/^/# /'
aid=$(sed -n 's/^array \([0-9]*\): .*/\1/p' <<< "$sub"); fid=$(sed -n 's/^final \([0-9]*\)$/\1/p' <<< "$sub")
check "submit.sh submits the array (shards 0,1) and the final job" '[ -n "$aid" ] && [ -n "$fid" ] && [[ "$sub" == *"shards 0,1"* ]]'
# Kill a task mid-shard: the first checkpoint with a finished row and no shard file.
killed=""
for _ in $(seq 600); do
  for k in 0 1; do
    p=$T/slurm/data/collisions/shard-$k.h5.part
    # more bytes than the header line: a collision's row is being or has been
    # written (check 9 sees how many were whole: "resuming after N")
    if [ -f "$p" ] && [ ! -e "${p%.part}" ] && [ "$(stat -c %s "$p")" -gt "$(head -1 "$p" | wc -c)" ]; then
      scancel "${aid}_$k" && killed=$k && break 2
    fi
  done
  sleep 0.05
done
check "array task ${aid}_$killed cancelled mid-shard (checkpoint, no shard file)" '[ -n "$killed" ]'
for _ in $(seq 600); do
  st=$(squeue -h -j "$fid" -o '%r' 2> /dev/null)
  [[ "$st" == *DependencyNeverSatisfied* ]] && scancel "$fid"
  [ -z "$(squeue -h 2> /dev/null)" ] && break
  sleep 0.2
done
other=$((1 - ${killed:-0}))
check "after the kill: shard $killed missing, its checkpoint kept; shard $other complete" \
  '[ ! -e "$T/slurm/data/collisions/shard-$killed.h5" ] && [ -f "$T/slurm/data/collisions/shard-$killed.h5.part" ] && [ -f "$T/slurm/data/collisions/shard-$other.h5" ]'
check "the final job did not run (no outcomes.h5)" '[ ! -e "$T/slurm/data/outcomes.h5" ]'
sub2=$(bash "$T/slurm/data/slurm/submit.sh" 2>&1); echo "$sub2" | sed 's/^/# /'
check "resubmission submits only shard $killed" '[[ "$sub2" == *"shards $killed"$'"'"'\n'"'"'* ]]'
for _ in $(seq 1500); do [ -z "$(squeue -h 2> /dev/null)" ] && break; sleep 0.2; done
check "the resubmitted task resumed from the checkpoint (after N >= 1 collisions)" 'grep -q "resuming after [1-9][0-9]* finished collisions" "$T/slurm/data/slurm/log/shard-$killed.log"'
grep -h 'resuming' "$T/slurm/data/slurm/log/shard-$killed.log" | sed 's/^/# /'
check "the final job ran stats and every later stage (outcomes.h5 ... paper.pdf)" \
  '[ -f "$T/slurm/data/outcomes.h5" ] && [ -f "$T/slurm/paper/paper.pdf" ] && ! grep -q "Error" "$T/slurm/data/slurm/log/final.log"'
check "Slurm outcomes identical to the single-machine run (cpu_s and provenance aside)" \
  'h5diff -q --exclude-path /collisions/cpu_s --exclude-attribute / "$T/local/data/outcomes.h5" "$T/slurm/data/outcomes.h5"'
check "the comparison can fail: without the exclusion h5diff sees the cpu_s column differ" \
  '! h5diff -q --exclude-attribute / "$T/local/data/outcomes.h5" "$T/slurm/data/outcomes.h5" > /dev/null 2>&1'
# The one-allocation variant: sbatch --wait srun.sh in a third folder.
A=("${M[@]}" DATA="$T/alloc/data" FIG="$T/alloc/fig" PAPER_DIR="$T/alloc/paper")
"${A[@]}" slurm > "$T/alloc.log" 2>&1
sbatch --wait "$T/alloc/data/slurm/srun.sh" > "$T/alloc.sbatch" 2>&1
check "srun.sh (one allocation, one make per node): the same outcomes" \
  'h5diff -q --exclude-path /collisions/cpu_s --exclude-attribute / "$T/local/data/outcomes.h5" "$T/alloc/data/outcomes.h5"'
if [ "$fail" != 0 ]; then
  for f in "$T"/slurm/data/slurm/log/*.log "$T"/alloc/data/slurm/log/*.log; do echo "# --- $f"; tail -5 "$f" | sed 's/^/# /'; done
fi
echo "# check-cluster: $n checks, $([ $fail = 0 ] && echo 0 || echo some) failed"
exit $fail
