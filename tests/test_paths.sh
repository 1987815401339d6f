#!/usr/bin/env bash
# Paths that configs name (model.material) resolve against the config file's
# folder, then the installed data folder ($DUSTRIM_DATA or the compiled-in
# PREFIX/share/dustrim), never against the current folder (issue 15).
set -u
ROOT=$PWD
P=$ROOT/build/bin/dustrim-collide
T=$(mktemp -d /tmp/dustrim-paths.XXXXXX)
trap 'rm -rf "$T"' EXIT
n=0 fail=0
ok() { n=$((n + 1)); echo "ok $n - $1"; }
bad() { n=$((n + 1)); fail=1; echo "not ok $n - $1"; }
check() { if eval "$2"; then ok "$1"; else bad "$1"; fi; }
tb=(--two-body --radius 1e-6 --speed 1)
want=$(cd "$ROOT" && $P "${tb[@]}" --set material=pipeline/config/materials/ice.conf)
check "reference: the ice material from the repository root ($want)" '[[ "$want" == restitution=* ]]'
got=$(cd "$T" && $P "${tb[@]}" --config "$ROOT/pipeline/config/smoke/collide.conf" 2>&1)
check "another folder: the smoke config's '../materials/ice.conf' is found from the config's folder" \
  '[ "$got" = "$want" ]'
mkdir -p "$T/cfg" "$T/data/materials"
sed 's/^Y = .*/Y = 7e9/' pipeline/config/materials/ice.conf > "$T/data/materials/ice.conf"
printf '[model]\nmaterial = materials/ice.conf\n' > "$T/cfg/c.conf"
soft=$(cd / && DUSTRIM_DATA=$T/data $P "${tb[@]}" --config "$T/cfg/c.conf" 2>&1)
check "not beside the config: found in the data folder \$DUSTRIM_DATA ($soft)" \
  '[[ "$soft" == restitution=* ]] && [ "$soft" != "$want" ]'
mkdir -p "$T/cfg/materials"; cp pipeline/config/materials/ice.conf "$T/cfg/materials/ice.conf"
near=$(cd / && DUSTRIM_DATA=$T/data $P "${tb[@]}" --config "$T/cfg/c.conf" 2>&1)
check "the config's folder comes before the data folder" '[ "$near" = "$want" ]'
rm -r "$T/cfg/materials"
err=$(cd "$T" && DUSTRIM_DATA=$T/nowhere $P "${tb[@]}" --config "$T/cfg/c.conf" 2>&1)
rc=$?
check "found nowhere: exit 2, one line naming the path beside the config ($err)" \
  '[ $rc -eq 2 ] && [ "$err" = "dustrim-collide: $T/cfg/materials/ice.conf: cannot open: No such file or directory" ]'
mkdir -p "$T/here/materials"; cp pipeline/config/materials/ice.conf "$T/here/materials/"
err=$(cd "$T/here" && DUSTRIM_DATA=$T/nowhere $P "${tb[@]}" --config "$T/cfg/c.conf" 2>&1)
check "the current folder is not searched for a config's path" '[[ "$err" == *"cannot open"* ]]'
got=$(cd "$T/here" && DUSTRIM_DATA=$T/nowhere $P "${tb[@]}" --set material=materials/ice.conf 2>&1)
check "a --set path is relative to the current folder" '[ "$got" = "$want" ]'
exit $fail
