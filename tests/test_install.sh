#!/usr/bin/env bash
# dustrim as an installed tool (issue 15): make install PREFIX=... puts the
# programs, materials, run configs and docs in place; an installed program
# run from another folder finds a config's material beside the config, then
# in the installed data folder; every program answers --version (version,
# git, libraries) and takes --opt=value; the git description is recorded
# outside make; LICENSE, CITATION.cff and CHANGELOG.md exist and agree.
set -u
ROOT=$PWD
T=$(mktemp -d /tmp/dustrim-install.XXXXXX)
trap 'rm -rf "$T"' EXIT
n=0 fail=0
ok() { n=$((n + 1)); echo "ok $n - $1"; }
bad() { n=$((n + 1)); fail=1; echo "not ok $n - $1"; }
check() { if eval "$2"; then ok "$1"; else bad "$1"; fi; }
P=$T/prefix
out=$(make --no-print-directory -s install PREFIX="$P" 2>&1)
check "make install PREFIX=... succeeds ($out)" '[ $? -eq 0 ]'
# the test-only programs (tests/prog/) are built beside the others but not installed
tprogs=$(cd tests/prog && ls *.c | sed 's/\.c$//')
progs=$(cd build/bin && ls | grep -vxF "$tprogs")
missing=$(for p in $progs; do [ -x "$P/bin/$p" ] || echo "$p"; done)
check "every program installed in PREFIX/bin ($(echo $progs | wc -w); missing: ${missing:-none})" '[ -z "$missing" ]'
extra=$(for p in $tprogs; do [ -e "$P/bin/$p" ] && echo "$p"; done)
check "no test-only program installed (${extra:-none})" '[ -n "$tprogs" ] && [ -z "$extra" ]'
check "materials and the run configs in PREFIX/share/dustrim" \
  '[ -f "$P/share/dustrim/materials/ice.conf" ] && [ -f "$P/share/dustrim/smoke/collide.conf" ] && [ -f "$P/share/dustrim/default/render.conf" ]'
check "docs, README, LICENSE, CITATION.cff, CHANGELOG.md in PREFIX/share/doc/dustrim" \
  'for f in README.md LICENSE CITATION.cff CHANGELOG.md data.md config.md; do [ -f "$P/share/doc/dustrim/$f" ] || exit 1; done'
want_git=$(git describe --always --dirty 2> /dev/null || echo unknown)
check "the git description recorded at install ($(cat "$P/share/dustrim/git"))" '[ "$(cat "$P/share/dustrim/git")" = "$want_git" ]'

# From another folder, without make's environment.
C=$P/bin/dustrim-collide
ref=$(cd "$ROOT" && build/bin/dustrim-collide --two-body --radius 1e-6 --speed 1 --set material=pipeline/config/materials/ice.conf)
got=$(cd / && env -u DUSTRIM_GIT -u DUSTRIM_DATA "$C" --two-body --radius 1e-6 --speed 1 --config "$P/share/dustrim/smoke/collide.conf" 2>&1)
check "installed, from /: the installed smoke config finds ../materials/ice.conf ($got)" '[ "$got" = "$ref" ]'
mkdir -p "$T/mine"; printf '[model]\nmaterial = materials/ice.conf\n' > "$T/mine/collide.conf"
got=$(cd / && env -u DUSTRIM_GIT -u DUSTRIM_DATA "$C" --two-body --radius 1e-6 --speed 1 --config "$T/mine/collide.conf" 2>&1)
check "a user's config naming materials/ice.conf: found in the installed data folder" '[ "$got" = "$ref" ]'
v=$(cd / && env -u DUSTRIM_GIT -u DUSTRIM_DATA "$C" --version)
check "installed --version: the data folder beside the executable, the recorded git" \
  '[[ "$v" == *"data folder: $(cd "$P/share/dustrim" && pwd -P)"* ]] && [[ "$v" == "dustrim-collide $(cat VERSION) (git $want_git)"* ]]'

# Provenance outside make: the build tree's record (build/git-describe).
check "make wrote build/git-describe ($(cat build/git-describe 2> /dev/null))" '[ "$(cat build/git-describe)" = "$want_git" ]'
(cd "$T" && env -u DUSTRIM_GIT "$ROOT/build/bin/dustrim-pile" --config "$ROOT/pipeline/config/smoke/pile.conf" \
   --set count=1 --set samples=1024 -o "$T/p.h5" 2> /dev/null)
g=$(h5dump -a /git "$T/p.h5" 2> /dev/null | awk -F'"' '/\(0\)/ {print $2}')
check "run outside make (no \$DUSTRIM_GIT): the file records git '$g', not unknown" '[ "$g" = "$want_git" ]'
g=$(cd "$T" && DUSTRIM_GIT=v-explicit "$ROOT/build/bin/dustrim-collide" --version | head -1)
check "\$DUSTRIM_GIT, as make passes it, still wins ($g)" '[[ "$g" == *"(git v-explicit)" ]]'

# Every program: --version (exit 0, version, git, libraries) and --opt=value.
for p in $progs; do
  v=$(build/bin/$p --version 2>&1); rc=$?
  check "$p --version: exit 0, version, git and libraries" \
    '[ $rc -eq 0 ] && [[ "$v" == "$p $(cat VERSION) (git "* ]] && [[ "$v" == *"GSL "*"HDF5 "*"libpng "*"OSMesa "* ]]'
  e=$(build/bin/$p --no-such-option=1 2>&1); rc=$?
  check "$p --no-such-option=1: split at '=', exit 2 naming --no-such-option ($e)" \
    '[ $rc -eq 2 ] && [[ "$e" == *"--no-such-option"* ]] && [[ "$e" != *"--no-such-option=1"* ]]'
  h1=$(build/bin/$p --help 2>&1 | md5sum); h2=$(build/bin/$p --config-doc 2>&1 | md5sum)
  check "$p --help and --config-doc answer" '[ "$h1" != "$h2" ]'
done
a=$(build/bin/dustrim-collide --two-body --radius 1e-6 --speed 1 --set law=hertz)
b=$(build/bin/dustrim-collide --two-body --radius=1e-6 --speed=1 --set=law=hertz)
check "--radius=1e-6 --speed=1 --set=law=hertz equals the spaced form" '[ -n "$a" ] && [ "$a" = "$b" ]'
build/bin/dustrim-pile --config=pipeline/config/smoke/pile.conf --set=count=1 --set=samples=1024 -o "$T/q.h5" 2> /dev/null
check "dustrim-pile --config=FILE --set=k=v (the cli_parse programs)" '[ -f "$T/q.h5" ]'

# LICENSE, CITATION.cff, CHANGELOG.md
check "LICENSE is the MIT licence" 'head -1 LICENSE | grep -qx "MIT License"'
check "CITATION.cff: cff-version 1.2.0, the VERSION file's version, the paper as a reference" \
  'grep -qx "cff-version: 1.2.0" CITATION.cff && grep -qx "version: $(cat VERSION)" CITATION.cff && grep -q "Chondrule dust rim growth" CITATION.cff'
if /usr/bin/python3 -c 'import yaml' 2> /dev/null; then
  y=$(/usr/bin/python3 -c 'import yaml, sys; d = yaml.safe_load(open("CITATION.cff")); print(d["type"], len(d["references"][0]["authors"]))')
  check "CITATION.cff parses as YAML: software, the paper's 5 authors ($y)" '[ "$y" = "software 5" ]'
fi
check "CHANGELOG.md names the version" 'grep -q "$(cat VERSION)" CHANGELOG.md'

make --no-print-directory -s uninstall PREFIX="$P"
check "make uninstall removes it again" '[ ! -e "$P/bin/dustrim-collide" ] && [ ! -e "$P/share/dustrim" ]'
exit $fail
