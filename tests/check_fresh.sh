#!/usr/bin/env bash
# make check-fresh: prove the README's two commands on a bare Debian 12.
#
# Builds a minimal Debian 12 system (debootstrap --variant=minbase: only the
# packages every Debian system has, plus make, which a user needs to type
# `make`), puts a clean clone of this repository's HEAD in it, and runs, as
# root inside that system, the targets given (default: `make check`, then
# `make smoke`).  Every other package must come from pipeline/deps.sh, which
# the make targets call: nothing of this machine's installation leaks in.
#
#   tests/check_fresh.sh [TARGET ...]     e.g. tests/check_fresh.sh check all
#
# FRESH_ROOT (default $TMPDIR/dustrim-fresh, outside the tree) holds the system; FRESH_MIRROR the Debian
# mirror (default: this machine's first bookworm source).  Needs root and
# debootstrap (installed with apt-get when missing).  Exit 0 when every
# target passed; the log of each is FRESH_ROOT/TARGET.log.
set -euo pipefail
cd "$(dirname "$0")/.."
targets=("${@:-check}"); [ $# -gt 0 ] || targets=(check smoke)
[ "$(id -u)" = 0 ] || { echo "check-fresh: needs root (debootstrap and chroot)" >&2; exit 2; }
command -v debootstrap > /dev/null || { apt-get update -qq && apt-get install -y -qq debootstrap > /dev/null; } \
  || { echo "check-fresh: cannot install debootstrap" >&2; exit 2; }
top=$(pwd)
base=$(readlink -f "${FRESH_ROOT:-${TMPDIR:-/var/tmp}/dustrim-fresh}")
root=$base/root
mirror=${FRESH_MIRROR:-$(sed -n 's/^URIs: *\(http[^ ]*debian\)$/\1/p; s/^deb \(http[^ ]*debian\) bookworm .*/\1/p' \
  /etc/apt/sources.list.d/*.sources /etc/apt/sources.list 2>/dev/null | head -1 || true)}
mirror=${mirror:-http://deb.debian.org/debian}

umount_all() { for m in proc dev/pts dev; do mountpoint -q "$root/$m" && umount -l "$root/$m"; done; return 0; }
trap umount_all EXIT
umount_all
rm -rf "$base"; mkdir -p "$base"
echo "check-fresh: debootstrap --variant=minbase bookworm ($mirror)"
debootstrap --variant=minbase --include=make bookworm "$root" "$mirror" > "$base/debootstrap.log" 2>&1 \
  || { tail -5 "$base/debootstrap.log" >&2; echo "check-fresh: debootstrap failed ($base/debootstrap.log)" >&2; exit 1; }
# What the new system holds before the project installs anything.
chroot "$root" dpkg-query -W -f='${Package}\n' | sort > "$base/packages-before.txt"
cp /etc/resolv.conf "$root/etc/resolv.conf"
mount -t proc proc "$root/proc"; mount --bind /dev "$root/dev"; mount --bind /dev/pts "$root/dev/pts"
# A clean clone of the committed HEAD (what a new user gets), no build, no data.
git clone -q --no-hardlinks "$top" "$root/src/dustrim"
rc=0
for t in "${targets[@]}"; do
  start=$(date +%s)
  if chroot "$root" /usr/bin/env -i PATH=/usr/sbin:/usr/bin:/sbin:/bin HOME=/root LANG=C.UTF-8 \
       bash -c "cd /src/dustrim && make $t" > "$base/$t.log" 2>&1; then st=PASS; else st=FAIL; rc=1; fi
  echo "check-fresh: make $t: $st in $(( $(date +%s) - start )) s ($base/$t.log)"
  tail -4 "$base/$t.log" | sed 's/^/    /'
done
chroot "$root" dpkg-query -W -f='${Package}\n' | sort > "$base/packages-after.txt"
echo "check-fresh: $(wc -l < "$base/packages-before.txt") packages at start, \
$(comm -13 "$base/packages-before.txt" "$base/packages-after.txt" | wc -l) installed by deps.sh and what they pull in"
exit $rc
