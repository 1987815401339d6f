#!/usr/bin/env bash
# Hold the run folder's lock for as long as one make runs (issue 16: "an
# advisory lock per output, and per run folder for make").
#
#   pipeline/runlock.sh DATA-DIR MAKE-PID exclusive|shared
#
# The Makefile calls this while it reads its makefiles, before it looks at a
# single time stamp, for every goal that builds a run's products.  It takes
# an advisory lock (flock) on DATA-DIR/.make.lock; when another make holds it,
# it says so on stderr and waits (after a silent first second: the lock of a
# make that has just finished is let go within a tenth of a second).  Then a
# background holder keeps the lock until MAKE-PID exits, and this script
# returns: the waiting make goes on only after the first one ended, and then
# sees its outputs up to date instead of writing them a second time beside
# it (the figure and paper rules write under their own names; the stage
# locks of pipeline/stage.sh cover only the stages).
#
# A make whose goals are all campaign shards takes the lock shared: shards
# are independent (each has its stage lock and its checkpoint's lock), and
# the Slurm job array runs one make per shard on one run folder at once.
# Any other make takes it exclusive, so it waits for the shard makes, and
# they for it.  The lock file is empty and stays.
set -u
dir=$1 pid=$2 mode=${3:-exclusive}
case $mode in
  exclusive) how=-x ;;
  shared) how=-s ;;
  *) echo "runlock.sh: mode '$mode': expected exclusive or shared" >&2; exit 2 ;;
esac
mkdir -p "$dir"
lock="$dir/.make.lock"
exec 9>> "$lock" || { echo "runlock.sh: $lock: cannot open the run folder's lock" >&2; exit 2; }
if ! flock $how -w 1 9; then
  echo "runlock.sh: $dir: another make is running on this run folder (lock $lock); waiting for it to finish" >&2
  flock $how 9
fi
# The holder shares fd 9 (one open file, one lock) and lets go when make exits.
( while kill -0 "$pid" 2> /dev/null; do sleep 0.1; done ) < /dev/null > /dev/null 2>&1 &
exit 0
