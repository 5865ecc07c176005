#!/usr/bin/env bash
# Identification as the user meets it: files without metadata (FFmpeg
# writes none, and re-encoding through it strips ours) read by every tool
# that reads an environment, told apart by their content; the v360 c1x6
# strip and OpenEXR's 1:6 strip of the same cube; a tee; a constant image
# and a 1x1 image refused (65) naming the options that would say what
# they are; envinfo's text and JSON; the older option spellings.
. "$(dirname "$0")/lib.sh"
if ! command -v ffmpeg >/dev/null 2>&1; then
    echo "SKIP: ffmpeg not installed (it makes the metadata-free inputs)"
    exit 77
fi
# A real panorama when the shared images are there, else the grid chart.
if [ -f "$DATA/openexr/StageEnvLatLong.jpg" ]; then
    oiiotool "$DATA/openexr/StageEnvLatLong.jpg" --resize 512x256 -o pano0.png >/dev/null 2>&1
else
    envgen --size 256 --type uint8 grid pano0.png
fi
bare() { ffmpeg -v error -y -i "$1" -frames:v 1 -pix_fmt rgb24 "$2"; }
check "panorama without metadata" bare pano0.png pano.png
check "v360 e→c1x6" ffmpeg -v error -y -i pano.png -vf v360=e:c1x6:w=128:h=768 -frames:v 1 -pix_fmt rgb24 v360.png
check "our exr strip" latlong2cube --size 128 pano.png exr0.png
check "…without metadata" bare exr0.png exr.png
check "our vertical cross" latlong2cube --out-layout vcross --size 128 pano.png cross0.png
check "…without metadata" bare cross0.png cross.png
check "a tee: up over the left face, down under the back" \
    latlong2cube --out-layout 4x3 --out-face-order 'u...lfrb...d' --size 128 pano.png tee0.png
check "…without metadata" bare tee0.png tee.png

# What each is taken for, as envinfo and --verbose say.
says() { # says FILE TEXT: envinfo's text for FILE contains TEXT
    envinfo "$1" > info.txt 2>&1 && grep -qF -- "$2" info.txt || { cat info.txt; return 1; }
}
check "v360's strip is v360's 1x6" says v360.png "layout:      1x6"
check "OpenEXR's strip is exr" says exr.png "layout:      exr"
check "the cross is vcross" says cross.png "layout:      vcross"
check "the tee's face order is found" says tee.png "face order u...lfrb...d"
check "the panorama is latlong" says pano.png "projection:  latlong"
check "a half cube" envgen --to halfcube --size 128 --type uint8 grid half0.png
check "…without metadata" bare half0.png half.png
check "…is a half cube" says half.png "projection:  halfcube"
check "a square cut from a photograph" oiiotool pano.png --cut 256x256+128+0 -o square.png
checks=$((checks + 1))
envinfo square.png > info.txt 2>&1 && fail "a square photograph was identified: $(cat info.txt)"
check "cube2latlong --verbose names the layout" \
    sh -c "cube2latlong --verbose -q v360.png back.png 2>&1 | grep -q 'layout 1x6, by content'"
check "…and gives the panorama back" wpcheck diff back.png pano.png 0.05
check "v360's strip read as exr when named so (status 0)" cube2latlong --in-layout exr v360.png named.png
check "the tee gives the panorama back" cube2latlong tee.png back_tee.png
check "…" wpcheck diff back_tee.png pano.png 0.05
check "the cross gives the panorama back" cube2latlong cross.png back_cross.png
check "…" wpcheck diff back_cross.png pano.png 0.05
check "envinfo --json is JSON" sh -c "envinfo --json pano.png cross.png v360.png > info.json &&
    python3 -c 'import json,sys; d=json.load(open(\"info.json\")); sys.exit(not (len(d)==3 and d[1][\"layout\"]==\"vcross\" and d[2][\"layout\"]==\"1x6\" and d[0][\"projection\"]==\"latlong\"))'"

# Every tool that reads an environment takes a panorama, a cross and a strip.
for f in pano.png cross.png v360.png; do
    check "latlong2cube $f" latlong2cube -q --size 32 $f o_l2c.exr
    check "cube2latlong $f" cube2latlong -q --size 32 $f o_c2l.exr
    check "diffusemap $f" diffusemap -q $f o_dm.exr
    check "mipcube $f" mipcube -q --size 16 $f o_mc.exr
    check "envshade $f" envshade -q --size 24 $f o_es.png
    check "cube2persp $f" cube2persp -q --size 32x24 $f o_cp.exr
    check "cube2omnimax $f" cube2omnimax -q --size 32 $f o_co.exr
done

# Nothing to go by: refused, with the options that would say what it is.
check "a constant 4:3 image" oiiotool --pattern constant:color=0.5,0.5,0.5 64x48 3 -d uint8 -o const.png
check "a 1x1 image" oiiotool --pattern constant:color=0.5,0.5,0.5 1x1 3 -d uint8 -o one.png
for tool in latlong2cube cube2latlong diffusemap mipcube envshade cube2persp cube2omnimax; do
    expect_status 65 "$tool: a constant image" $tool -q const.png out.exr
    grep -q -- "--from cube --in-layout hcross" .stderr ||
        fail "$tool: the refusal does not name the options: $(cat .stderr)"
    expect_status 65 "$tool: a 1x1 image" $tool -q one.png out.exr
    grep -q -- "--from" .stderr || fail "$tool: 1x1: names no option: $(cat .stderr)"
done
checks=$((checks + 1))
envinfo const.png > info.txt 2> info.err
st=$?
[ "$st" = 65 ] || fail "envinfo: a constant image: status $st, expected 65"
[ "$(wc -l < info.err)" = 1 ] && grep -q '^envinfo: const.png: not identified' info.err ||
    fail "envinfo: a constant image: stderr: $(cat info.err)"
grep -q -- 'identified:  no: .*--in-layout hcross' info.txt ||
    fail "envinfo: a constant image: no candidates described: $(cat info.txt)"
TOOL=latlong2cube expect_status 65 "a 3x1 image is no latlong" sh -c \
    "oiiotool --pattern checker 3x1 3 -d uint8 -o three.png && latlong2cube -q --from latlong three.png out.exr"

# The older spellings still work, each with its tool's meaning.
check "latlong2cube -l 6x1 (the output layout)" latlong2cube -q -l 6x1 --size 16 pano.png old1.exr
check "…is a 6x1 strip" sh -c "envinfo old1.exr | grep -q 'layout:      6x1'"
check "cube2latlong --layout 1x6 (the input layout)" cube2latlong -q --layout 1x6 v360.png old2.exr
check "cube2persp -p latlong (the input projection)" cube2persp -q -p latlong --size 16 pano.png old3.exr
check "diffusemap --input-projection latlong" diffusemap -q --input-projection latlong pano.png old4.exr
expect_status 64 "a bad --from names the option" latlong2cube --from nothing pano.png out.exr
grep -q -- "--from" .stderr || fail "the --from error does not name --from"
finish
