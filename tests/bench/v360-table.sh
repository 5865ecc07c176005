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

# ---- through envconvert, with its default filter (EWA) -------------------
# Every v360 projection written and read by envconvert with no --filter,
# against v360 (interp=linear, so that its nearest texel is not what is
# measured) on a 2048×1024 direction-encoded panorama (fine enough that
# v360's texel-centre conventions are a small fraction of an output
# pixel). v360 clamps negative samples (it converts to 16-bit integers),
# so its inputs hold (d + 1)/2 and its outputs are decoded back (oiiotool);
# where it maps nothing (alpha_mask; its samples made 0) is not compared,
# nor where ours is unseen (alpha 0).
# Columns, in pixels (median / 99th percentile; wpcheck dirdiff: angles in
# units of the neighbouring pixel's, so cube edges and cuts drop out):
#   writes: envconvert e → P against v360 e → P, in pixels of P;
#   reads: envconvert reading v360's P back to a 512×256 panorama, against
#   the panorama's own directions, in its pixels;
#   v360 reads ours: v360 reading envconvert's P, the same way.
build=$(cd "$build" && pwd)
export PATH="$build/tools:$build/tests:$PATH"
work=$(mktemp -d "${TMPDIR:-/tmp}/v360-table.XXXXXX")
trap 'rm -rf "$work"' EXIT
(
cd "$work"
envgen --size 1024 directions d.exr
envgen --size 256 directions truth.exr
oiiotool d.exr --addc 1 --mulc 0.5 -o enc.exr
ff() { # IN OUT FILTER: v360 on an encoded copy of IN, decoded into OUT,
        # with alpha 0 where v360 maps nothing (alpha_mask)
    oiiotool "$1" --ch R,G,B --addc 1 --mulc 0.5 -o ff_in.exr
    ffmpeg -nostdin -v error -y -i ff_in.exr -vf "v360=$3:alpha_mask=1" -c:v exr \
        -pix_fmt gbrapf32le ff_out.exr
    oiiotool ff_out.exr --mulc 2,2,2,1 --subc 1,1,1,0 --premult -o "$2"
}
med() { sed 's/median \([0-9.]*\) p99 \([0-9.]*\).*/\1 \/ \2/'; }
echo
echo "Through envconvert with its default filter (EWA), against v360 (interp=linear), pixels, median / 99th percentile:"
echo
echo "| v360 | envconvert --to / --from | writes (e → P) | reads (P → e) | v360 reads ours |"
echo "|---|---|---|---|---|"
# v360 name, our name, W×H, v360's options for P, ours for writing and reading
while read -r v ours size vopt oout oin; do
    [ "$vopt" = - ] && vopt=
    [ "$oout" = - ] && oout=
    [ "$oin" = - ] && oin=
    w=${size%x*} h=${size#*x}
    osize=$size
    case $ours in cube:3x2) osize=$((w / 3));; cube:6x1) osize=$((w / 6));; cube:1x6) osize=$w;; esac
    # shellcheck disable=SC2086
    envconvert --to "$ours" --size "$osize" $oout d.exr ours.exr
    ff d.exr theirs.exr "e:$v:w=$w:h=$h:interp=linear$vopt"
    wr=$(wpcheck dirdiff ours.exr theirs.exr | med)
    # shellcheck disable=SC2086
    envconvert --from "$ours" $oin --to e --size 256 theirs.exr back.exr
    rd=$(wpcheck dirdiff back.exr truth.exr | med)
    if [ "$v" = perspective ]; then
        vr="(v360 has no input)"
    else
        ivopt=$(printf '%s' "$vopt" | sed 's/:\([hv]\)_fov/:i\1_fov/g')
        ff ours.exr vback.exr "$v:e:w=512:h=256:interp=linear$ivopt"
        vr=$(wpcheck dirdiff vback.exr truth.exr | med)
    fi
    echo "| $v | $ours $oout | $wr | $rd | $vr |"
done <<'ROWS'
e latlong 512x256 - - -
c3x2 cube:3x2 384x256 - - -
c6x1 cube:6x1 768x128 - - -
c1x6 cube:1x6 128x768 - - -
eac eac 384x256 - - -
flat persp 256x256 :h_fov=90:v_fov=90 --out-fov=90 --in-fov=90
dfisheye dfisheye 512x256 :h_fov=180:v_fov=180 --out-fov=180 --in-fov=180
barrel barrel 640x256 - - -
sg sphstereo 256x256 :h_fov=300:v_fov=300 --out-fov=300 --in-fov=300
mercator mercator 256x256 - - -
ball mirrorball 256x256 - - -
hammer hammer 512x256 - - -
sinusoidal sinusoidal 512x256 - - -
fisheye fisheye-v360 256x256 - - -
pannini pannini 256x256 - - -
cylindrical cylindrical 512x256 :h_fov=360:v_fov=90 - -
perspective perspective 256x256 - - -
tetrahedron tetrahedron 512x256 - - -
barrelsplit barrelsplit 384x256 - - -
tsp tsp 512x256 - - -
hequirect hequirect 256x256 - - -
equisolid equisolid-v360 256x256 - - -
og orthographic-v360 256x256 - - -
octahedron octahedron-v360 256x256 - - -
cylindricalea cylindricalea 512x256 - - -
ROWS
)
