#!/usr/bin/env bash
# scripts/behaviour-compare.sh A B: compares two folders written by
# scripts/behaviour-snapshot.sh (BVH files, plots and the `.stripped`
# copies, byte for byte); names each file that differs or is missing and
# exits 1 if any does.
set -euo pipefail
[ $# -eq 2 ] || { echo "usage: $0 A B" >&2; exit 2; }
list() { (cd "$1" && find . -type f \( -name '*.bvh' -o -name '*.glb' -o -name '*.png' -o -name '*.svg' -o -name '*.stripped' \) | sort); }
bad=0; n=0
while IFS= read -r f; do
    n=$((n + 1))
    if [ ! -f "$2/$f" ]; then echo "only in $1: $f"; bad=$((bad + 1))
    elif ! cmp -s "$1/$f" "$2/$f"; then echo "differs: $f"; bad=$((bad + 1)); fi
done < <(list "$1")
extra=$(comm -13 <(list "$1") <(list "$2") | wc -l)
[ "$extra" -eq 0 ] || { comm -13 <(list "$1") <(list "$2") | sed "s|^|only in $2: |"; bad=$((bad + extra)); }
echo "compared $n files: $bad differ"
[ "$bad" -eq 0 ]
