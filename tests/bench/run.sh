#!/usr/bin/env bash
# Every performance case in one command, written as one Markdown report.
#
#   tests/bench/run.sh [BUILD_DIR] > tests/bench/results-perf.md
#
# Environment: RUNS (timed runs per case, median shown; default 1, quick),
# SIZES (conversion sizes, default "4096"; "4096 8192" for both), BIG=1 to
# add a 16384 × 8192 panorama conversion (several GiB, a few minutes).
#
# Parts, each measured in the same run:
#  1. end to end conversions against FFmpeg v360 and Hugin nona
#     (convert.sh: median wall, CPU, peak memory, ratios);
#  2. the compute part alone against a table-driven bilinear gather, and
#     one thread against two (gather_floor);
#  3. peak memory against 1.5 × (input + output images in float);
#  4. a three-tool pipeline against the sum of its tools run on files.
# cmft (not packaged in Debian, built from its source) and issue 24's
# cases A–F in each program's fastest format are tests/bench/peers.sh's
# report (tests/bench/results-perf2.md); diffusemap and mipcube accuracy and times against brute force are in lighting.c's
# report (tests/bench/lighting-results.txt).
set -eu
src=$(cd "$(dirname "$0")/../.." && pwd)
build=$(cd "${1:-$src/build}" && pwd)
runs=${RUNS:-1}
T=$build/tools
data=${WORLDPROJ_DATA:-$src/../shared/data}
work=$(mktemp -d "${TMPDIR:-/tmp}/wpperf.XXXXXX")
trap 'rm -rf "$work"' EXIT

echo "# worldproj performance ($(date -u +%Y-%m-%d), $(nproc) cores, load $(cut -d' ' -f1 /proc/loadavg) at start)"
echo
echo "Command: \`RUNS=$runs SIZES=\"${SIZES:-4096}\" BIG=${BIG:-0} tests/bench/run.sh\`"
echo
echo "## 1. End to end"
echo
SIZES=${SIZES:-4096} bash "$src/tests/bench/convert.sh" "$build" "$runs"
echo
echo "## 2. Compute part (no I/O)"
echo
echo '```'
"$build/tests/gather_floor" "$((runs < 3 ? 3 : runs))"
echo '```'
echo

# peak KiB of one run of a command
peak() { /usr/bin/time -f "%M %e" -o "$work/t" "$@" >/dev/null 2>"$work/err" || { cat "$work/err" >&2; return 1; }; cat "$work/t"; }

echo "## 3. Peak memory"
echo
echo "Float sizes: input and output images as 32-bit float, channels as in the file."
echo
echo "| case | input + output, float MiB | peak MiB | peak / (in + out) | wall s |"
echo "|---|---|---|---|---|"
cd "$work"
if [ -f "$data/pannellum/examplepano.jpg" ]; then
    cp "$data/pannellum/examplepano.jpg" p4096.jpg
else
    "$T/envgen" --size 2048 --type uint8 grid p4096.png >/dev/null
    oiiotool p4096.png -o p4096.jpg
fi
memrow() { # CASE IN_PIXELS OUT_PIXELS CHANNELS COMMAND...
    local c=$1 ip=$2 op=$3 ch=$4 r
    shift 4
    r=$(peak "$@")
    awk -v c="$c" -v ip="$ip" -v op="$op" -v ch="$ch" -v kb="${r% *}" -v s="${r#* }" 'BEGIN {
        f = (ip + op) * ch * 4 / 1048576
        printf "| %s | %.0f | %.0f | %.2f | %s |\n", c, f, kb / 1024, kb / 1024 / f, s }'
}
memrow "latlong 4096 JPEG → 6×1024² PNG, bilinear" $((4096 * 2048)) $((6 * 1024 * 1024)) 3 \
    "$T/latlong2cube" --quiet --filter bilinear --layout 6x1 --size 1024 p4096.jpg m.png
memrow "latlong 4096 JPEG → 6×1024² PNG, ewa" $((4096 * 2048)) $((6 * 1024 * 1024)) 3 \
    "$T/latlong2cube" --quiet --layout 6x1 --size 1024 p4096.jpg m.png
"$T/latlong2cube" --quiet --filter bilinear --size 1024 p4096.jpg c.exr
memrow "cube 6×1024² EXR → latlong 4096 EXR, bilinear" $((6 * 1024 * 1024)) $((4096 * 2048)) 3 \
    "$T/cube2latlong" --quiet --filter bilinear --size 4096x2048 c.exr m.exr
if [ "${BIG:-0}" = 1 ]; then
    oiiotool p4096.jpg --resize 16384x8192 -o p16384.jpg
    memrow "latlong 16384 JPEG → 6×4096² EXR, bilinear" $((16384 * 8192)) $((6 * 4096 * 4096)) 3 \
        "$T/latlong2cube" --quiet --filter bilinear --size 4096 p16384.jpg big.exr
    memrow "latlong 16384 JPEG → 6×4096² EXR, ewa" $((16384 * 8192)) $((6 * 4096 * 4096)) 3 \
        "$T/latlong2cube" --quiet --size 4096 p16384.jpg big.exr
    rm -f p16384.jpg big.exr
fi
echo

echo "## 4. Pipes"
echo
echo "Three tools, latlong2cube → cube2latlong → latlong2cube, bilinear, 4096"
echo "panorama, 1024² faces: through pipes (EXR, no compression)"
echo "against the same three tools through files (EXR, no compression);"
echo "medians of $runs runs."
echo
tf1() { /usr/bin/time -f "%e" -o "$work/t" "$@" 2>"$work/err" >/dev/null || { cat "$work/err" >&2; return 1; }; cat "$work/t"; }
tf() { # the median wall time of RUNS runs, as in the other sections
    local i ts=()
    for ((i = 0; i < runs; i++)); do ts+=("$(tf1 "$@")") || return 1; done
    printf '%s\n' "${ts[@]}" | sort -n | awk '{ v[NR] = $1 } END { print v[int((NR + 1) / 2)] }'
}
a=$(tf "$T/latlong2cube" --quiet --filter bilinear --compression none --size 1024 p4096.jpg s1.exr)
b=$(tf "$T/cube2latlong" --quiet --filter bilinear --compression none --size 4096x2048 s1.exr s2.exr)
c=$(tf "$T/latlong2cube" --quiet --filter bilinear --compression none --size 1024 s2.exr s3.exr)
pipeline() {
    "$T/latlong2cube" --quiet --filter bilinear --size 1024 p4096.jpg - |
        "$T/cube2latlong" --quiet --filter bilinear --size 4096x2048 - - |
        "$T/latlong2cube" --quiet --filter bilinear --compression none --size 1024 - p3.exr
}
export T
export -f pipeline
p=$(tf bash -c pipeline)
echo "| tools on files, sum s | pipeline s | pipeline / sum |"
echo "|---|---|---|"
awk -v a="$a" -v b="$b" -v c="$c" -v p="$p" 'BEGIN { s = a + b + c; printf "| %.2f (%s + %s + %s) | %.2f | %.2f |\n", s, a, b, c, p, p / s }'
