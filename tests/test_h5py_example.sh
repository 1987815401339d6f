#!/usr/bin/env bash
# docs/data.md's h5py example, run as written: the script (the python block
# after the "example: h5py-piles" marker) writes a pile and a projectile
# library with plain h5py (variable-length UTF-8 string attributes, int64
# and float64 columns), and dustrim-collide runs one collision on them.
# Skipped (one "ok # SKIP" line, exit 0) when /usr/bin/python3 has no h5py.
set -u
n=0 fail=0
ok() { n=$((n + 1)); echo "ok $n - $1"; }
bad() { n=$((n + 1)); fail=1; echo "not ok $n - $1"; }
check() { if eval "$2"; then ok "$1"; else bad "$1"; fi; }
PY=/usr/bin/python3
if ! "$PY" -c 'import h5py, numpy' 2>/dev/null; then
  ok "# SKIP h5py is not installed for $PY (Debian: python3-h5py)"
  exit 0
fi
ROOT=$PWD
T=$(mktemp -d /tmp/dustrim-h5py.XXXXXX)
trap 'rm -rf "$T"' EXIT
awk '/<!-- example: h5py-piles/ {m = 1; next} m && /^```python$/ {p = 1; next}
     p && /^```$/ {exit} p {print}' docs/data.md > "$T/example.py"
check "docs/data.md holds the h5py example ($(wc -l < "$T/example.py") lines)" \
  '[ "$(wc -l < "$T/example.py")" -gt 30 ] && grep -q "import h5py" "$T/example.py"'
out=$(cd "$T" && "$PY" example.py 2>&1)
check "the example runs ($out)" '[ $? -eq 0 ] && [ -f "$T/piles.h5" ] && [ -f "$T/projectiles.h5" ]'
ngr=${out%% grains*}
cset=$(h5dump -A -a /schema "$T/piles.h5" | grep -c 'H5T_VARIABLE\|H5T_CSET_UTF8')
check "h5py wrote the schema as a variable-length UTF-8 string" '[ "$cset" = 2 ]'
# the shell line of the docs, with the programs of this build
cmd=$(awk '/^dustrim-collide --piles piles.h5/ {l = $0; sub(/\\$/, "", l); getline; print l $0; exit}' docs/data.md)
check "docs/data.md holds the dustrim-collide line" '[[ "$cmd" == *"-o collision.h5"* ]]'
cmd=${cmd//pipeline\//$ROOT/pipeline/}
err=$(cd "$T" && PATH="$ROOT/build/bin:$PATH" eval "$cmd" 2>&1)
check "dustrim-collide runs on the h5py libraries (exit 0; $err)" '[ $? -eq 0 ] && [ -f "$T/collision.h5" ]'
np=$(h5dump -a /n_pile "$T/collision.h5" 2>/dev/null | awk '/\(0\)/ {print $2}')
check "the collision holds the pile's $ngr grains (n_pile $np)" '[ -n "$np" ] && [ "$np" = "$ngr" ]'
st=$(h5dump -d /collisions/status "$T/collision.h5" 2>/dev/null | awk '/^ *\(0\): [0-9]/ {print $2; exit}')
check "the collision ended with status 0 ($st)" '[ "$st" = 0 ]'
# A unit mismatch in an h5py file is still caught, by name.
"$PY" -c 'import h5py; f = h5py.File("'"$T"'/piles.h5", "r+"); f["grains/radius"].attrs["units"] = "um"'
err=$(build/bin/dustrim-collide --piles "$T/piles.h5" --pile 0 --projectiles "$T/projectiles.h5" \
  --projectile 0 --speed 5 --angle 0 --seed 1 -o "$T/c2.h5" 2>&1)
rc=$?
check "h5py units 'um' refused: exit 2, one line naming the column ($err)" \
  '[ $rc -eq 2 ] && [[ "$err" == *"/grains/radius: units '"'"'um'"'"', expected '"'"'m'"'"'"* ]] && [ ! -e "$T/c2.h5" ]'
exit $fail
