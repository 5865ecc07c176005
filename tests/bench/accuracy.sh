#!/usr/bin/env bash
# Filtering accuracy against an analytic ground truth, worldproj's filters
# side by side with FFmpeg's v360 and Hugin's nona in one run.
#
#   tests/bench/accuracy.sh [BUILD_DIR] [WORK_DIR]
#
# The scene is envgen's "detail" (0.3° checks turned 30° on a smooth sky, 0.1° lines,
# suns of radiance 100). Inputs and truths are envgen --filter supersample:
# the box average of n × n point samples of the scene over each pixel
# (n = 16, 256 samples, for images up to 0.4 Mpixel; n = 8, 64 samples, for
# the 4096 × 2048 panorama, the 1024 cubes and the 2048 × 1024 panorama, as
# n = 16 would take over half an hour on two cores). They are cached in
# WORK_DIR (default BUILD_DIR/bench-accuracy): delete it to remake them;
# the first run spends about 8 minutes on them, later runs none.
#
# Our supersample filter takes 16 × 16 samples in the 4:1 cases (the
# reference EWA is judged against) and 4 × 4 in the others, where 16 × 16
# would cost ten minutes and no accuracy: at 1:1 and in magnification an
# output pixel holds about one input texel.
#
# Every program reads the same pixels: the input divided by VMAX = 128 and
# rounded to 16-bit integers, as a PNG (ours, v360) or a TIFF with the same
# values (nona). Ours read it with --colorspace-in raw and write float EXR;
# v360 writes 16-bit PNG (rgb48); nona writes 16-bit TIFF. Every output is
# multiplied back by VMAX and compared with the float truth: RMSE and PSNR
# (peak 1, the sky's white) in linear light and after tone-mapping
# x / (1 + x), both weighted by each pixel's solid angle, and the mean tone-mapped |error| along the cube's edges
# (within 2 pixels of one: a cube output's face edges, a latlong output's
# crossings of its input cube's edges) against the band just inside them
# (2 to 8 pixels from an edge: about the same pixel size, scene and input
# scale), and the jump of the error between neighbouring pixels across an
# edge against its jump between neighbours beside one (a seam is an error
# that changes at the edge; both kinds of pair are one pixel apart),
# and along the ±180° meridian (a latlong's wrap-around) against the 0°
# and ±90° meridians, which the cube's symmetry makes alike, and in the
# pole rows — see accuracy.c. Time and peak memory are /usr/bin/time's %e and %M of one
# run (nona: the sum and maximum of its six single-face runs). Prints a
# Markdown table; redirect it to keep it.
#
# The issue-22 columns: "worst" is the largest |error| of a pixel's
# channel in linear light, "negative" the number of negative values in
# the output, "sun flux %" each of the scene's five suns' flux error
# (Σ value · solid angle within 1° of the sun, or 4 output pixels where
# that is more) against the same cap's flux in the input the program
# read (what a filter can keep; the truth's own 8 × 8 sampling of a sun
# differs from the input's by tenths of a percent), in
# wp_scene_detail_suns' order: +X/+Z edge, the corner +X+Y+Z, the
# latlong seam, 1.3° from the north pole, the horizon.
# The four cases are the issue's, at its sizes: A (latlong 4096 → cube
# 1024, about 1:1), B (→ cube 256, 4:1), C (cube 1024 → latlong 2048,
# mild) and D (→ latlong 512, 8:1).
#
# FILTERS="ewa bilinear" limits our rows to those filters, V360="cubic
# lanczos" and NONA="1 2 4 7" (PanoTools' interpolator numbers: 1
# spline16, 2 spline36, 4 spline64, 3 sinc256, 7 sinc1024, 0 poly3, 5
# bilinear, 6 nearest) the peers', and PEERS=0 leaves out v360 and nona (to rerun only what a change to our filters
# can move; the other rows of a committed table stay valid); CASES="B D"
# runs only those of the four cases.
set -eu
src=$(cd "$(dirname "$0")/../.." && pwd)
build=$(cd "${1:-$src/build}" && pwd)
work=${2:-$build/bench-accuracy}
T=$build/tools
A=$build/tests/accuracy
VMAX=128
mkdir -p "$work"
cd "$work"

gen() { # N OUT ENVGEN_ARGS...: a cached pixel-area integral of the scene
    local n=$1 out=$2
    shift 2
    [ -f "$out" ] || {
        "$T/envgen" --quiet --supersample "$n" --type float "$@" detail "$out.tmp.exr"
        mv "$out.tmp.exr" "$out"
    }
}
gen 16 truth_l512.exr --size 256
gen 16 truth_c256.exr --projection cube --layout 6x1 --size 256
gen 8 in_ll.exr --size 2048
gen 8 truth_l2048.exr --size 1024
gen 8 in_c1024.exr --projection cube --layout 6x1 --size 1024
for f in in_ll in_c1024; do
    [ -f $f.png ] || "$A" quantize $f.exr $f.png $VMAX
    [ -f $f.tif ] || oiiotool $f.png -d uint16 -o $f.tif
done

# run OUT COMMAND...: runs it, sets tm="wall s" mem="peak MiB"
run() {
    /usr/bin/time -f "%e %M" -o t.txt "${@:2}" >/dev/null 2>err.txt ||
        { cat err.txt >&2; return 1; }
    read -r tm mem < t.txt
    mem=$((mem / 1024))
}

row() { # CASE PROGRAM KIND TRUTH OUTPUT SCALE: the case's input is $inkind $input
    local m
    m=$("$A" compare "$3" "$4" "$5" "$6" "$inkind" "$input" $VMAX)
    set -- "$1" "$2" $m
    awk -v c="$1" -v p="$2" -v r="$3" -v pl="$4" -v rt="$5" -v pt="$6" \
        -v b="$7" -v i="$8" -v w="$9" -v l="${10}" -v po="${11}" \
        -v ja="${12}" -v jb="${13}" -v worst="${14}" -v neg="${15}" \
        -v suns="${*:16}" -v tm="$tm" -v mem="$mem" 'BEGIN {
        pole = po < 0 ? "–" : sprintf("%.4f", po)
        n = split(suns, f, " ")
        flux = ""
        for (k = 1; k <= n; k++)
            flux = flux (k > 1 ? " " : "") sprintf("%+.2f", f[k])
        printf "| %s | %s | %.4f | %.2f | %.4f | %.2f | %.4f | %.4f | %.2f | %.2f | %.2f | %s | %.1f | %d | %s | %.2f | %d |\n",
               c, p, r, pl, rt, pt, b, i, b / i, ja / jb, w / l, pole, worst, neg, flux, tm, mem }'
}

ours() { # CASE TOOL KIND TRUTH INPUT SUPERSAMPLE ARGS...
    local c=$1 tool=$2 kind=$3 truth=$4 in=$5 n=$6 f
    shift 6
    for f in ${FILTERS:-nearest bilinear bicubic lanczos lanczos3 spline16 spline36 spline64 supersample ewa}; do
        local extra=() name=$f
        [ $f = supersample ] && extra=(--supersample "$n") name="$f $n"
        run o.exr "$T/$tool" --quiet --colorspace-in raw --type float \
            --filter $f "${extra[@]}" --layout 6x1 "$@" "$in" o.exr
        row "$c" "$tool $name" "$kind" "$truth" o.exr $VMAX
    done
}

v360() { # CASE KIND TRUTH INPUT FILTERSPEC
    [ "${PEERS:-1}" = 0 ] && return
    local c=$1 kind=$2 truth=$3 in=$4 spec=$5 i
    for i in ${V360:-near line lagrange9 cubic lanczos spline16 gauss mitchell}; do
        run o.png ffmpeg -v error -y -i "$in" -vf "v360=$spec:interp=$i" \
            -pix_fmt rgb48be o.png
        row "$c" "v360 $i" "$kind" "$truth" o.png $VMAX
    done
}

nona_cube() { # CASE TRUTH INPUT W H N
    [ "${PEERS:-1}" = 0 ] && return
    local c=$1 truth=$2 in=$3 w=$4 h=$5 n=$6 i k f y p t0 m0
    # PanoTools' interpolators (the m line's i), and nona's faces in the
    # strip's order r l u d f b with the transform that lands each on the
    # strip (found with "accuracy orient").
    local names=(poly3 spline16 spline36 sinc256 spline64 bilinear nearest sinc1024)
    local views=("-90 0" "90 0" "0 -90" "0 90" "0 0" "180 0") turn=(0 0 0 0 0 0)
    for i in ${NONA:-6 5 0 1 2 4 3 7}; do
        t0=0 m0=0
        for k in 0 1 2 3 4 5; do
            set -- ${views[$k]}
            y=$1 p=$2
            cat > face.pto <<PTO
p f0 w$n h$n v90 E0 R0 n"TIFF_m c:NONE"
m i$i
i w$w h$h f4 v360 Ra0 Rb0 Rc0 Rd0 Re0 Eev0 Er1 Eb1 r0 p$p y$y TrX0 TrY0 TrZ0 j0 a0 b0 c0 d0 e0 g0 t0 Va1 Vb0 Vc0 Vd0 Vx0 Vy0 Vm0 n"$in"
PTO
            run face$k nona -o face$k -m TIFF_m face.pto
            t0=$(awk -v a="$t0" -v b="$tm" 'BEGIN { print a + b }')
            m0=$((mem > m0 ? mem : m0))
        done
        f=(face00000.tif face10000.tif face20000.tif face30000.tif face40000.tif face50000.tif)
        "$A" strip o.exr $n ${f[0]} ${turn[0]} ${f[1]} ${turn[1]} ${f[2]} ${turn[2]} \
            ${f[3]} ${turn[3]} ${f[4]} ${turn[4]} ${f[5]} ${turn[5]}
        tm=$t0 mem=$m0
        row "$c" "nona ${names[$i]} (6 runs)" cube "$truth" o.exr $VMAX
    done
}

want() { # CASE_NAME: whether CASES (default all) holds its letter
    case " ${CASES:-A B C D} " in *" ${1%%:*} "*) return 0 ;; esac
    return 1
}

echo "Scene: envgen detail; inputs 16-bit (linear / $VMAX); $(nproc) cores; one run each."
echo
echo "| case | program | RMSE | PSNR dB | RMSE tm | PSNR tm dB | edge | inside | edge / inside | jump across / beside | wrap / like | poles | worst | negative | sun flux % | wall s | peak MiB |"
echo "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"
# The 4:1 cases first: they hold the targets.
for n in 256 1024; do
    truth=truth_c$n.exr
    [ $n = 1024 ] && truth=in_c1024.exr
    c="latlong 4096×2048 → cube $n"
    [ $n = 1024 ] && c="A: $c" || c="B: $c"
    want "$c" || continue
    ss=4
    [ $n = 256 ] && ss=16
    inkind=latlong input=in_ll.png
    ours "$c" latlong2cube cube $truth in_ll.png $ss --size $n
    v360 "$c" cube $truth in_ll.png "e:c6x1:w=$((6 * n)):h=$n"
    nona_cube "$c" $truth in_ll.tif 4096 2048 $n
done
for h in 1024 256; do
    w=$((2 * h))
    c="cube 1024 → latlong $w×$h"
    [ $h = 1024 ] && c="C: $c" ss=4
    [ $h = 256 ] && c="D: $c" ss=16
    want "$c" || continue
    truth=truth_l$w.exr inkind=cube input=in_c1024.png
    ours "$c" cube2latlong latlong $truth in_c1024.png $ss --size ${w}x$h
    v360 "$c" latlong $truth in_c1024.png "c6x1:e:w=$w:h=$h"
done
