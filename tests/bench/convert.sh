#!/usr/bin/env bash
# Conversion speed, side by side in one run: worldproj's latlong2cube and
# cube2latlong against FFmpeg's v360 and Hugin's nona on the same files.
#
#   tests/bench/convert.sh [BUILD_DIR] [RUNS]    (SIZES="4096 8192" by default)
#
# Cases: a 4096×2048 panorama → six 1024² faces (6×1 strip) and back, and
# 8192×4096 → 2048² faces. The input is ../shared/data/pannellum's
# examplepano.jpg when present (a real 4096×2048 photograph; its 8192
# version is an upscale), else a generated chart. Every program reads the
# same 8-bit JPEG and writes an 8-bit PNG (nona writes TIFF: it has no PNG
# writer), so that all pay the same decode and encode. nona renders one
# perspective view per run; its time is the sum of six runs, one per face.
# A third case per size is the pipe format: a linear half-float EXR
# (made from the JPEG) to an EXR strip, ours against v360 (which writes
# float EXR). After the table, each case's ratios against issue 8's
# targets: the fastest peer over ours bilinear, and the fastest peer's
# bilinear over our default (EWA).
# Reports the median wall time of RUNS runs (default 3), CPU time (user +
# system) and peak memory of the median run, and each peer's time divided
# by ours. Prints a Markdown table; redirect it to keep it.
set -eu
src=$(cd "$(dirname "$0")/../.." && pwd)
build=$(cd "${1:-$src/build}" && pwd)
runs=${2:-3}
T=$build/tools
data=${WORLDPROJ_DATA:-$src/../shared/data}
work=$(mktemp -d "${TMPDIR:-/tmp}/wpbench.XXXXXX")
trap 'rm -rf "$work"' EXIT
cd "$work"

if [ -f "$data/pannellum/examplepano.jpg" ]; then
    cp "$data/pannellum/examplepano.jpg" p4096.jpg
    what="pannellum/examplepano.jpg"
else
    "$T/envgen" --size 2048 --type uint8 grid p4096.png >/dev/null
    oiiotool p4096.png -o p4096.jpg
    what="envgen grid"
fi
sizes=${SIZES:-4096 8192}
case " $sizes " in *" 8192 "*) oiiotool p4096.jpg --resize 8192x4096 -o p8192.jpg ;; esac

# time_cmd NAME COMMAND... → "wall cpu maxrss_kb" of the median run
measure() {
    local i line
    : > times.txt
    for i in $(seq "$runs"); do
        /usr/bin/time -f "%e %U %S %M" -o t.txt "$@" >/dev/null 2>err.txt || { cat err.txt >&2; return 1; }
        awk '{printf "%s %.2f %s\n", $1, $2 + $3, $4}' t.txt >> times.txt
    done
    sort -n times.txt | sed -n "$(( (runs + 1) / 2 ))p"
}

nona_faces() { # INPUT W H FACE
    local in=$1 w=$2 h=$3 n=$4 f y p
    for f in "0 0" "90 0" "180 0" "-90 0" "0 90" "0 -90"; do
        set -- $f
        y=$1 p=$2
        cat > face.pto <<PTO
p f0 w$n h$n v90 E0 R0 n"TIFF_m c:NONE"
m i0
i w$w h$h f4 v360 Ra0 Rb0 Rc0 Rd0 Re0 Eev0 Er1 Eb1 r0 p$p y$y TrX0 TrY0 TrZ0 j0 a0 b0 c0 d0 e0 g0 t0 Va1 Vb0 Vc0 Vd0 Vx0 Vy0 Vm0 n"$in"
PTO
        nona -o face_$y_$p -m TIFF face.pto
    done
}
export -f nona_faces

row() { # CASE PROGRAM "wall cpu rss" OURS_WALL
    set -- "$1" "$2" $3 "$4"
    local ratio
    ratio=$(awk -v a="$3" -v b="$6" 'BEGIN { printf "%.2f", a / b }')
    printf '| %s | %s | %.2f | %.2f | %d | %s |\n' "$1" "$2" "$3" "$4" $(($5 / 1024)) "$ratio"
}

# The issue's targets, per case, from the walls kept in summary.txt:
# ours bilinear ≥ 4 × faster than the fastest peer (any interpolator), and
# ours with the default EWA faster than every peer's bilinear.
: > "$work/summary.txt"
keep() { echo "$1|$2|${3%% *}" >> "$work/summary.txt"; } # CASE KIND WALL...
base() { # CASE PROGRAM COMMAND...: ours bilinear, the case's yardstick (sets ow)
    local c=$1 p=$2 r
    shift 2
    r=$(measure "$@")
    ow=${r%% *}
    keep "$c" ours-bilinear "$r"
    row "$c" "$p" "$r" "$ow"
}
peer() { # CASE PROGRAM KIND COMMAND...
    local c=$1 p=$2 k=$3 r
    shift 3
    r=$(measure "$@")
    keep "$c" "$k" "$r"
    row "$c" "$p" "$r" "$ow"
}

echo "Input: $what; $(nproc) cores; $runs runs each, median shown."
echo
echo "| case | program | wall s | CPU s | peak MiB | time / ours |"
echo "|---|---|---|---|---|---|"
for n in $sizes; do
    w=$n h=$((n / 2)) face=$((n / 4))
    c="latlong $w×$h → 6×${face}² (6x1 PNG)"
    base "$c" "latlong2cube bilinear" "$T/latlong2cube" --quiet --filter bilinear --layout 6x1 --size $face p$n.jpg ours.png
    peer "$c" "latlong2cube ewa (default)" ours-ewa "$T/latlong2cube" --quiet --layout 6x1 --size $face p$n.jpg ours.png
    peer "$c" "latlong2cube bicubic" ours-other "$T/latlong2cube" --quiet --filter bicubic --layout 6x1 --size $face p$n.jpg ours.png
    peer "$c" "ffmpeg v360 bilinear" peer-bilinear ffmpeg -v error -y -i p$n.jpg -vf v360=e:c6x1:interp=linear:w=$((6 * face)):h=$face ff.png
    peer "$c" "ffmpeg v360 bicubic" peer-other ffmpeg -v error -y -i p$n.jpg -vf v360=e:c6x1:interp=cubic:w=$((6 * face)):h=$face ff.png
    peer "$c" "nona bilinear (6 runs)" peer-bilinear bash -c "nona_faces p$n.jpg $w $h $face"
    "$T/latlong2cube" --quiet --layout 6x1 --size $face p$n.jpg cube$n.png
    c="6×${face}² (6x1 PNG) → latlong $w×$h"
    base "$c" "cube2latlong bilinear" "$T/cube2latlong" --quiet --filter bilinear --size ${w}x$h cube$n.png back.png
    peer "$c" "cube2latlong ewa (default)" ours-ewa "$T/cube2latlong" --quiet --size ${w}x$h cube$n.png back.png
    peer "$c" "ffmpeg v360 bilinear" peer-bilinear ffmpeg -v error -y -i cube$n.png -vf v360=c6x1:e:interp=linear:w=$w:h=$h ff.png
    # The pipe format: linear half-float EXR in and out (v360 writes float).
    [ -f p$n.exr ] || oiiotool p$n.jpg --colorconvert sRGB linear -d half -o p$n.exr
    c="latlong $w×$h → 6×${face}² (EXR half, zip)"
    base "$c" "latlong2cube bilinear" "$T/latlong2cube" --quiet --filter bilinear --layout 6x1 --size $face p$n.exr ours.exr
    peer "$c" "latlong2cube ewa (default)" ours-ewa "$T/latlong2cube" --quiet --layout 6x1 --size $face p$n.exr ours.exr
    peer "$c" "ffmpeg v360 bilinear" peer-bilinear ffmpeg -v error -y -i p$n.exr -vf v360=e:c6x1:interp=linear:w=$((6 * face)):h=$face -c:v exr ff.exr
done
echo
echo "Against the targets (walls of this run):"
echo
awk -F'|' '
    { c[$1] = 1; if (!($1 in order)) { order[$1] = ++n; name[n] = $1 } }
    $2 == "ours-bilinear" { ob[$1] = $3 }
    $2 == "ours-ewa" { oe[$1] = $3 }
    $2 ~ /^peer/ { if (!($1 in fast) || $3 < fast[$1]) fast[$1] = $3 }
    $2 == "peer-bilinear" { if (!($1 in fastb) || $3 < fastb[$1]) fastb[$1] = $3 }
    END {
        for (i = 1; i <= n; i++) {
            k = name[i]
            printf "- %s: fastest peer / ours bilinear = %.2f (target ≥ 4); fastest peer bilinear / ours ewa = %.2f (target > 1)\n", k, fast[k] / ob[k], fastb[k] / oe[k]
        }
    }' "$work/summary.txt"
