#!/usr/bin/env bash
# The docs against the programs (issue 15): every config key the docs name
# (`section.key`), every option they give a program, every exit status they
# claim, every program and make target they name, must exist.  A doc that
# drifts from the code fails here with the file and line.
set -u
B=build/bin
T=$(mktemp -d /tmp/dustrim-docs.XXXXXX)
trap 'rm -rf "$T"' EXIT
n=0 fail=0
ok() { n=$((n + 1)); echo "ok $n - $1"; }
bad() { n=$((n + 1)); fail=1; echo "not ok $n - $1"; }
DOCS=(README.md docs/*.md data/README.md)
progs=$(cd $B && ls)

# What the programs have: keys (from --config-doc), options (from --help).
for p in $progs; do
  $B/$p --config-doc 2> /dev/null | grep -oE '^\| `[a-z_0-9]+\.[a-z_0-9]+`' | tr -d '|` ' >> "$T/keys"
  $B/$p --help 2>&1 | grep -oE -- '--[a-z][a-z0-9-]*' | sed "s/^/$p /" >> "$T/opts"
done
sort -u -o "$T/keys" "$T/keys"
sort -u -o "$T/opts" "$T/opts"
cut -d. -f1 "$T/keys" | sort -u > "$T/sections"
nk=$(wc -l < "$T/keys"); no=$(wc -l < "$T/opts")
if [ "$nk" -gt 100 ] && [ "$no" -gt 40 ]; then ok "the programs list $nk keys and $no program options"
else bad "the programs list $nk keys and $no program options (too few: --config-doc / --help broken?)"; fi

# Keys: `section.key` (also `section.key = value`) with a known section.
grep -noE '`[a-z_0-9]+\.[a-z_0-9]+( = [^`]*)?`' "${DOCS[@]}" | sed -E 's/`([a-z_0-9]+\.[a-z_0-9]+).*/\1/' |
  grep -vE '\.(conf|h5|c|h|txt|md|gp|dat|png|pdf|tex|sh|py|mk|xdmf|dump|data|coeff|in|inputs)$' > "$T/named"
errs=$(awk -F: 'NR == FNR {sec[$0] = 1; next} FILENAME == ARGV[2] {key[$0] = 1; next}
  {split($3, a, "."); if ((a[1] in sec) && !($3 in key)) print $1 ":" $2 ": " $3}' "$T/sections" "$T/keys" "$T/named")
nn=$(awk -F: 'NR == FNR {sec[$0] = 1; next} {split($3, a, "."); if (a[1] in sec) c++} END {print c + 0}' "$T/sections" "$T/named")
if [ -z "$errs" ]; then ok "every one of the $nn section.key names in the docs is a key of a program"
else bad "keys the docs name that no program has: $(echo $errs)"; fi

# Options: an option after `dustrim-X` on the same line (in one code span or
# command line) must be in X's --help, or be one every program takes
# (src/core/cli.h: --help, --version, --config, --config-doc, --set); any other
# option must be some program's, or one of these other tools'.
global=" --help --version --config --config-doc --set "
# debootstrap, git describe, h5diff, sbatch, apt-get, test_grow's own, the README's placeholder
foreign=" --variant --always --dirty --exclude-path --array --cpus-per-task --dependency --export --wrap --wait --no-install-recommends --write-library --opt "
errs=""
while IFS= read -r hit; do
  f=${hit%%:*}; rest=${hit#*:}; l=${rest%%:*}; text=${rest#*:}
  # spans: backticked pieces, or the whole line when it is an indented command
  if [[ "$text" == "    "* ]]; then spans=("$text"); else
    mapfile -t spans < <(printf '%s\n' "$text" | grep -oE '`[^`]+`'); fi
  for s in "${spans[@]}"; do
    prog=$(printf '%s\n' "$s" | grep -oE 'dustrim-[a-z-]+' | head -1)
    for o in $(printf '%s\n' "$s" | grep -oE -- '(^|[ `(])--[a-z][a-z0-9-]*' | sed 's/^[ `(]//'); do
      if [ -n "$prog" ] && [ -x "$B/$prog" ]; then
        grep -qx "$prog $o" "$T/opts" || [[ "$global" == *" $o "* ]] || errs+="$f:$l: $prog $o; "
      else
        cut -d' ' -f2 "$T/opts" | grep -qx -- "$o" || [[ "$global$foreign" == *" $o "* ]] || errs+="$f:$l: $o; "
      fi
    done
  done
done < <(grep -nE -- '(^|[ `(])--[a-z]' "${DOCS[@]}")
if [ -z "$errs" ]; then ok "every option the docs give a program is in its --help (or common to all)"
else bad "options the programs do not take: $errs"; fi

# Programs named in the docs exist.
errs=$(grep -noE 'dustrim-[a-z]+(-[a-z]+)*' "${DOCS[@]}" | awk -F: '{print $1 ":" $2 ":" $3}' | while IFS=: read -r f l p; do
  [ -x "$B/$p" ] || [[ "$p" =~ ^dustrim-(piles|projectiles|shard|outcomes|collision|export|trajectory|growth|forest|tradeoff|tradeoff-reference|stats|plan|slurm)$ ]] || echo "$f:$l: $p"; done | sort -u)
if [ -z "$errs" ]; then ok "every dustrim-NAME in the docs is a program or a schema name"
else bad "programs the docs name that do not exist: $(echo $errs)"; fi

# Exit statuses: the programs exit 0 (ok), 1 (runtime failure) or 2 (bad
# input) (src/core/err.h); engine run statuses 3-6 are the DEM_FAIL_* codes
# (src/engine/dem.h) and live in the record's status column.
codes=$(grep -oE 'DEM_FAIL_[A-Z]+ = [0-9]+' src/engine/dem.h | awk '{print $3}' | tr '\n' ' ')
errs=$(grep -noiE "exit(s|ed)?( with)?( status)?( code)? [0-9]+|exit status: [0-9]+" "${DOCS[@]}" |
  awk -F: '{n = $NF; sub(/.* /, "", n); if (n + 0 > 2) print $1 ":" $2 ": " $3}')
if [ -z "$errs" ]; then ok "every exit status the docs claim is 0, 1 or 2 (src/core/err.h)"
else bad "exit statuses no program has: $(echo $errs)"; fi
errs=$(grep -noE "status [3-9]" "${DOCS[@]}" | while IFS=: read -r f l s; do
  c=${s#status }; [[ " $codes " == *" $c "* ]] || echo "$f:$l: $s"; done)
if [ -z "$errs" ]; then ok "every run status 3-9 the docs name is an engine code ($codes)"
else bad "run statuses the engine does not have: $(echo $errs)"; fi
for p in $progs; do
  h=$($B/$p --help 2>&1)
  if [[ "$h" == *"Exit status"* ]] && ! printf '%s\n' "$h" | grep -q "Exit status: 0 ok"; then
    bad "$p --help states its exit statuses differently"
  fi
done
ok "every --help that states exit statuses says 0 ok first"

# README's claim (issue 15: it said "status 4" as if that were the exit
# status): an overlap stop is run status 4 (DEM_FAIL_OVERLAP) and
# dustrim-collide exits 1 and writes nothing.
$B/dustrim-benchscene --set n=120 --set pile_radius=10e-6 --set rmax=2e-6 \
  -o "$T/p.h5" --projectiles-out "$T/q.h5" > /dev/null
out=$($B/dustrim-collide --piles "$T/p.h5" --pile 0 --projectiles "$T/q.h5" --projectile 1 --speed 50 \
  --angle 0 --seed 3 --config pipeline/config/smoke/collide.conf --set t_end=4e-8 --set overlap_hertz=0.01 --set overlap_max=0.01 \
  -o "$T/ov.h5" 2>&1); rc=$?
if [ $rc -eq 1 ] && [[ "$out" == *"safety stop (status 4)"*"overlap"* ]] && [ ! -e "$T/ov.h5" ] &&
   grep -q 'column is then 4 (`DEM_FAIL_OVERLAP`)' README.md && grep -q 'exits with status 1' README.md; then
  ok "an overlap stop: run status 4, exit 1, nothing written, as README says ($out)"
else bad "an overlap stop: rc $rc, $out (README: status 4 in the record, exit 1)"; fi

# make targets: every .PHONY target has a '## target:' line for make help,
# and every 'make TARGET' in the docs is a target.
phony=$(grep -hE '^\.PHONY:' Makefile pipeline/*.mk | sed 's/^\.PHONY://' | tr ' ' '\n' | grep -v '^$' | sort -u)
helped=$(make --no-print-directory help | awk '{print $1}' | sort -u)
miss=$(comm -23 <(printf '%s\n' "$phony") <(printf '%s\n' "$helped") | tr '\n' ' ')
if [ -z "$miss" ]; then ok "make help lists every .PHONY target ($(echo $phony | wc -w))"
else bad "make help does not list: $miss"; fi
errs=$(grep -noE '`make ([A-Z_]+=[^ `]+ )*[a-z][a-z-]*[ `]' "${DOCS[@]}" | sed -E 's/`make ([A-Z_]+=[^ ]+ )*//; s/[ `]$//' | while IFS=: read -r f l t; do
  printf '%s\n' "$helped" | grep -qx "$t" || echo "$f:$l: make $t"; done)
if [ -z "$errs" ]; then ok "every 'make TARGET' in the docs is a target make help lists"
else bad "make targets the docs name that do not exist: $(echo $errs)"; fi
exit $fail
