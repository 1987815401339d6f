#!/usr/bin/env bash
# layers.sh [SRC [TABLE]]: check every #include "..." of the library and the
# programs against the layer table (docs/layers.md: "| layer | holds | may
# include |").  A file in src/L/ may include headers of L and of the layers
# L's row names ("every layer": any; "—": none).  Fails, one line per
# finding, on an include against the table, on a quoted include that is no
# header of any layer folder, and on a layer folder the table does not name.
# Exit 0 clean, 1 on findings, 2 on bad arguments.
set -euo pipefail
src=${1:-src}
table=${2:-docs/layers.md}
[ -d "$src" ] || { echo "layers.sh: $src: no such folder" >&2; exit 2; }
[ -f "$table" ] || { echo "layers.sh: $table: no such file" >&2; exit 2; }

# layer -> the layers it may include, from the table's rows.
declare -A allow
while IFS='|' read -r _ name _ may _; do
    name=$(echo "$name" | xargs); may=$(echo "$may" | xargs)
    case $name in ''|layer|-*) continue ;; esac
    case $may in —) may= ;; esac
    allow[$name]=" $name $may "
done < <(grep -E '^\| *[a-z]+ *\|' "$table")
[ ${#allow[@]} -gt 0 ] || { echo "layers.sh: $table: no layer table" >&2; exit 2; }

# header name -> its layer.
declare -A home
for h in "$src"/*/*.h; do
    [ -f "$h" ] || continue
    l=$(basename "$(dirname "$h")"); b=$(basename "$h")
    if [ -n "${home[$b]:-}" ]; then echo "$h: header name also in src/${home[$b]}/"; bad=1; fi
    home[$b]=$l
done

bad=${bad:-0}
for f in "$src"/*/*.[ch]; do
    [ -f "$f" ] || continue
    l=$(basename "$(dirname "$f")")
    if [ -z "${allow[$l]:-}" ]; then echo "$f: layer '$l' is not in $table"; bad=1; continue; fi
    while IFS=: read -r line inc; do
        inc=$(echo "$inc" | sed -E 's/^[[:space:]]*#[[:space:]]*include[[:space:]]*"([^"]*)".*/\1/')
        to=${home[$inc]:-}
        if [ -z "$to" ]; then echo "$f:$line: includes \"$inc\", which is no header of a layer folder"; bad=1; continue; fi
        [ "$to" = "$l" ] && continue
        case ${allow[$l]} in *" every layer "*|*" $to "*) continue ;; esac
        echo "$f:$line: includes \"$inc\" (layer $to); layer $l may include:${allow[$l]}"
        bad=1
    done < <(grep -nE '^[[:space:]]*#[[:space:]]*include[[:space:]]*"' "$f" || true)
done
exit $bad
