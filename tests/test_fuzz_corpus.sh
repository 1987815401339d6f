#!/usr/bin/env bash
# Replays the committed fuzz corpus (tests/fuzz/corpus/NAME) through the fuzz
# harnesses built without libFuzzer (build/fuzz/replay-NAME, made by make
# check): every input, valid or hostile, must load or be refused with a
# one-line error; a crash or an abort (the harness's own check) fails.
# make fuzz grows the corpus (build/fuzz/corpus-NAME); inputs worth keeping,
# and every crash found, are copied here.
set -u
cd "$(dirname "$0")/.."
fail=0
for h in conf h5; do
  r=build/fuzz/replay-$h
  files=(tests/fuzz/corpus/$h/*)
  if [ ! -x "$r" ]; then echo "not ok - $r not built (make check builds it)"; fail=1; continue; fi
  if [ ${#files[@]} -lt 5 ]; then echo "not ok - tests/fuzz/corpus/$h: too few inputs"; fail=1; fi
  "$r" "${files[@]}" > build/fuzz/replay-$h.out 2>&1 || fail=1
  grep '^ok\|^not ok' build/fuzz/replay-$h.out | sed "s|^\(ok\|not ok\) [0-9]* |\1 $h: |"
  [ "$(grep -c '^ok' build/fuzz/replay-$h.out)" = "${#files[@]}" ] || { echo "not ok - $h: replay stopped"; fail=1; }
done
exit $fail
