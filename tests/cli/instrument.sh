#!/usr/bin/env bash
# instrument.sh — the accuracy benchmark's measuring instrument
# (tests/bench/accuracy.c) finds what it claims to: nothing in an image
# against itself, and a seam planted on one side of cube edges. A whole
# cube face (or, in a latlong, the middle of a side face) 10 % too bright
# makes the error jump across those edges: "jump across / beside" must
# see it, where a gain over the whole image (no seam) must read no more
# than 1.
. "$(dirname "$0")/lib.sh"

command -v oiiotool >/dev/null || { echo "SKIP: oiiotool not found"; exit 77; }

# fields PREFIX TRUTH TEST KIND: accuracy's numbers as shell variables
# rmse, edge, inside, across, beside.
fields() {
    set -- $(accuracy compare "$3" "$1" "$2" 1)
    rmse=$3 edge=$5 inside=$6 across=${10} beside=${11}
}
ratio_at_least() { awk -v a="$1" -v b="$2" -v r="$3" 'BEGIN { exit !(a >= r * b) }'; }
ratio_at_most() { awk -v a="$1" -v b="$2" -v r="$3" 'BEGIN { exit !(a <= r * b) }'; }

envgen -q --size 32 --projection cube --layout 6x1 --type float detail c.exr
envgen -q --size 128 --type float detail l.exr
oiiotool c.exr --mulc 1.1 -o cb.exr
oiiotool l.exr --mulc 1.1 -o lb.exr
# Cube: face +Y (the strip's third cell) brighter. Latlong 256 × 128: the
# part of face +Z between latitudes ±20° (its sides are the ±45°
# meridians, pixel columns 96 and 160).
oiiotool cb.exr --cut 32x32+64+0 c.exr --paste +64+0 -o cs.exr
oiiotool lb.exr --cut 64x28+96+50 l.exr --paste +96+50 -o ls.exr

for k in cube:c latlong:l; do
    kind=${k%%:*} f=${k#*:}
    fields $f.exr $f.exr $kind
    checks=$((checks + 1))
    [ "$rmse$edge$inside$across$beside" = "0.000000.000000.000000.000000.00000" ] ||
        fail "$kind against itself: rmse $rmse, edge $edge, inside $inside, jumps $across $beside"
    fields $f.exr ${f}s.exr $kind
    checks=$((checks + 1))
    ratio_at_least "$across" "$beside" 3 ||
        fail "$kind with a seam: jump across $across, beside $beside (want 3 times or more)"
    fields $f.exr ${f}b.exr $kind
    checks=$((checks + 1))
    ratio_at_most "$across" "$beside" 1 ||
        fail "$kind with a gain and no seam: jump across $across, beside $beside (want at most 1)"
done
finish
