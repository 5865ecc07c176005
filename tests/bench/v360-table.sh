#!/usr/bin/env bash
# The table of every FFmpeg v360 projection: our name, whether we read and
# write it, the test that compares it with v360, and the worst geometry
# error found there (pixels of the projection, the larger of |Δx| and
# |Δy|, on direction-encoded images with v360's nearest interpolation;
# "writes" is v360 making it from a panorama, "reads" v360 reading ours
# back into one, where v360's own reading rounds to the nearest texel:
# half a texel is its floor). Runs the two comparison tests from a build
# tree and prints markdown:
#
#     bash tests/bench/v360-table.sh [BUILD]   (default: build)
set -euo pipefail
build=${1:-build}
proj=$("$build/tests/test_proj_ffmpeg" | grep '^| ' | grep -v '^| projection\|^|---')
layout=$("$build/tests/test_layout_ffmpeg" | grep -- '->')
ffmpeg -version | head -1 | sed 's/^/v360 of: /'
echo
echo "| v360 | ours | we read | we write | test | v360 writes (e → P) | v360 reads (P → e) |"
echo "|---|---|---|---|---|---|---|"
# v360 name, our name, the name in the test's table (empty: none)
row() {
    local v=$1 ours=$2 in=$3 out=$4
    local lines a b
    lines=$(printf '%s\n' "$proj" | awk -F' \\| ' -v o="$ours" -v n="$v" \
        '{sub(/^\| /, ""); split($2, k, ":"); if ($1 == o && k[1] == n) print $3 "\t" $4}')
    if [ -n "$lines" ]; then
        a=$(printf '%s\n' "$lines" | cut -f1 | sed 's/ px//' | sort -g | tail -1)
        b=$(printf '%s\n' "$lines" | cut -f2 | sed 's/ px.*//' | grep -v cannot | sort -g | tail -1 || true)
        [ -n "$b" ] || b="(no v360 input)"
        [[ $b == *input* ]] || b="$b px"
        echo "| $v | $ours | $in | $out | test_proj_ffmpeg ($(printf '%s\n' "$lines" | wc -l) cases) | $a px | $b |"
    fi
}
row e latlong yes yes
for l in 3x2 6x1 1x6; do
    a=$(printf '%s\n' "$layout" | grep "^c$l -> $l\|^c$l:.* -> custom" | sed 's/.*max error \([0-9.]*\).*/\1/' | sort -g | tail -1)
    b=$(printf '%s\n' "$layout" | grep -- "-> c$l" | sed 's/.*max error \([0-9.]*\).*/\1/' | sort -g | tail -1)
    echo "| c$l | cube:$l | yes | yes | test_layout_ffmpeg (face pixels) | $a px | $b px |"
done
row eac eac yes yes
row flat persp yes yes
row dfisheye dfisheye yes yes
row barrel barrel yes yes
row sg sphstereo yes yes
row mercator mercator yes yes
row ball mirrorball yes yes
row hammer hammer yes yes
row sinusoidal sinusoidal yes yes
row fisheye fisheye-v360 yes yes
row pannini pannini yes yes
row cylindrical cylindrical yes yes
row perspective perspective yes yes
row tetrahedron tetrahedron yes yes
row barrelsplit barrelsplit yes yes
row tsp tsp yes yes
row hequirect hequirect yes yes
row equisolid equisolid-v360 yes yes
row og orthographic-v360 yes yes
row octahedron octahedron-v360 yes yes
row cylindricalea cylindricalea yes yes
