#!/usr/bin/env bash
# Issue 24's cases A–F side by side in one run: worldproj against FFmpeg's
# v360, Hugin's nona and cmft, end to end (seconds of wall time, inputs
# read from the page cache), printed as the issue's table with ratios.
#
#   tests/bench/peers.sh [BUILD_DIR]
#
# Environment: CMFT (the cmft binary) or CMFT_SRC (cmft's source tree:
# its release binary when built there, else built here with its own
# makefiles into $CMFT_BUILD, default BUILD_DIR/cmft); without either, or
# when the build fails, cmft is skipped, saying so. CASES: the cases to
# run (default ABCDEF; e.g. CASES=B checks the script on one case, and
# makes only that case's inputs). RUNS_SMALL / RUNS_BIG: runs per case, median shown
# (default 5 for A–D, 3 for E–F); RUNS_SAME: runs of the peers in the
# same formats (default 1: nona alone takes minutes a case). SCALE=8 divides every size by 8 (a
# quick check of the script, not a measurement).
#
# Cases (the input is ../shared/data/pannellum's examplepano.jpg, a real
# 4096×2048 photograph, made linear float; its 8192 version an upscale):
#   A latlong 4096 → 6×1024²   B latlong 4096 → 6×256²
#   C 6×1024² → latlong 2048   D 6×1024² → latlong 512
#   E latlong 8192 → 6×2048²   F 6×2048² → latlong 8192
# Each program first in its fastest format:
#   ffmpeg v360   raw 16-bit planar frames in and out (gbrp16le), nearest
#                 and bilinear;
#   nona          float TIFF in and out, one run per cube face (six runs
#                 for A, B, E), the six faces as six images for C, D, F;
#   cmft          DDS RGBA32F in and out (--filter none, --srcFaceSize
#                 for the face size; a latlong output is 4 faces wide);
#   ours          uncompressed float EXR in and out, bilinear and the
#                 default filter (EWA); and the default with the default
#                 output compression (zip) as a user gets it.
# Then every program with the same formats, float EXR in and out (cmft
# reads no EXR and writes none: it keeps DDS there, marked).
set -eu
src=$(cd "$(dirname "$0")/../.." && pwd)
build=$(cd "${1:-$src/build}" && pwd)
T=$build/tools
data=${WORLDPROJ_DATA:-$src/../shared/data}
scale=${SCALE:-1}
rs=${RUNS_SMALL:-5} rb=${RUNS_BIG:-3} rsame=${RUNS_SAME:-1}
work=$(mktemp -d "${TMPDIR:-/tmp}/wppeers.XXXXXX")
trap 'rm -rf "$work"' EXIT

# cmft: given, or built from its source with its own makefiles.
cmft=${CMFT:-}
if [ -z "$cmft" ] && [ -n "${CMFT_SRC:-}" ] &&
    [ -x "$CMFT_SRC/_build/linux64_gcc/bin/cmftRelease" ]; then
    cmft=$CMFT_SRC/_build/linux64_gcc/bin/cmftRelease
elif [ -z "$cmft" ] && [ -n "${CMFT_SRC:-}" ]; then
    cb=${CMFT_BUILD:-$build/cmft}
    cmft=$cb/src/_build/linux64_gcc/bin/cmftRelease
    if [ ! -x "$cmft" ]; then
        echo "building cmft from $CMFT_SRC in $cb (make linux-release64) ..." >&2
        rm -rf "$cb" && mkdir -p "$cb" && cp -r "$CMFT_SRC" "$cb/src"
        (cd "$cb/src" && make linux-release64 -j2) > "$cb/build.log" 2>&1 ||
            { echo "cmft did not build (see $cb/build.log): skipped" >&2; cmft=; }
    fi
fi
if [ -n "$cmft" ] && [ ! -x "$cmft" ]; then
    echo "CMFT=$cmft is not an executable: cmft skipped" >&2
    cmft=
fi
[ -n "$cmft" ] || echo "cmft not given (CMFT=binary or CMFT_SRC=source tree): skipped" >&2

cases=${CASES:-ABCDEF}
want() { case "$cases" in *[$1]*) return 0 ;; esac; return 1; } # any of the cases $1
cd "$work"
s() { echo $(($1 / scale)); } # a size, scaled
if [ -f "$data/pannellum/examplepano.jpg" ]; then
    what="pannellum/examplepano.jpg"
    oiiotool "$data/pannellum/examplepano.jpg" --colorconvert sRGB linear -d float \
        --resize "$(s 4096)x$(s 2048)" --compression none -o p4096.exr
else
    what="envgen sky"
    "$T/envgen" --quiet --size "$(s 2048)" --type float --compression none sky p4096.exr
fi
inputs=
want AB && inputs="$inputs p4096"
want CD && inputs="$inputs c1024"
want E && inputs="$inputs p8192"
want F && inputs="$inputs c2048"
want EF && oiiotool p4096.exr --resize "$(s 8192)x$(s 4096)" -d float --compression none -o p8192.exr
for f in 1024 2048; do
    case "$inputs" in *c$f*)
        "$T/latlong2cube" --quiet --filter bilinear --layout 6x1 --size "$(s $f)" --type float \
            --compression none p$((f * 4)).exr c$f.exr ;;
    esac
done
# Each program's own formats, made from the same pixels.
for b in $inputs; do
    read -r w h < <(oiiotool --info "$b.exr" | sed 's/.*: *\([0-9]*\) x *\([0-9]*\),.*/\1 \2/')
    echo "$w $h" > "$b.size"
    ffmpeg -v error -y -i "$b.exr" -f rawvideo -pix_fmt gbrp16le "$b.raw"
    oiiotool "$b.exr" -d float --compression none -o "$b.tif"
    case $b in c*) # nona's six face images
        f=$(cut -d' ' -f2 $b.size)
        for i in 0 1 2 3 4 5; do
            oiiotool $b.exr --crop "${f}x$f+$((i * f))+0" --origin +0+0 --fullpixels -d float \
                --compression none -o ${b}_$i.tif
            oiiotool ${b}_$i.tif --compression none -o ${b}_$i.exr
        done ;;
    esac
    if [ -n "$cmft" ]; then # cmft's DDS: a panorama as is, a cube as 1×6 faces
        case $b in
        p*) "$T/envconvert" --quiet --to latlong --type float $b.exr $b.dds ;;
        c*) f=$(cut -d' ' -f2 $b.size)
            "$T/latlong2cube" --quiet --filter bilinear --layout 1x6 --type float \
                --size "$f" p$((${b#c} * 4)).exr $b.dds ;;
        esac
    fi
done

# median wall seconds of RUNS runs of a command
wall() {
    local runs=$1 i
    shift
    for ((i = 0; i < runs; i++)); do
        /usr/bin/time -f "%e" -o t.txt "$@" >/dev/null 2>err.txt ||
            { echo "failed: $*" >&2; cat err.txt >&2; echo nan; return; }
        cat t.txt
    done | sort -n | awk '{ v[NR] = $1 } END { print v[int((NR + 1) / 2)] }'
}

# nona: six runs, one face each (INPUT W H FACE FORMAT EXT)
nona_to_cube() {
    local in=$1 w=$2 h=$3 n=$4 m=$5 yp y p
    for yp in "0 0" "90 0" "180 0" "-90 0" "0 90" "0 -90"; do
        read -r y p <<< "$yp"
        cat > face.pto <<PTO
p f0 w$n h$n v90 E0 R0 n"$m c:NONE"
m i0
i w$w h$h f4 v360 Ra0 Rb0 Rc0 Rd0 Re0 Eev0 Er1 Eb1 r0 p$p y$y TrX0 TrY0 TrZ0 j0 a0 b0 c0 d0 e0 g0 t0 Va1 Vb0 Vc0 Vd0 Vx0 Vy0 Vm0 n"$in"
PTO
        nona -o face_$y_$p -m "${m%% *}" face.pto
    done
}
# nona: the six faces (BASE_i.EXT) to one W×H panorama
nona_to_latlong() {
    local base=$1 f=$2 w=$3 h=$4 m=$5 ext=$6 i=0 yp y p
    echo "p f2 w$w h$h v360 E0 R0 n\"$m c:NONE\"" > pano.pto
    echo "m i0" >> pano.pto
    for yp in "0 0" "90 0" "180 0" "-90 0" "0 90" "0 -90"; do
        read -r y p <<< "$yp"
        echo "i w$f h$f f0 v90 Ra0 Rb0 Rc0 Rd0 Re0 Eev0 Er1 Eb1 r0 p$p y$y TrX0 TrY0 TrZ0 j0 a0 b0 c0 d0 e0 g0 t0 Va1 Vb0 Vc0 Vd0 Vx0 Vy0 Vm0 n\"${base}_$i.$ext\"" >> pano.pto
        i=$((i + 1))
    done
    nona -o pano -m "$m" pano.pto
}
export -f nona_to_cube nona_to_latlong

: > rows.txt
row() { echo "$1|$2|$3|$4" >> rows.txt; } # CASE SET PROGRAM SECONDS
run_case() { # CASE RUNS KIND IN OUT_FACE_OR_WIDTH
    local c=$1 r=$2 kind=$3 in=$4 o=$5 w h ow oh f
    read -r w h < $in.size
    if [ "$kind" = tocube ]; then
        f=$(s $o) ow=$((6 * $(s $o))) oh=$(s $o)
        row "$c" fast "ours bilinear" "$(wall $r "$T/latlong2cube" --quiet --filter bilinear --layout 6x1 --size $f --compression none $in.exr o.exr)"
        row "$c" fast "ours default (EWA)" "$(wall $r "$T/latlong2cube" --quiet --layout 6x1 --size $f --compression none $in.exr o.exr)"
        row "$c" fast "ours default, zip out" "$(wall $r "$T/latlong2cube" --quiet --layout 6x1 --size $f $in.exr o.exr)"
        for i in nearest linear; do
            row "$c" fast "v360 $i" "$(wall $r ffmpeg -v error -y -f rawvideo -pix_fmt gbrp16le -s ${w}x$h -i $in.raw -vf v360=e:c6x1:interp=$i:w=$ow:h=$oh -f rawvideo -pix_fmt gbrp16le o.raw)"
            row "$c" same "v360 $i" "$(wall $rsame ffmpeg -v error -y -i $in.exr -vf v360=e:c6x1:interp=$i:w=$ow:h=$oh -c:v exr -compression none -format float o.exr)"
        done
        row "$c" fast "nona (6 runs)" "$(wall $r bash -c "nona_to_cube $in.tif $w $h $f 'TIFF_m'")"
        row "$c" same "nona (6 runs)" "$(wall $rsame bash -c "nona_to_cube $in.exr $w $h $f 'EXR_m'")"
        [ -z "$cmft" ] || row "$c" fast "cmft" "$(wall $r "$cmft" --input $in.dds --filter none --srcFaceSize $f --outputNum 1 --output0 o --output0params dds,rgba32f,cubemap --silent)"
    else
        ow=$(s $o) oh=$(($(s $o) / 2)) f=$(cut -d' ' -f2 $in.size)
        row "$c" fast "ours bilinear" "$(wall $r "$T/cube2latlong" --quiet --filter bilinear --size ${ow}x$oh --compression none $in.exr o.exr)"
        row "$c" fast "ours default (EWA)" "$(wall $r "$T/cube2latlong" --quiet --size ${ow}x$oh --compression none $in.exr o.exr)"
        row "$c" fast "ours default, zip out" "$(wall $r "$T/cube2latlong" --quiet --size ${ow}x$oh $in.exr o.exr)"
        for i in nearest linear; do
            row "$c" fast "v360 $i" "$(wall $r ffmpeg -v error -y -f rawvideo -pix_fmt gbrp16le -s ${w}x$h -i $in.raw -vf v360=c6x1:e:interp=$i:w=$ow:h=$oh -f rawvideo -pix_fmt gbrp16le o.raw)"
            row "$c" same "v360 $i" "$(wall $rsame ffmpeg -v error -y -i $in.exr -vf v360=c6x1:e:interp=$i:w=$ow:h=$oh -c:v exr -compression none -format float o.exr)"
        done
        row "$c" fast "nona" "$(wall $r bash -c "nona_to_latlong $in $f $ow $oh TIFF tif")"
        row "$c" same "nona" "$(wall $rsame bash -c "nona_to_latlong $in $f $ow $oh EXR exr")"
        [ -z "$cmft" ] || row "$c" fast "cmft" "$(wall $r "$cmft" --input $in.dds --filter none --srcFaceSize $((ow / 4)) --outputNum 1 --output0 o --output0params dds,rgba32f,latlong --silent)"
    fi
}

echo "# Issue 24's cases: worldproj against v360, nona and cmft"
echo
echo "$(date -u '+%Y-%m-%d %H:%M') UTC, $(nproc) cores, load $(cut -d' ' -f1-3 /proc/loadavg) at start;"
echo "input $what; cases $cases; medians of $rs runs (A–D) and $rb (E–F); seconds, end to end."
[ "$scale" = 1 ] || echo "SCALE=$scale: every size divided by $scale (a check of the script, not a measurement)."
[ -n "$cmft" ] || echo "cmft: not run (CMFT or CMFT_SRC not given)."
echo
want A && run_case "A latlong 4096 → 6×1024²" $rs tocube p4096 1024
want B && run_case "B latlong 4096 → 6×256²" $rs tocube p4096 256
want C && run_case "C 6×1024² → latlong 2048" $rs tolatlong c1024 2048
want D && run_case "D 6×1024² → latlong 512" $rs tolatlong c1024 512
want E && run_case "E latlong 8192 → 6×2048²" $rb tocube p8192 2048
want F && run_case "F 6×2048² → latlong 8192" $rb tolatlong c2048 8192
echo "load $(cut -d' ' -f1-3 /proc/loadavg) at the end."
echo
table() { # SET TITLE
    echo "### $2"
    echo
    echo "| case | fastest peer | ours bilinear | ours default (EWA) | default, zip out | fastest ÷ default | fastest ÷ bilinear | fastest ÷ default with zip |"
    echo "|---|---|---|---|---|---|---|---|"
    awk -F'|' -v set="$1" '
        { if (!($1 in seen)) { seen[$1] = 1; order[++n] = $1 } }
        $2 == "fast" && $3 == "ours bilinear" { b[$1] = $4 }
        $2 == "fast" && $3 == "ours default (EWA)" { e[$1] = $4 }
        $2 == "fast" && $3 == "ours default, zip out" { z[$1] = $4 }
        $3 !~ /^ours/ && ($2 == set || (set == "same" && $3 == "cmft")) && $4 != "nan" {
            if (!($1 in best) || $4 + 0 < best[$1] + 0) { best[$1] = $4; who[$1] = $3 }
            all[$1] = all[$1] (all[$1] == "" ? "" : ", ") $3 " " $4
        }
        END {
            for (i = 1; i <= n; i++) {
                k = order[i]
                printf "| %s | %s %s (%s) | %s | %s | %s | %.2f× | %.2f× | %.2f× |\n", k, who[k], best[k], all[k], b[k], e[k], z[k], best[k] / e[k], best[k] / b[k], best[k] / z[k]
            }
        }' rows.txt
    echo
}
table fast "Each program in its fastest format (ours: uncompressed float EXR; v360: raw 16-bit planar; nona: float TIFF; cmft: DDS RGBA32F)"
table same "The same formats for all: float EXR in and out (cmft: DDS RGBA32F, it has no EXR reader or writer; v360 and nona $rsame run(s) each); ours as above"
echo "Ratios above 1 are ours faster (the issue's targets: default ≥ 2, bilinear ≥ 4)."
