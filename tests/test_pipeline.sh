#!/usr/bin/env bash
# The Make pipeline is incremental and safe (issue 6, "One pipeline";
# docs/pipeline.md).  Runs RUN=smoke into a scratch folder (DATA, FIG,
# PAPER_DIR and a copy of the run's configs, CONF, are overridden on the make
# command line; the material file that collide.conf names is copied too and
# the copy's collide.conf points at it), so the tree's data/, paper/ and
# pipeline/config/ are never written.  Files of the tree that are touched
# (figures/*.gp, build/bin/*) change only in mtime.
#
# The copied smoke configs are shrunk further to keep the test short (36
# collisions of 1e-7 s from 1 m/s up, so that about a third lose rim mass
# and forest still has data.min_rows = 5 training rows of each class; one
# growth realisation of 100 collisions); every stage still runs.
#
# Which stage a recipe belongs to is read from `make -n`: a stage.sh recipe
# by the last program it runs as "bin/dustrim-X --" (the render replay runs
# dustrim-campaign --print-args, then dustrim-collide: it is render's), a
# gnuplot recipe by its script "figures/NAME.gp", the paper's two text
# recipes by their product (numbers.tex, built by cat) and "pdflatex".  The
# stage table says, for every stage, its mk file, its own configs, programs,
# other recipes, the stages it reads from, and the configs of other stages
# it reads ("material" is the file named by collide.conf's model.material).
# The stage files declare it, each its own rows (STAGES, STAGE_ROW_s), and
# `make stage-table` prints it: this test reads it from there and checks it
# against the mk files and make's plans.  A mk file, config, program or
# figure script of the pipeline that no row names fails the test: a new
# stage needs its row.
#
# Provenance names the project version (git describe, with -dirty): do not
# commit in this worktree while the test runs, or two runs differ in it.
#
# Timing values.  The collision records carry /collisions/cpu_s and the
# replayed collision the root attribute wall_s (docs/data.md): they measure
# this machine and are the only values that differ between two runs.  So do
# the summary's cost macros (\...CPU..., from cpu_s), and the .inputs records
# whose prerequisites hold such values (the sha256 of a shard, of
# outcomes.h5, ...).  Two runs are compared accordingly: HDF5 files with
# h5diff excluding /collisions/cpu_s and the root attribute wall_s, macro
# files without the CPU macros, a record only in the lines of files that
# differ in timing values alone; everything else byte by byte.  The paper's
# PDF holds the CPU macros and pdflatex's dates: it is not compared (its
# numbers.tex is).
set -u
cd "$(dirname "$0")/.."

# The make variable that stands for a config in a mk file, besides $(CONF)/NAME.
conf_var() { case $1 in collide.conf) echo COLLIDE_CONF;; campaign.conf) echo CAMPAIGN_CONF;;
                        material) echo COLLIDE_MATERIAL;; *) echo NONE;; esac; }

n=0; failed=0
ok()    { n=$((n+1)); echo "ok $n - $1"; [ -n "${PIPETEST_TIMES:-}" ] && echo "# at $(date +%s.%N | cut -c7-13)"; }
notok() { n=$((n+1)); failed=$((failed+1)); echo "not ok $n - $1"; shift; for l in "$@"; do echo "#   $l"; done; }
check() { local name=$1; shift; if "$@"; then ok "$name"; else notok "$name"; fi; }
same()  { # same NAME EXPECTED GOT
  if [ "$2" = "$3" ]; then ok "$1"; else notok "$1" "expected: $2" "got:      $3"; fi; }

T=$(mktemp -d /tmp/dustrim-pipeline.XXXXXX)
status_before=$(git status --porcelain 2>/dev/null)
agg_bin=build/bin/dustrim-agg
cleanup() {
  # a relinked program that did not come back is restored from its copy
  [ -f "$agg_bin" ] || { [ -f "$T/agg.bin" ] && cp -p "$T/agg.bin" "$agg_bin"; }
  rm -rf "$T"
}
trap cleanup EXIT
trap 'exit 130' INT TERM

cp -a pipeline/config/smoke "$T/conf"
mat_src=$(sed -n 's/^[[:space:]]*material[[:space:]]*=[[:space:]]*\([^[:space:]#]*\).*/\1/p' "$T/conf/collide.conf" | head -1)
case $mat_src in /*) ;; *) mat_src=pipeline/config/smoke/$mat_src;; esac  # relative to the config's folder
MAT=$T/mat/$(basename "$mat_src")
mkdir -p "$T/mat"; cp -p "$mat_src" "$MAT" || { echo "not ok 1 - the smoke material file $mat_src is readable"; exit 1; }
sed -i -E "s|^([[:space:]]*material[[:space:]]*=[[:space:]]*)[^[:space:]#]*|\1$MAT|; s|^t_end = .*|t_end = 1e-7|" "$T/conf/collide.conf"
sed -i -E 's/^collisions = .*/collisions = 36/; s/^speed_min = .*/speed_min = 1/; /^strata_(ke|counts) = /d' "$T/conf/campaign.conf"
sed -i -E 's/^realisations = .*/realisations = 1/; s/^collisions = .*/collisions = 100/' "$T/conf/grow.conf"
conf_path() { if [ "$1" = material ]; then echo "$MAT"; else echo "$T/conf/$1"; fi; }
RUNDIR=$T/run
MK=(make --no-print-directory RUN=smoke CONF="$T/conf" DATA="$RUNDIR/data" FIG="$RUNDIR/fig" PAPER_DIR="$RUNDIR/paper")
make -s --no-print-directory programs > "$T/build.log" 2>&1 || { cat "$T/build.log"; exit 1; }

# ---------------------------------------------------------------------------
# Reading make's plans and logs.
join_lines() { sed -e ':a' -e '/\\$/{N;s/\\\n//;ba}' "$1"; }
progs_in()   { join_lines "$1" | grep -oE 'bin/dustrim-[a-z0-9-]+ --' | sed -e 's|bin/||' -e 's| --||' | sort -u | xargs; }
# gnuplot scripts, and the paper's text recipes (cat ... > X.tmp && mv X.tmp X: "X"; pdflatex)
scripts_in() {
  { join_lines "$1" | grep gnuplot | grep -oE "(^|[ ;'\"])figures/[A-Za-z0-9_-]+\.gp" \
      | sed -e 's|.*figures/||' -e 's|\.gp$||'
    join_lines "$1" | grep -E '^cat .*\.tmp && mv ' | awk '{print $NF}' | xargs -r -n1 basename
    join_lines "$1" | grep -q pdflatex && echo pdflatex; } | sort -u | xargs; }
# What make would redo now, as "programs / other recipes".  GNU make 4.3's
# -n does not pass a grouped target's (&:) update on to what depends on it,
# so the plan comes from make -t (touch instead of run, which does) on a
# copy of the run folder; each touched file is named by the recipe that
# makes it in the full plan (see label_map).
# "plan inplace" touches the run folder itself (for inputs changed in mtime
# only, where marking the outputs up to date is what a real run would do).
plan() {
  local d=$T/tp
  if [ "${1:-}" = inplace ]; then d=$RUNDIR; else rm -rf "$d"; cp -a "$RUNDIR" "$d"; fi
  make --no-print-directory RUN=smoke CONF="$T/conf" DATA="$d/data" FIG="$d/fig" PAPER_DIR="$d/paper" -t pipeline 2>&1 \
    | sed -n "s|^touch $d/||p" > "$T/touched"
  awk 'NR == FNR {lab[$1] = $2; next}
       {l = lab[$1]; if (l == "") print "P ?" $1; else if (l ~ /^gp:/) print "F " substr(l, 4); else print "P " l}' \
    "$T/labels" "$T/touched" | sort -u > "$T/touched.labels"
  echo $(sed -n 's/^P //p' "$T/touched.labels") / $(sed -n 's/^F //p' "$T/touched.labels")
}
# "file label" for every product in the full plan (run from an empty run
# folder $1): a stage.sh output is labelled by the last program its command
# runs, a gnuplot output (out='X': X.png, X.pdf) by "gp:" and its script,
# numbers.tex and paper.pdf by "gp:numbers.tex" and "gp:pdflatex".
label_map() {
  join_lines "$T/full.plan" | while IFS= read -r line; do
    case "$line" in
      *'pipeline/stage.sh "'*)
        prog=$(grep -oE 'bin/dustrim-[a-z0-9-]+ --' <<< "$line" | tail -1 | sed -e 's|bin/||' -e 's| --||')
        outs=$(sed -E 's|.*pipeline/stage\.sh "[^"]*" "([^"]*)".*|\1|' <<< "$line")
        for o in $outs; do echo "${o#$1/} $prog"; done;;
      *gnuplot*)
        sc=$(grep -oE "figures/[A-Za-z0-9_-]+\.gp" <<< "$line" | grep -v style.gp | tail -1 | sed -e 's|figures/||' -e 's|\.gp$||')
        out=$(grep -oE "out='[^']*'" <<< "$line" | head -1 | sed -e "s|out='||" -e "s|'$||")
        echo "${out#$1/}.png gp:$sc"; echo "${out#$1/}.pdf gp:$sc";;
      'cat '*'.tmp && mv '*) o=${line##* }; echo "${o#$1/} gp:$(basename "$o")";;
      'mv '*'/build/paper.pdf '*) o=${line##* }; echo "${o#$1/} gp:pdflatex";;
      *ffmpeg*' mv '*) o=${line##* }; echo "${o#$1/} dustrim-render";;
    esac
  done | sort -u
}
# stage.sh commands of a log: "first-output<TAB>prerequisites", one a line
stage_cmds() { join_lines "$1" | grep -oE 'pipeline/stage\.sh "[^"]*" "[^"]*"' \
                 | sed -E 's|pipeline/stage\.sh "([^"]*)" "([^ "]*)[^"]*"|\2\t\1|'; }
skipped()    { grep -oE '^stage\.sh: [^ ]+: inputs unchanged in content, not rerun' "$1" | awk '{print $2}' | sed 's/:$//'; }
# the first outputs of the stage.sh commands of the full plan that read file $1
cmds_reading() { stage_cmds "$T/full.plan" | awk -F'\t' -v f="$1" '{n = split($2, p, " "); for (i = 1; i <= n; i++) if (p[i] == f) {print $1; break}}'; }

# ---------------------------------------------------------------------------
# The stage table (declared by the stage files) against the mk files.
TABLE=$("${MK[@]}" -s stage-table 2>&1) || { echo "not ok 1 - make stage-table: $TABLE"; exit 1; }
# field STAGE K: column K (1-7) of the stage's row, read once into FIELD.
declare -A FIELD
stages=""
while IFS='|' read -r c1 c2 c3 c4 c5 c6 c7; do
  st=$(echo $c1); [ -n "$st" ] || continue
  stages="$stages $st"; k=1
  for v in "$c1" "$c2" "$c3" "$c4" "$c5" "$c6" "$c7"; do FIELD[$st,$k]=$(echo $v); k=$((k+1)); done
done <<< "$TABLE"
field() { echo "${FIELD[$1,$2]}"; }
"${MK[@]}" -n pipeline > "$T/full.plan" 2>&1
all_progs=$(progs_in "$T/full.plan"); all_scripts=$(scripts_in "$T/full.plan")
gp_scripts=$(for s in $all_scripts; do case $s in numbers.tex|pdflatex) ;; *) echo "$s";; esac; done | xargs)
label_map "$RUNDIR" > "$T/labels"
# the figure PDFs the paper includes, relative to the run folder
"${MK[@]}" -s --eval 'pipetest-paper-figs: ; @echo $(PAPER_FIGS)' pipetest-paper-figs 2>/dev/null \
  | tr ' ' '\n' | sed -n "s|^$RUNDIR/||p" > "$T/paper.figs"
active=""
for s in $stages; do
  [ -f "pipeline/$(field "$s" 2)" ] || { echo "# stage $s: pipeline/$(field "$s" 2) absent, skipped"; continue; }
  hit=0
  for p in $(field "$s" 4) $(field "$s" 5); do
    case " $all_progs $all_scripts " in *" $p "*) hit=1;; esac
  done
  if [ $hit = 1 ]; then active="$active $s"; else echo "# stage $s: nothing of it runs in this pipeline, skipped"; fi
done
errs=()
for mk in pipeline/[0-9]*.mk; do
  b=$(basename "$mk"); [ "$b" = 0-pipeline.mk ] && continue
  echo "$TABLE" | grep -q "| $b " || errs+=("$b has no row in the stage table")
  named=$(echo "$TABLE" | awk -F'|' -v b=" $b " '$2 ~ b {print $3, $7}' | xargs)
  for c in $(grep -oE '\$\(CONF\)/[A-Za-z0-9_-]+\.conf' "$mk" | sed 's|.*/||' | sort -u) \
           $(grep -qF '$(COLLIDE_CONF)' "$mk" && echo collide.conf) $(grep -qF '$(CAMPAIGN_CONF)' "$mk" && echo campaign.conf) \
           $(grep -qF '$(COLLIDE_MATERIAL)' "$mk" && echo material); do
    case " $named " in *" $c "*) ;; *) errs+=("$b reads $c, which no row of $b names");; esac
  done
done
for p in $all_progs $all_scripts; do
  echo "$TABLE" | awk -F'|' '{print $4 $5}' | grep -qw -- "$p" || errs+=("$p runs in the pipeline but no row names it")
done
for s in $active; do
  mk=pipeline/$(field "$s" 2)
  for c in $(field "$s" 3) $(field "$s" 7); do
    [ "$c" = - ] && continue
    grep -qF -e "\$(CONF)/$c" -e "\$($(conf_var "$c"))" "$mk" || errs+=("$s: $mk does not read $c")
    for r in smoke default paper; do
      if [ "$c" = material ]; then
        m=$(sed -n 's/^[[:space:]]*material[[:space:]]*=[[:space:]]*\([^[:space:]#]*\).*/\1/p' "pipeline/config/$r/collide.conf" 2>/dev/null | head -1)
        case $m in /*|builtin) ;; *) m=pipeline/config/$r/$m;; esac  # relative to the config's folder
        [ "$m" = builtin ] || [ -f "$m" ] || errs+=("$s: the material of pipeline/config/$r/collide.conf ($m) is missing")
      else [ -f "pipeline/config/$r/$c" ] || errs+=("$s: pipeline/config/$r/$c missing"); fi
    done
  done
  for p in $(field "$s" 4); do [ "$p" = - ] || grep -qF "\$(BIN)/$p" "$mk" || errs+=("$s: $mk does not run \$(BIN)/$p"); done
done
[ -n "$all_progs" ] && [ -n "$gp_scripts" ] || errs+=("make -n pipeline names no program or no figure script")
case " $active " in *" paper "*) [ -s "$T/paper.figs" ] || errs+=("the paper's figures (PAPER_FIGS) are not under the run folder");; esac
grep -q ' ?' "$T/labels" && errs+=("products of no known recipe: $(grep ' ?' "$T/labels" | head -3 | xargs)")
# every science recipe goes through the content-checked runner
while IFS= read -r l; do errs+=("runs outside \$(STAGE): ${l:0:100}"); done \
  < <(join_lines "$T/full.plan" | grep -E 'bin/dustrim-[a-z0-9-]+ --' | grep -v 'pipeline/stage\.sh ')
if [ ${#errs[@]} = 0 ]; then ok "stage table covers every stage file, config, program and figure script (active:$active)"
else notok "stage table covers every stage file, config, program and figure script" "${errs[@]}"; fi

# What follows stages $1: they and every active stage that reads from them, transitively.
closure() {
  local set=" $1 " changed=1 s u
  while [ $changed = 1 ]; do
    changed=0
    for s in $active; do
      case "$set" in *" $s "*) continue;; esac
      for u in $(field "$s" 6); do
        case "$set" in *" $u "*) set="$set$s "; changed=1; break;; esac
      done
    done
  done
  echo $set
}
# The plan expected when the stages in $1 rerun: "programs / other recipes".
expect() {
  local ps="" fs="" s p
  for s in $1; do
    for p in $(field "$s" 4); do case " $all_progs " in *" $p "*) ps="$ps $p";; esac; done
    for p in $(field "$s" 5); do case " $all_scripts " in *" $p "*) fs="$fs $p";; esac; done
  done
  echo $(echo $ps | tr ' ' '\n' | sort -u | xargs) / $(echo $fs | tr ' ' '\n' | sort -u | xargs)
}
# the stages whose recipes read config $1 (their own or another stage's)
readers() { local s; for s in $active; do case " $(field "$s" 3) $(field "$s" 7) " in *" $1 "*) echo "$s";; esac; done | xargs; }

products_of() { # the products of the recipes that run the programs of stages $1
  local s p
  for s in $1; do for p in $(field "$s" 4); do awk -v p="$p" -v d="$RUNDIR" '$2 == p {print d "/" $1}' "$T/labels"; done; done
}

# ---------------------------------------------------------------------------
# Comparing two runs modulo the timing values (see the top of this file).
# h5_timing_only A B: A and B differ at most in /collisions/cpu_s and the
# root attribute wall_s (h5diff without both, and every attribute dumped
# except the root's wall_s).
root_attrs() { h5dump -A "$1" 2>&1 | tail -n +2 | awk '
  skip { d += gsub(/\{/, "{") - gsub(/\}/, "}"); if (d <= 0) skip = 0; next }
  /^   ATTRIBUTE "wall_s" \{$/ { skip = 1; d = 1; next } { print }'; }
# The trade-off stage also measures CPU: /runs/cpu_s, /settings/cpu_mean and
# /settings/speedup_cpu of tradeoff.h5, the cpu_s and speedup_cpu columns (3
# and 5) of tables/tradeoff.dat and its ...CPU... macros (docs/tradeoff.md).
H5_TIMING=(--exclude-path /collisions/cpu_s --exclude-path /runs/cpu_s
           --exclude-path /settings/cpu_mean --exclude-path /settings/speedup_cpu)
no_cpu_columns() { awk '/^#/ {print; next} {$3 = ""; $5 = ""; print}' "$1"; }
# The sensitivity stage's runs table measures CPU too: its column 10, cpu_s
# (and sensitivity.h5's /collisions/cpu_s, excluded above).
no_cpu_column10() { awk '/^#/ {print; next} {$10 = ""; print}' "$1"; }
h5_timing_only() {
  h5diff -q "${H5_TIMING[@]}" --exclude-attribute / "$1" "$2" > /dev/null 2>&1 &&
    diff -q <(root_attrs "$1") <(root_attrs "$2") > /dev/null
}
# the summary's cost macros, computed from cpu_s (src/prog/dustrim-summary.c):
# \CampaignCPUHours, \CollisionCPUMedian, \CollisionCPUMax, \ParticleStepsPerSecond
no_cpu_macros() { grep -vE '^\\newcommand\{\\([A-Za-z]*CPU[A-Za-z]*|ParticleStepsPerSecond)\}' "$1"; }
# compare_runs DIR_A DIR_B: every file of A also in B compared; sets CMP_ERRS,
# CMP_N (files), CMP_BYTES (byte-identical), CMP_TIMING (files that differ in
# timing values only, relative paths)
compare_runs() {
  local a=$1 b=$2 f
  CMP_ERRS=(); CMP_N=0; CMP_BYTES=0; CMP_TIMING=""
  ( cd "$a" && find . -type f ! -name '*.inputs' | sort ) > "$T/files.a"
  ( cd "$a" && find . -type f -name '*.inputs' | sort ) > "$T/files.a.inputs"
  while read -r f; do
    [ -f "$b/$f" ] || continue
    CMP_N=$((CMP_N+1))
    if cmp -s "$a/$f" "$b/$f"; then CMP_BYTES=$((CMP_BYTES+1)); continue; fi
    case "$f" in
      *.pdf) diff -q <(LC_ALL=C grep -av '/CreationDate' "$a/$f") <(LC_ALL=C grep -av '/CreationDate' "$b/$f") > /dev/null \
               || CMP_ERRS+=("$f differs beyond /CreationDate");;
      *.h5)  if h5_timing_only "$a/$f" "$b/$f"; then CMP_TIMING="$CMP_TIMING ${f#./}"
             else CMP_ERRS+=("$f: $(h5diff "${H5_TIMING[@]}" "$a/$f" "$b/$f" 2>&1 | head -3 | xargs)"); fi;;
      */tables/tradeoff.dat)
             if diff -q <(no_cpu_columns "$a/$f") <(no_cpu_columns "$b/$f") > /dev/null; then CMP_TIMING="$CMP_TIMING ${f#./}"
             else CMP_ERRS+=("$f differs beyond its CPU columns"); fi;;
      */tables/sensitivity-runs.dat)
             if diff -q <(no_cpu_column10 "$a/$f") <(no_cpu_column10 "$b/$f") > /dev/null; then CMP_TIMING="$CMP_TIMING ${f#./}"
             else CMP_ERRS+=("$f differs beyond its CPU column"); fi;;
      *.tex) if diff -q <(no_cpu_macros "$a/$f") <(no_cpu_macros "$b/$f") > /dev/null; then CMP_TIMING="$CMP_TIMING ${f#./}"
             else CMP_ERRS+=("$f differs beyond the CPU macros"); fi;;
      *)     CMP_ERRS+=("$f differs");;
    esac
  done < "$T/files.a"
  # a record may differ only in the lines of prerequisites that differ in timing values
  while read -r f; do
    [ -f "$b/$f" ] || continue
    CMP_N=$((CMP_N+1))
    if cmp -s "$a/$f" "$b/$f"; then CMP_BYTES=$((CMP_BYTES+1)); continue; fi
    local bad
    bad=$(comm -3 <(sort "$a/$f") <(sort "$b/$f") | awk '{print $2}' | sort -u | while read -r p; do
            case " $CMP_TIMING " in *" ${p#$RUNDIR/} "*) ;; *) echo "$p";; esac; done | xargs)
    [ -z "$bad" ] || CMP_ERRS+=("$f: the sums of $bad differ")
  done < "$T/files.a.inputs"
}

# ---------------------------------------------------------------------------
# From a clean data folder: the whole pipeline with -j2; then every science
# stage and numbers.tex again with -j1 at the same path (provenance and the
# records name input paths), compared as said at the top.
# gnuplot's PDFs carry their creation time (/CreationDate), the one
# non-reproducible field of a figure; the figures are compared where both
# runs drew them.
t0=$(date +%s)
# (the command's output goes to a log, the test's line to stdout)
"${MK[@]}" -j2 pipeline > "$T/j2.log" 2>&1
check "make -j2 pipeline from a clean data folder completes" test $? = 0
check "after make -j2, make -q pipeline says up to date" "${MK[@]}" -q pipeline
mv "$RUNDIR" "$T/j2"
"${MK[@]}" $(products_of "$active") $(awk -v d="$RUNDIR" '$2 == "gp:numbers.tex" {print d "/" $1}' "$T/labels") \
  > "$T/j1.log" 2>&1
check "make -j1 of every science stage and numbers.tex from a clean data folder completes" test $? = 0
t1=$(date +%s); echo "# smoke pipeline -j2 and its science stages -j1, from scratch: $((t1 - t0)) s"
( cd "$RUNDIR" && find . -type f | sort ) > "$T/files.j1"
( cd "$T/j2" && find . -type f | sort ) > "$T/files.j2"
compare_runs "$RUNDIR" "$T/j2"
diffs=("${CMP_ERRS[@]}")
missing=$(comm -3 "$T/files.j1" "$T/files.j2" | grep -E '^[[:space:]]*\./data/' | xargs)
[ -z "$missing" ] || diffs+=("data files in one run only: $missing")
nh5=$(grep -c '\.h5$' "$T/files.j1")
[ "$nh5" -gt 0 ] || diffs+=("no HDF5 file compared")
case " $active " in *" collide "*) case " $CMP_TIMING " in *" data/collisions/shard-0.h5 "*|*" data/outcomes.h5 "*) ;;
  *) echo "# note: no file differed in timing values (cpu_s equal by chance)";; esac;; esac
if [ ${#diffs[@]} = 0 ]; then ok "-j1 and -j2 give the same outputs ($CMP_N files, $CMP_BYTES byte-identical, the rest in timing values only:$CMP_TIMING)"
else notok "-j1 and -j2 give the same outputs" "${diffs[@]}"; fi
rm -rf "$RUNDIR"; mv "$T/j2" "$RUNDIR"
check "after a full build, make -q pipeline says up to date" "${MK[@]}" -q pipeline
# claims.dat: the 27 columns of the claims, then one survival word per model
# variant of sensitivity.conf (docs/analysis.md, "Model sensitivity").
case " $active " in *" sensitivity "*)
  nvar=$(grep -cE '^[[:space:]]*v[0-9]+[[:space:]]*=[[:space:]]*[A-Za-z0-9_-]+:' "$T/conf/sensitivity.conf")
  bad=$(awk -v w=$((27 + nvar)) '!/^#/ {r++; if (NF != w) b++; for (k = 28; k <= NF; k++)
          if ($k !~ /^(holds|(flips|unsure):(agrees|disagrees|untestable)|unmeasured)$/) b++}
          END {print (r ? b + 0 : "no rows")}' "$RUNDIR/data/tables/claims.dat")
  same "claims.dat: 27 columns and one survival column per variant ($nvar) on every row" 0 "$bad";;
esac

# ---------------------------------------------------------------------------
# Each config (the material file and campaign.conf count as collide-stage
# configs; render, the summary and tradeoff read them too).  Rewritten with
# the same bytes, make reruns exactly the stages that read it and what
# follows them.  Changed in content (a comment appended), make plans the
# same, and every recipe that reads it really runs (make is asked for the
# products of those recipes only, so no figure is drawn).  Afterwards the
# config and the run folder come back from copies (cp -a keeps the mtimes)
# and make -t marks the restored outputs up to date.
cp -a "$RUNDIR" "$T/snap"
restore_run() { rm -rf "$RUNDIR"; cp -a "$T/snap" "$RUNDIR"; "${MK[@]}" -t pipeline > /dev/null 2>&1; }
confs=$(for s in $active; do field "$s" 3; field "$s" 7; done | tr ' ' '\n' | grep -v '^-$' | sort -u)
for c in $confs; do
  rows=$(readers "$c")
  after=$(closure "$rows")
  conf=$(conf_path "$c"); cp -p "$conf" "$T/orig.conf"
  want=$(expect "$after")
  sleep 0.01; cat "$T/orig.conf" > "$conf"
  same "$c rewritten with the same bytes: make reruns $rows and what follows ($after), nothing before" "$want" "$(plan inplace)"
  echo "# pipeline test: a content change" >> "$conf"
  same "$c changed in content: make plans the same stages" "$want" "$(plan)"
  "${MK[@]}" $(cmds_reading "$conf") > "$T/log" 2>&1; rc=$?
  ran=""; notran=""
  while IFS=$'\t' read -r first pre; do
    case " $pre " in *" $conf "*) if skipped "$T/log" | grep -qxF "$first"; then notran="$notran $first"; else ran="$ran $first"; fi;; esac
  done < <(stage_cmds "$T/log")
  if [ $rc = 0 ] && [ -n "$ran" ] && [ -z "$notran" ]; then ok "$c changed in content: every recipe that reads it really runs ($(echo $ran | wc -w) command(s))"
  else notok "$c changed in content: every recipe that reads it really runs" "rc $rc; ran:$ran; wrongly skipped:$notran"; fi
  if [ "$c" = render.conf ] && [ -f "$RUNDIR/data/render/collision.h5" ]; then
    # the selection is the same (a comment): the replay is skipped by content
    sel=$RUNDIR/data/render/selected.txt
    if [ $rc = 0 ] && cmp -s "$sel" "$T/snap/data/render/selected.txt" \
       && skipped "$T/log" | grep -qxF "$RUNDIR/data/render/collision.h5"; then
      ok "render.conf changed, same selection: the replay is not rerun (content check)"
    else notok "render.conf changed, same selection: the replay is not rerun (content check)" "rc $rc"; fi
    # another collision selected: the replay really runs and gives another collision
    old=$(cat "$sel"); ncol=$(sed -n 's/^collisions = \([0-9]*\).*/\1/p' "$T/conf/campaign.conf")
    new=$(( (old + 1) % ncol ))
    sed -i -E "s/^by = ke.*/by = index\nindex = $new/" "$conf"
    "${MK[@]}" "$RUNDIR/data/render/panels/panels.gp" > "$T/log" 2>&1; rc=$?
    if [ $rc = 0 ] && [ "$(cat "$sel")" = "$new" ] && ! skipped "$T/log" | grep -qxF "$RUNDIR/data/render/collision.h5" \
       && ! h5_timing_only "$RUNDIR/data/render/collision.h5" "$T/snap/data/render/collision.h5"; then
      ok "render.conf selects collision $new instead of $old: the replay reruns for real"
    else notok "render.conf selects another collision: the replay reruns for real" "rc $rc; selected $(cat "$sel"), wanted $new"; fi
  fi
  cp -p "$T/orig.conf" "$conf"; restore_run
done
check "configs and run folder restored: up to date" "${MK[@]}" -q pipeline

# A real value: the agg seed.  The library changes, and so does what reads
# it (every stage after it runs for real, none skipped); with the seed back,
# the same bytes come back (same config => byte-identical outputs).
if case " $active " in *" agg "*) true;; *) false;; esac; then
  lib=$RUNDIR/data/projectiles.h5; conf=$T/conf/agg.conf
  cp -p "$conf" "$T/orig.conf"; cp "$lib" "$T/lib.orig"
  sed -i -E 's/^seed = .*/seed = 12345/' "$conf"
  "${MK[@]}" $(products_of "$(closure agg)") > "$T/log" 2>&1; rc=$?
  sk=$(skipped "$T/log" | xargs)
  if [ $rc = 0 ] && ! cmp -s "$lib" "$T/lib.orig" && [ -z "$sk" ]; then
    ok "agg.conf seed changed: the library changes and what reads it reruns for real ($(closure agg))"
  else notok "agg.conf seed changed: the library changes and what reads it reruns for real" "rc $rc; skipped: $sk" \
         "$(grep -E 'dustrim-[a-z-]+: .*(rror|fewer)' "$T/log" | head -2 | xargs)"; fi
  cp -p "$T/orig.conf" "$conf"; touch "$conf"
  "${MK[@]}" "$lib" > "$T/log" 2>&1; rc=$?
  check "agg.conf seed restored: byte-identical library again" test $rc = 0 -a "$(cmp -s "$lib" "$T/lib.orig"; echo $?)" = 0
  restore_run
fi

# ---------------------------------------------------------------------------
# Figures: the shared style reruns every gnuplot figure and the paper, and
# no science stage; one script reruns its figure(s) only (and those of the
# scripts that load it), and the paper where it includes one of them.  make
# -t then marks the figures up to date without drawing them.
paper_of() { # "pdflatex" if the paper includes a figure of the scripts $@
  local u
  case " $all_scripts " in *" pdflatex "*) ;; *) return;; esac
  for u in "$@"; do awk -v l="gp:$u" '$2 == l {print $1}' "$T/labels" | grep -qxF -f "$T/paper.figs" && { echo pdflatex; return; }; done
}
# A second's pause: the outputs were just written (or touched by make -t),
# and a file system with coarse time stamps could give style.gp the same
# mtime as them, which make reads as up to date (a flake seen under load).
sleep 1
touch figures/style.gp
same "figures/style.gp touched: every figure and the paper, no science stage" \
  "/ $(echo $gp_scripts $(paper_of $gp_scripts) | tr ' ' '\n' | sort -u | xargs)" "$(plan inplace)"
errs=()
for g in figures/*.gp; do
  b=$(basename "$g" .gp); [ "$b" = style ] && continue
  users=$(grep -lE "^[[:space:]]*load[[:space:]]+[\"']figures/$b\.gp[\"']" figures/*.gp | xargs -r -n1 basename | sed 's/\.gp$//')
  mine=$(for u in $b $users; do case " $gp_scripts " in *" $u "*) echo "$u";; esac; done | sort -u | xargs)
  want=$(echo $mine $(paper_of $mine) | tr ' ' '\n' | sort -u | xargs)
  touch "$g"; got=$(plan inplace)
  [ "$got" = "/ $want" ] || errs+=("$g: expected '/ $want', got '$got'")
done
if [ ${#errs[@]} = 0 ]; then ok "each figure script reruns only its own figure(s), and the paper where it shows them ($(ls figures/*.gp | wc -l) scripts)"
else notok "each figure script reruns only its own figure(s), and the paper where it shows them" "${errs[@]}"; fi
check "after make -t, up to date" "${MK[@]}" -q pipeline

# ---------------------------------------------------------------------------
# Programs: a touched binary reruns its stage in make's plan, but stage.sh
# skips it (same bytes); a relinked program (same bytes) likewise.
errs=()
for p in $all_progs; do
  s=$(for x in $active; do case " $(field "$x" 4) " in *" $p "*) echo "$x";; esac; done | head -1)
  touch "build/bin/$p"; want=$(expect "$(closure "$s")"); got=$(plan inplace)
  [ "$got" = "$want" ] || errs+=("$p: expected '$want', got '$got'")
done
if [ ${#errs[@]} = 0 ]; then ok "a touched program reruns its stage and what follows it in make's plan"
else notok "a touched program reruns its stage and what follows it in make's plan" "${errs[@]}"; fi
# Then every program touched and every config re-saved (same bytes), and a
# real run of every science stage (make -t then marks the figures and the
# paper): the content check skips them all.
touch $(for p in $all_progs; do echo "build/bin/$p"; done)
for c in $confs; do f=$(conf_path "$c"); cp -p "$f" "$T/orig.conf"; cat "$T/orig.conf" > "$f"; done
"${MK[@]}" $(products_of "$active") > "$T/log" 2>&1; rc=$?
"${MK[@]}" -t pipeline > /dev/null 2>&1
ncmd=$(stage_cmds "$T/log" | wc -l); nskip=$(skipped "$T/log" | wc -l)
if [ $rc = 0 ] && [ "$ncmd" -gt 0 ] && [ "$ncmd" = "$nskip" ] && "${MK[@]}" -q pipeline; then
  ok "every program touched, every config re-saved: no science stage reruns (stage.sh: $nskip x not rerun), then up to date"
else notok "every program touched, every config re-saved: no science stage reruns" "rc $rc, $ncmd stage.sh commands, $nskip skipped"; fi

if [ -f "$agg_bin" ]; then
  cp -p "$agg_bin" "$T/agg.bin"
  rm -f "$agg_bin"
  make -s --no-print-directory "$agg_bin" > "$T/link.log" 2>&1
  if cmp -s "$agg_bin" "$T/agg.bin"; then
    "${MK[@]}" pipeline > "$T/log" 2>&1; rc=$?
    ncmd=$(stage_cmds "$T/log" | wc -l); nskip=$(skipped "$T/log" | wc -l)
    if [ $rc = 0 ] && skipped "$T/log" | grep -q 'projectiles\.h5$' && [ "$ncmd" = "$nskip" ]; then
      ok "dustrim-agg relinked with the same bytes: make pipeline reruns no science stage ($nskip x not rerun)"
    else notok "dustrim-agg relinked with the same bytes: make pipeline reruns no science stage" "rc $rc, $ncmd stage.sh commands, $nskip skipped"; fi
  else
    notok "dustrim-agg relinked with the same bytes" "the relinked binary differs (or the link failed): $(head -3 "$T/link.log" | xargs)"
    cp -p "$T/agg.bin" "$agg_bin"; "${MK[@]}" pipeline > /dev/null 2>&1
  fi
fi

# ---------------------------------------------------------------------------
# An interrupted stage: grow with many realisations, killed (SIGTERM to the
# make's process group, as a terminal's ^C would) while the program runs.
# Each output is either its old, whole self or gone (make 4.3 deletes the
# other members of a grouped target), never half written; make
# still sees the stage out of date, and with the config back it completes.
if case " $active " in *" grow "*) true;; *) false;; esac; then
  conf=$T/conf/grow.conf; cp -p "$conf" "$T/orig.conf"
  mkdir -p "$T/before"; for f in "$RUNDIR"/data/growth.h5 "$RUNDIR"/data/tables/growth-*.dat; do cp -p "$f" "$T/before/"; done
  sed -i -E 's/^realisations = .*/realisations = 999/' "$conf"   # the schema's maximum
  setsid "${MK[@]}" "$RUNDIR/data/growth.h5" > "$T/kill.log" 2>&1 &
  mpid=$!
  for _ in $(seq 200); do pgrep -f -- "--config $conf" > /dev/null && break; sleep 0.05; done
  running=$(pgrep -f -- "--config $conf" | head -1)
  sleep 0.5
  kill -TERM -- "-$mpid" 2>/dev/null; wait "$mpid"; krc=$?
  errs=()
  [ -n "$running" ] || errs+=("dustrim-grow was never seen running")
  [ "$krc" != 0 ] || errs+=("make was not interrupted (exit 0)")
  for f in "$T"/before/*; do
    b=$(basename "$f"); cur=$RUNDIR/data/$b; [ "$b" = growth.h5 ] || cur=$RUNDIR/data/tables/$b
    [ ! -e "$cur" ] || cmp -s "$f" "$cur" || errs+=("$b is neither its old self nor absent after the kill")
  done
  [ -f "$RUNDIR/data/growth.h5.inputs" ] && errs+=("the content record survived an interrupted stage")
  "${MK[@]}" -q pipeline && errs+=("make -q says up to date after the interrupted stage")
  if [ ${#errs[@]} = 0 ]; then ok "grow killed mid-stage (make exit $krc): outputs whole or absent, none half written, stage still out of date"
  else notok "grow killed mid-stage: no half-written output" "${errs[@]}"; fi
  cp -p "$T/orig.conf" "$conf"; touch "$conf"
  "${MK[@]}" pipeline > "$T/log" 2>&1; rc=$?
  check "after the kill, make completes: same bytes as before, up to date" \
    test $rc = 0 -a "$(cmp -s "$T/before/growth.h5" "$RUNDIR/data/growth.h5"; echo $?)" = 0 \
         -a "$("${MK[@]}" -q pipeline; echo $?)" = 0
  left=$(cd "$RUNDIR/data" && find . -name '*.tmp*' | xargs)
  [ -z "$left" ] || echo "# left by the killed program (temporary names only, overwritten by the rerun): $left"
fi

# ---------------------------------------------------------------------------
# An interrupted collide shard: both shards run again from nothing, shard 0
# under a make killed with SIGTERM (a terminal's ^C), shard 1 under one
# killed with SIGKILL (no clean-up at all), each once its checkpoint
# shard-K.h5.part holds a finished collision.  No shard file is left under
# its name, no record, the checkpoint is kept, make still sees the shards
# out of date; rerun, the driver resumes from the checkpoint and the shards
# hold the same rows as the uninterrupted ones (except cpu_s).
if case " $active " in *" collide "*) true;; *) false;; esac; then
  cdir=$RUNDIR/data/collisions; mkdir -p "$T/shards"
  cp -p "$cdir"/shard-0.h5 "$cdir"/shard-1.h5 "$T/shards/"
  rm -f "$cdir"/shard-[01].h5 "$cdir"/shard-[01].h5.inputs "$cdir"/shard-[01].h5.part
  declare -A kpid
  for k in 0 1; do setsid "${MK[@]}" "$cdir/shard-$k.h5" > "$T/kill$k.log" 2>&1 & kpid[$k]=$!; done
  # a finished collision: the checkpoint has grown past its first size (the header)
  size() { stat -c %s "$1" 2>/dev/null || echo 0; }
  # Each shard is frozen (SIGSTOP to its process group) the moment its
  # checkpoint has grown: a smoke shard takes well under a second, so one
  # left running while the other catches up could finish before the kill.
  declare -A first grown
  for _ in $(seq 3000); do
    for k in 0 1; do
      [ -n "${grown[$k]:-}" ] && continue
      s=$(size "$cdir/shard-$k.h5.part")
      [ "$s" -gt 0 ] && [ -z "${first[$k]:-}" ] && first[$k]=$s
      if [ -n "${first[$k]:-}" ] && [ "$s" -gt "${first[$k]}" ]; then
        kill -STOP -- "-${kpid[$k]}" 2>/dev/null
        grown[$k]=1
      fi
    done
    [ -n "${grown[0]:-}" ] && [ -n "${grown[1]:-}" ] && break
    sleep 0.01
  done
  running=$(pgrep -f -- "^build/bin/dustrim-campaign --config $T/conf/collide.conf" | wc -l)
  kill -TERM -- "-${kpid[0]}" 2>/dev/null; kill -CONT -- "-${kpid[0]}" 2>/dev/null
  kill -KILL -- "-${kpid[1]}" 2>/dev/null
  { wait "${kpid[0]}"; k0=$?; wait "${kpid[1]}"; k1=$?; } 2> /dev/null
  for _ in $(seq 100); do pgrep -f -- "^build/bin/dustrim-campaign --config $T/conf/collide.conf" > /dev/null || break; sleep 0.05; done
  errs=()
  [ -n "${grown[0]:-}" ] && [ -n "${grown[1]:-}" ] || errs+=("a checkpoint never held a finished collision")
  [ "$running" = 2 ] || errs+=("$running dustrim-campaign seen running at the kill, not 2")
  [ "$k0" != 0 ] && [ "$k1" != 0 ] || errs+=("make was not interrupted (exit $k0, $k1)")
  for k in 0 1; do
    [ -e "$cdir/shard-$k.h5" ] && errs+=("shard-$k.h5 exists after the kill")
    [ -e "$cdir/shard-$k.h5.inputs" ] && errs+=("the record of shard $k survived the kill")
    [ -s "$cdir/shard-$k.h5.part" ] || errs+=("the checkpoint shard-$k.h5.part is gone")
  done
  "${MK[@]}" -q "$cdir/shard-0.h5" "$cdir/shard-1.h5" && errs+=("make -q says the shards are up to date")
  if [ ${#errs[@]} = 0 ]; then ok "collide shards killed mid-run (SIGTERM: make exit $k0, SIGKILL: $k1): no shard file, no record, checkpoints kept"
  else notok "collide shards killed mid-run: no shard file, no record, checkpoints kept" "${errs[@]}"; fi
  "${MK[@]}" -j2 "$cdir/shard-0.h5" "$cdir/shard-1.h5" > "$T/log" 2>&1; rc=$?
  errs=()
  [ $rc = 0 ] || errs+=("make exit $rc")
  for k in 0 1; do
    grep -qE "shard-$k\.h5(\.part)?: resuming after [1-9][0-9]* finished collisions" "$T/log" || errs+=("shard $k did not resume from its checkpoint")
    h5diff -q --exclude-path /collisions/cpu_s "$T/shards/shard-$k.h5" "$cdir/shard-$k.h5" > /dev/null 2>&1 \
      || errs+=("shard $k: $(h5diff --exclude-path /collisions/cpu_s "$T/shards/shard-$k.h5" "$cdir/shard-$k.h5" 2>&1 | head -2 | xargs)")
    [ ! -e "$cdir/shard-$k.h5.part" ] || errs+=("the checkpoint of shard $k is left after it completed")
  done
  "${MK[@]}" -q "$cdir/shard-0.h5" "$cdir/shard-1.h5" || errs+=("the shards are not up to date")
  if [ ${#errs[@]} = 0 ]; then ok "after the kill, make resumes both shards: the same rows as uninterrupted (except cpu_s), up to date"
  else notok "after the kill, make resumes both shards with the same rows" "${errs[@]}"; fi
fi

# ---------------------------------------------------------------------------
# clean, distclean and help, in a copy of the tree (never on this one).
mkdir -p "$T/tree"
git ls-files -co --exclude-standard -z | xargs -0 cp --parents -t "$T/tree" 2>/dev/null
( cd "$T/tree" && mkdir -p build/bin data/smoke figures/smoke paper/smoke &&
  touch build/bin/x data/smoke/x figures/smoke/x paper/smoke/x )
make -s --no-print-directory -C "$T/tree" clean > "$T/clean.log" 2>&1; rc=$?
check "make clean removes build/ and keeps data, figures and paper outputs" \
  test $rc = 0 -a ! -e "$T/tree/build" -a -f "$T/tree/data/smoke/x" -a -f "$T/tree/figures/smoke/x" -a -f "$T/tree/paper/smoke/x"
mkdir -p "$T/tree/build"; touch "$T/tree/build/x"
make -s --no-print-directory -C "$T/tree" distclean > "$T/clean.log" 2>&1; rc=$?
lost=$(git ls-files | while read -r f; do [ -e "$T/tree/$f" ] || echo "$f"; done | head -5 | xargs)
check "make distclean removes build, data, figures and paper outputs, and no tracked file" \
  test $rc = 0 -a ! -e "$T/tree/build" -a ! -e "$T/tree/data/smoke" -a ! -e "$T/tree/figures/smoke" \
       -a ! -e "$T/tree/paper/smoke" -a -z "$lost"
help=$(make -s --no-print-directory help 2>&1)
errs=()
for t in $(grep -hoE '^## [A-Za-z0-9_.-]+:' Makefile pipeline/*.mk | sed -e 's/^## //' -e 's/:$//'); do
  grep -qE "^  $t — " <<< "$help" || errs+=("make help does not list $t")
  grep -qE "^$t:|[[:space:]]$t:|^$t [^=]*:" Makefile pipeline/*.mk || errs+=("$t is documented but has no rule")
done
if [ ${#errs[@]} = 0 ]; then ok "make help lists every documented target ($(grep -chE '^## [A-Za-z0-9_.-]+:' Makefile pipeline/*.mk | awk "{s+=\$1} END {print s}"))"
else notok "make help lists every documented target" "${errs[@]}"; fi

check "the tree is left as it was (git status)" test "$(git status --porcelain 2>/dev/null)" = "$status_before"
echo "# test time: $(( $(date +%s) - t0 )) s"
[ $failed = 0 ]
