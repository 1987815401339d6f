#!/usr/bin/env bash
# Write the Slurm scripts of a campaign (make slurm; docs/pipeline.md, "Slurm").
#
#   pipeline/slurm.sh OUTDIR RESOURCES -- MAKE-ARGUMENTS...
#
# RESOURCES is the output of dustrim-cost --print-slurm (shell assignments
# of the [cluster] section of cluster.conf and the time limits from the
# campaign's plan); the make arguments (RUN=..., and CONF=/DATA=/... when
# overridden) are what every job passes to make, so a job builds exactly what
# `make` would here.  Written into OUTDIR:
#   array.sh   the job array: task K makes $DATA/collisions/shard-K.h5 (a
#              shard resumes from its checkpoint shard-K.h5.part);
#   final.sh   the job that makes stats and every later stage (`pipeline`);
#   submit.sh  submits the array for the shards that are missing, incomplete
#              or out of date (make -q), and final.sh after it (afterok):
#              the same command submits a campaign and resubmits a failed one;
#   srun.sh    the one-allocation variant: SLURM_NODES nodes, one make per
#              node over disjoint shard sets (shard K on node K mod nodes),
#              then the later stages.
# Every file is written to a temporary name and renamed.
set -euo pipefail
out=$1; res=$2; shift 2
[ "${1:-}" = "--" ] && shift
[ -n "$out" ] && [ -f "$res" ] || { echo "slurm.sh: usage: slurm.sh OUTDIR RESOURCES -- MAKE-ARGS" >&2; exit 2; }
# shellcheck disable=SC1090
. "$res"
repo=$(pwd)
data=""
for a in "$@"; do case $a in DATA=*) data=${a#DATA=};; esac; done
[ -n "$data" ] || { echo "slurm.sh: the make arguments must name DATA=" >&2; exit 2; }
# (targets keep DATA as make sees it: the jobs run make in the repository)
case $out in /*) ;; *) out=$repo/$out;; esac
mkdir -p "$out/log"
margs=$(printf ' %q' "$@")
opt() { [ -n "$2" ] && echo "#SBATCH --$1=$2"; return 0; }
name=dustrim-$(for a in "$@"; do case $a in RUN=*) echo "${a#RUN=}";; esac; done)

write() { # write FILE: stdin to FILE via a temporary name, executable
  cat > "$1.tmp" && chmod +x "$1.tmp" && mv "$1.tmp" "$1"; }

write "$out/array.sh" <<EOF
#!/usr/bin/env bash
# The collision campaign as a job array (written by make slurm): task K
# makes shard K, resuming from its checkpoint.  Submit through submit.sh.
#SBATCH --job-name=$name-collide
$(opt partition "$SLURM_PARTITION")
$(opt account "$SLURM_ACCOUNT")
#SBATCH --time=$SLURM_TIME
#SBATCH --mem=$SLURM_MEM
#SBATCH --cpus-per-task=$SLURM_CPUS
#SBATCH --ntasks=1
#SBATCH --output=$out/log/shard-%a.log
set -euo pipefail
cd $(printf '%q' "$repo")
exec make --no-print-directory$margs \\
  $(printf '%q' "$data")/collisions/shard-\$SLURM_ARRAY_TASK_ID.h5
EOF

write "$out/final.sh" <<EOF
#!/usr/bin/env bash
# Stats and every later stage, once the array has finished (written by make
# slurm; submit.sh makes it depend on the array with afterok).
#SBATCH --job-name=$name-final
$(opt partition "$SLURM_PARTITION")
$(opt account "$SLURM_ACCOUNT")
#SBATCH --time=$SLURM_FINAL_TIME
#SBATCH --mem=$SLURM_MEM
#SBATCH --cpus-per-task=$SLURM_CPUS
#SBATCH --ntasks=1
#SBATCH --output=$out/log/final.log
set -euo pipefail
cd $(printf '%q' "$repo")
exec make --no-print-directory$margs -j\$SLURM_CPUS_PER_TASK pipeline
EOF

write "$out/submit.sh" <<EOF
#!/usr/bin/env bash
# Submit the campaign, or resubmit what is left of it (written by make slurm):
# the shards that make would still have to make (missing, interrupted or out
# of date) as one array, then final.sh after it.  Prints the job ids.
set -euo pipefail
cd $(printf '%q' "$repo")
left=()
for ((k = 0; k < $NSHARDS; k++)); do
  make -q --no-print-directory$margs $(printf '%q' "$data")/collisions/shard-\$k.h5 2> /dev/null || left+=("\$k")
done
dep=()
if [ \${#left[@]} -gt 0 ]; then
  list=\$(IFS=,; echo "\${left[*]}")
  aid=\$(sbatch --parsable --array="\$list" $(printf '%q' "$out")/array.sh)
  aid=\${aid%%;*}
  dep=(--dependency=afterok:\$aid)
  echo "array \$aid: shards \$list"
else
  echo "array: every shard is complete"
fi
fid=\$(sbatch --parsable "\${dep[@]}" $(printf '%q' "$out")/final.sh)
echo "final \${fid%%;*}"
EOF

write "$out/srun.sh" <<EOF
#!/usr/bin/env bash
# The one-allocation variant (written by make slurm): one make per node over
# disjoint shard sets (shard K on the node K mod SLURM_NTASKS), then the later
# stages.  Submit with: sbatch $out/srun.sh
#SBATCH --job-name=$name-alloc
$(opt partition "$SLURM_PARTITION")
$(opt account "$SLURM_ACCOUNT")
#SBATCH --nodes=$SLURM_NODES
#SBATCH --ntasks-per-node=1
#SBATCH --cpus-per-task=$SLURM_CPUS
#SBATCH --time=$SLURM_ALLOC_TIME
#SBATCH --output=$out/log/srun.log
set -euo pipefail
cd $(printf '%q' "$repo")
srun --ntasks=\$SLURM_NTASKS bash -c 'set -e; s=(); for ((k = SLURM_PROCID; k < $NSHARDS; k += SLURM_NTASKS)); do
  s+=($(printf '%q' "$data")/collisions/shard-\$k.h5); done
  [ \${#s[@]} -eq 0 ] || exec make --no-print-directory$margs -j\$SLURM_CPUS_PER_TASK "\${s[@]}"'
make --no-print-directory$margs -j\$SLURM_CPUS_PER_TASK pipeline
EOF
echo "slurm.sh: wrote $out/{array,final,submit,srun}.sh ($NSHARDS shards, $SLURM_TIME per task); submit with: bash $out/submit.sh"
