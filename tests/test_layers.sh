#!/usr/bin/env bash
# The include-direction check (tests/layers.sh, the table of docs/layers.md)
# passes on the tree, and fails, naming file, line and layers, on each kind
# of planted fault in a copy: an include against the direction, a header in
# no layer, a layer folder the table does not name; bad arguments exit 2.
set -u
T=$(mktemp -d /tmp/dustrim-layers.XXXXXX)
trap 'rm -rf "$T"' EXIT
n=0 fail=0
ok() { n=$((n + 1)); echo "ok $n - $1"; }
bad() { n=$((n + 1)); fail=1; echo "not ok $n - $1"; }
check() { if eval "$2"; then ok "$1"; else bad "$1"; fi; }
L=tests/layers.sh
out=$($L 2>&1); rc=$?
check "the tree keeps the layer direction (rc $rc${out:+: $out})" '[ $rc = 0 ] && [ -z "$out" ]'
layers=$(ls -d src/*/ | wc -l)
rows=$(grep -cE '^\| *[a-z]+ *\|' docs/layers.md)
check "docs/layers.md has one row per layer folder and the header ($layers folders, $rows rows)" \
  '[ $((layers + 1)) = "$rows" ]'

cp -r src "$T/src"
# core may include nothing above it: err.c including the engine's header.
sed -i '0,/#include "err.h"/s//#include "err.h"\n#include "dem.h"/' "$T/src/core/err.c"
out=$($L "$T/src" docs/layers.md 2>&1); rc=$?
check "a planted wrong include (core/err.c -> engine's dem.h) fails: $out" \
  '[ $rc = 1 ] && [[ "$out" == *"core/err.c:"*"includes \"dem.h\" (layer engine); layer core may include:"* ]]'
check "and it is the only finding" '[ "$(echo "$out" | wc -l)" = 1 ]'
cp src/core/err.c "$T/src/core/err.c"
# the engine knows no analysis.
echo '#include "outcome.h"' >> "$T/src/engine/dem.c"
out=$($L "$T/src" docs/layers.md 2>&1); rc=$?
check "engine -> analysis fails: $out" '[ $rc = 1 ] && [[ "$out" == *"engine/dem.c:"*"(layer analysis)"* ]]'
cp src/engine/dem.c "$T/src/engine/dem.c"
# a program may include every layer; a header of no layer folder fails.
out=$($L "$T/src" docs/layers.md 2>&1); rc=$?
check "the restored copy passes again (rc $rc)" '[ $rc = 0 ]'
echo '#include "nowhere.h"' >> "$T/src/prog/dustrim-stats.c"
out=$($L "$T/src" docs/layers.md 2>&1); rc=$?
check "an include of no layer's header fails: $out" '[ $rc = 1 ] && [[ "$out" == *"\"nowhere.h\", which is no header of a layer folder"* ]]'
cp src/prog/dustrim-stats.c "$T/src/prog/dustrim-stats.c"
mkdir "$T/src/extra" && echo '#include "err.h"' > "$T/src/extra/x.c"
out=$($L "$T/src" docs/layers.md 2>&1); rc=$?
check "a layer folder the table does not name fails: $out" '[ $rc = 1 ] && [[ "$out" == *"layer '"'"'extra'"'"' is not in"* ]]'
rm -r "$T/src/extra"
# the table is the rule: let core include the engine and the plant passes.
sed -i '0,/#include "err.h"/s//#include "err.h"\n#include "dem.h"/' "$T/src/core/err.c"
sed 's/^| core | \(.*\) | — |$/| core | \1 | engine |/' docs/layers.md > "$T/layers.md"
out=$($L "$T/src" "$T/layers.md" 2>&1); rc=$?
check "the rule is read from the table: allowing core -> engine there lets the plant pass (rc $rc)" '[ $rc = 0 ]'
$L "$T/none" docs/layers.md > /dev/null 2>&1; rc=$?
check "a missing source folder exits 2" '[ $rc = 2 ]'
$L src "$T/none.md" > /dev/null 2>&1; rc=$?
check "a missing table exits 2" '[ $rc = 2 ]'
# Only programs print: no library file but the programs' printers (core's
# cli and progress) writes to stderr or stdout (docs/layers.md, "Who prints");
# comments are stripped first (gcc -fpreprocessed).
prints() { # the files under $1 (layer folders) whose code names stderr/stdout or calls printf, puts, perror
  local f
  for f in "$1"/*/*.[ch]; do
    case $f in */prog/*|*/core/cli.c|*/core/progress.[ch]) continue;; esac
    gcc -fpreprocessed -dD -E -P "$f" 2>/dev/null \
      | grep -qE '\b(stderr|stdout)\b|(^|[^a-z_.>])(printf|puts|perror)\(' && echo "$f"
  done | xargs; }
pr=$(prints src)
check "no library code prints (${pr:-none})" '[ -z "$pr" ]'
cp src/core/err.c "$T/src/core/err.c"
printf '/* stderr in a comment is fine */\nvoid err_planted(void) { fprintf(stderr, "x"); }\n' >> "$T/src/core/err.c"
pr=$(prints "$T/src")
check "a planted fprintf(stderr, ...) in core/err.c is seen ($pr)" '[[ "$pr" == *"/core/err.c" ]]'
exit $fail
