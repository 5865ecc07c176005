#!/usr/bin/env bash
# FFmpeg's v360 as the oracle for the 6x1, 1x6 and 3x2 layouts, on whole
# images through both programs: a cube v360 makes from a panorama comes
# back from cube2latlong as that panorama, and latlong2cube makes the cube
# v360 makes. (tests/test_layout_ffmpeg.c checks the same table pixel by
# pixel on direction-encoded maps.)
. "$(dirname "$0")/lib.sh"
if ! command -v ffmpeg >/dev/null 2>&1; then
    echo "SKIP: ffmpeg not installed"
    exit 77
fi
# A real panorama when the shared images are there, else the grid chart.
if [ -f "$DATA/openexr/StageEnvLatLong.jpg" ]; then
    oiiotool "$DATA/openexr/StageEnvLatLong.jpg" --resize 1024x512 -o pano.png >/dev/null 2>&1
else
    envgen --size 512 --type uint8 grid pano.png
fi
check "panorama ready" test -s pano.png
ff() { ffmpeg -v error -y -i "$1" -vf "$2" -frames:v 1 -pix_fmt rgb24 "$3"; }
for l in 6x1 1x6 3x2; do
    case $l in
        6x1) size=w=1536:h=256 ;;
        1x6) size=w=256:h=1536 ;;
        3x2) size=w=768:h=512 ;;
    esac
    check "v360 e→c$l" ff pano.png "v360=e:c$l:interp=cubic:$size" ff_$l.png
    check "latlong2cube --layout $l" latlong2cube --layout $l --size 256 --filter bicubic pano.png our_$l.png
    check "our $l cube matches v360's" wpcheck diff our_$l.png ff_$l.png 0.03
    # FFmpeg writes no metadata; 1:6 alone would mean OpenEXR's strip.
    check "cube2latlong of v360's $l" cube2latlong --layout $l --size 512 --filter bicubic ff_$l.png back_$l.png
    check "…gives the panorama back" wpcheck diff back_$l.png pano.png 0.04
    check "v360 c$l→e of our cube" ff our_$l.png "v360=c$l:e:interp=cubic:w=1024:h=512" ffback_$l.png
    check "…gives the panorama back" wpcheck diff ffback_$l.png pano.png 0.04
done
finish
