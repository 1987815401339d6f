#!/usr/bin/env bash
# Check that figures gnuplot wrote are whole, and remove them if not.
#
#   pipeline/figcheck.sh FILE...
#
# gnuplot's cairo terminals ignore write errors: on a full disk it exits 0
# and leaves a truncated PNG or PDF under the figure's name, which make
# would then call up to date (issue 16).  A figure rule runs this after
# gnuplot.  A PNG is whole when it ends with its IEND chunk (the 12 bytes
# 00 00 00 00 'IEND' ae 42 60 82), a PDF when its last kilobyte holds the
# %%EOF marker; other names are not checked.  A missing or incomplete file:
# every FILE given is removed (the rule's outputs go together), one line
# names the file, exit 2.
set -u
bad=""
for f in "$@"; do
  if [ ! -s "$f" ]; then bad="$f: missing or empty"; break; fi
  case $f in
    *.png) [ "$(tail -c 12 "$f" | od -An -tx1 | tr -d ' \n')" = 0000000049454e44ae426082 ] ||
             { bad="$f: truncated (no IEND chunk at its end)"; break; } ;;
    *.pdf) tail -c 1024 "$f" | grep -aq '%%EOF' || { bad="$f: truncated (no %%EOF marker at its end)"; break; } ;;
  esac
done
[ -z "$bad" ] && exit 0
rm -f -- "$@"
echo "figcheck.sh: $bad; is the disk full? The figures $* were removed" >&2
exit 2
