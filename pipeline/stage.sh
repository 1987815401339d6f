#!/usr/bin/env bash
# Run one pipeline stage unless the *contents* of its inputs are unchanged.
#
#   pipeline/stage.sh "<prerequisites>" "<outputs>" -- command ...
#
# make decides by time stamps; a rebuilt program or a re-saved config with
# the same bytes would rerun the stage and everything after it.  This wrapper
# keeps, beside the first output, a record (<output>.inputs) of the sha256 of
# every prerequisite.  When make asks for the stage again and every output
# exists and the record matches, the outputs are touched (so make sees them
# up to date) and the command is skipped.  Otherwise the command runs; the
# record is written only after it succeeded.
#
# Two makes on one run (two terminals): the stage holds an advisory lock
# (flock) on "<dir>/.<first output>.stage.lock" from before the check to
# after the record is written, so a second make that asks for the same stage
# waits for the first and then finds the record matching: it skips the
# command instead of running it a second time beside the first.  The lock
# files are empty and stay (removing them would race with a waiter).
set -euo pipefail
prereqs=$1; outputs=$2; shift 2
[ "${1:-}" = "--" ] && shift
first=${outputs%% *}
record="$first.inputs"
lock="$(dirname "$first")/.$(basename "$first").stage.lock"
exec 9>>"$lock"
if ! flock -n 9; then
  echo "stage.sh: $first: another make is running this stage; waiting for it" >&2
  flock 9
fi
# Files are compared by content; a folder among the prerequisites (it exists,
# make checked its time stamp) is not compared; one that does not exist at
# all is an error, not a silent exit.
sums=$(for p in $prereqs; do
  if [ -f "$p" ]; then sha256sum "$p"
  elif [ ! -e "$p" ]; then echo "stage.sh: $first: prerequisite $p does not exist" >&2; exit 2; fi
done)
if [ -f "$record" ] && [ "$sums" = "$(cat "$record")" ]; then
  all=1
  for o in $outputs; do [ -e "$o" ] || all=0; done
  if [ "$all" = 1 ]; then
    touch $outputs
    echo "stage.sh: $first: inputs unchanged in content, not rerun"
    exit 0
  fi
fi
rm -f "$record"
"$@"
printf '%s\n' "$sums" > "$record.tmp" && mv "$record.tmp" "$record"
