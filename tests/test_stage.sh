#!/usr/bin/env bash
# pipeline/stage.sh, the content-checked stage runner: it runs a command and
# records its inputs, skips it when the inputs are unchanged in content, reruns
# it when one changed; a folder among the prerequisites is not compared (a
# folder last in the list once made it exit 1 silently under set -e, the
# command never run); a prerequisite that does not exist fails loudly, exit 2.
set -u
S=$PWD/pipeline/stage.sh
T=$(mktemp -d /tmp/dustrim-stage.XXXXXX)
trap 'rm -rf "$T"' EXIT
n=0 fail=0
ok() { n=$((n + 1)); echo "ok $n - $1"; }
bad() { n=$((n + 1)); fail=1; echo "not ok $n - $1"; }
check() { if eval "$2"; then ok "$1"; else bad "$1"; fi; }
cd "$T" && mkdir d && echo a > in
run() { bash "$S" "$1" "out" -- bash -c 'cat in > out; echo ran >> runs'; }
out=$(run "in d" 2>&1); rc=$?
check "a folder last among the prerequisites: the command runs (rc $rc: $out)" '[ $rc = 0 ] && [ "$(cat out)" = a ] && [ "$(wc -l < runs)" = 1 ]'
check "its record holds the file's sum only" '[ "$(cat out.inputs)" = "$(sha256sum in)" ]'
out=$(run "in d" 2>&1); rc=$?
check "unchanged inputs: skipped (rc $rc: $out)" '[ $rc = 0 ] && [[ "$out" == *"not rerun"* ]] && [ "$(wc -l < runs)" = 1 ]'
echo b > in
out=$(run "in d" 2>&1); rc=$?
check "an input changed in content: rerun (rc $rc)" '[ $rc = 0 ] && [ "$(cat out)" = b ] && [ "$(wc -l < runs)" = 2 ]'
out=$(run "in gone" 2>&1); rc=$?
check "a prerequisite that does not exist: exit 2, named, not run ($out)" \
  '[ $rc = 2 ] && [ "$out" = "stage.sh: out: prerequisite gone does not exist" ] && [ "$(wc -l < runs)" = 2 ]'
exit $fail
