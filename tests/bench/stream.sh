#!/usr/bin/env bash
# 360° video through pipes, end to end, in frames per second: a
# 3840×1920 equirectangular clip to 3×2 cube frames (960-pixel faces,
# 2880×1920), ours against FFmpeg's v360 on the same clip in the same run.
#
#   tests/bench/stream.sh [BUILD_DIR] [SECONDS] [FPS] [FORMAT]
#
# The clip (default 2 s at 5 frames/s, H.264) is made from
# ../shared/data/pannellum's examplepano.jpg (scaled to 3840×1920; a
# generated chart without it), panned so that frames differ. Every case
# decodes the clip with ffmpeg and writes the same frames in the same
# stream format (FORMAT: ppm by default, also png or pfm) to /dev/null:
#   v360 bilinear   ffmpeg -vf v360=e:c3x2:interp=linear -f image2pipe
#   v360 best       the same with interp=lanczos, and interp=spline16
#   ours            ffmpeg -f image2pipe | latlong2cube --layout 3x2 - -
#                   with --filter bilinear, and with the default (EWA)
# Frames per second are frames over wall time (median of RUNS, default 3);
# CPU seconds (user + system of the whole pipeline) say more on a shared
# machine, where wall time waits for other people's work.
set -eu
src=$(cd "$(dirname "$0")/../.." && pwd)
build=$(cd "${1:-$src/build}" && pwd)
secs=${2:-2}
fps=${3:-5}
fmt=${4:-ppm}
runs=${RUNS:-3}
T=$build/tools
data=${WORLDPROJ_DATA:-$src/../shared/data}
work=$(mktemp -d "${TMPDIR:-/tmp}/wpstream.XXXXXX")
trap 'rm -rf "$work"' EXIT
cd "$work"
command -v ffmpeg >/dev/null || { echo "ffmpeg is needed"; exit 77; }
if [ -f "$data/pannellum/examplepano.jpg" ]; then
    pano=$data/pannellum/examplepano.jpg
else
    "$T/envgen" --size 1920 --type uint8 --format png grid grid.png
    pano=grid.png
fi
ffmpeg -v error -loop 1 -i "$pano" -t "$secs" -r "$fps" \
    -vf "scale=3840:1920,scroll=h=0.01" -c:v libx264 -preset ultrafast -pix_fmt yuv420p clip.mp4
frames=$(ffprobe -v error -count_frames -show_entries stream=nb_read_frames -of csv=p=0 clip.mp4)
case $fmt in
    ppm) enc="-c:v ppm -pix_fmt rgb24" ;;
    png) enc="-c:v png -pix_fmt rgb24" ;;
    pfm) enc="-c:v pfm -pix_fmt gbrpf32le" ;;
    *) echo "FORMAT: ppm, png or pfm"; exit 64 ;;
esac

# "WALL CPU" seconds of the median (by wall time) of $runs runs of a shell
# command; CPU is user + system of every process of the pipeline.
timeit() {
    local t=()
    for _ in $(seq "$runs"); do
        local out
        out=$( { TIMEFORMAT='%R %U %S'; time bash -c "$1" >/dev/null 2>&1; } 2>&1 )
        t+=("$(echo "$out" | awk '{ printf "%.3f %.3f", $1, $2 + $3 }')")
    done
    printf '%s\n' "${t[@]}" | sort -n | sed -n "$(((runs + 1) / 2))p"
}
row() { # NAME COMMAND
    local w c
    read -r w c <<<"$(timeit "$2")"
    printf '| %s | %.2f | %.2f | %.2f | %.3f |\n' "$1" "$w" "$(echo "$frames / $w" | bc -l)" \
        "$c" "$(echo "$c / $frames" | bc -l)"
}
decode="ffmpeg -v error -i clip.mp4 -f image2pipe $enc -"
echo "$frames frames of 3840x1920 → 2880x1920 (3x2, 960-pixel faces), $fmt streams, $(nproc) cores, median of $runs"
echo
echo "load average before: $(cut -d' ' -f1-3 /proc/loadavg)"
echo
echo "| pipeline | wall s | frames/s | CPU s | CPU s/frame |"
echo "|---|---|---|---|---|"
row "decode only (ffmpeg → $fmt stream)" "$decode > /dev/null"
row "v360 bilinear" "ffmpeg -v error -i clip.mp4 -vf v360=e:c3x2:interp=linear:w=2880:h=1920 -f image2pipe $enc - > /dev/null"
row "v360 lanczos" "ffmpeg -v error -i clip.mp4 -vf v360=e:c3x2:interp=lanczos:w=2880:h=1920 -f image2pipe $enc - > /dev/null"
row "v360 spline16" "ffmpeg -v error -i clip.mp4 -vf v360=e:c3x2:interp=spline16:w=2880:h=1920 -f image2pipe $enc - > /dev/null"
row "ours bilinear" "$decode | $T/latlong2cube -q --layout 3x2 --filter bilinear --format $fmt - - > /dev/null"
row "ours default (ewa)" "$decode | $T/latlong2cube -q --layout 3x2 --format $fmt - - > /dev/null"
echo
echo "load average after: $(cut -d' ' -f1-3 /proc/loadavg)"
