#!/usr/bin/env bash
# envconvert: every projection there and back on a direction-encoded
# panorama (wpcheck directions: each pixel's value is its own direction);
# v360 as the oracle on whole images (a real panorama through v360's dual
# fisheye and EAC, converted back by us, and our EAC against v360's);
# stereo pairs there and back; the usage errors. test_proj_ffmpeg.c
# checks the same geometry pixel by pixel.
. "$(dirname "$0")/lib.sh"

envgen --size 256 directions d.exr
check "directions panorama" test -s d.exr
# Worst angle after a round trip, in degrees: a pixel of the 512×256
# panorama is 0.7°. The rims of the maps that end inside their frame
# (sinusoidal, Hammer) are read with black beyond them, and Hall's map
# has rows of several degrees at its poles: 1.5° there. The dual
# paraboloid's two discs meet at the equator, and EWA's footprints there
# (spline16 inside, since the sharper default) read a texel across the
# rim: 0.67° at its worst, so 0.7. v360's layouts of pieces (EAC, the
# barrels, tsp) are read as one plane per piece, so the split barrel's
# poles, on the edge between two of its half-face cells (the north pole's
# neighbour there is the south pole's cell), come back within 0.07°
# (3.8° when footprints read across that edge). v360's og and perspective
# end where their scale falls to zero (the rim is 90° from the axis), and
# the cylindrical equal-area map's pole rows are several degrees, clamped
# at its edge (Hall's map continues over the pole): 3.3–3.6° in the last
# row of texels; Pannini's default (d = 360) squeezes the frame's sides.
for p in eac:0.2 dfisheye:0.2 dualparaboloid:0.7 hequirect:0.1 mercator:0.1 \
         sinusoidal:1.5 hammer:1.5 c3x2:0.2 c6x1:0.2 cube:0.2 flat:0.2 equalarea:1.5 \
         octahedral:0.3 sg:0.3 cylindrical:0.1 barrel:0.2 \
         tetrahedron:0.3 tsp:0.3 octahedron:0.2 fisheye:0.6 equisolid:0.6 pannini:0.9 \
         barrelsplit:0.2 cylindricalea:3.3 og:3.6 perspective:3.3; do
    name=${p%%:*} tol=${p#*:}
    check "envconvert --to $name" envconvert --to "$name" d.exr "to_$name.exr"
    check "…and back" envconvert --to latlong --size 256 "to_$name.exr" "back_$name.exr"
    check "…holds its directions within $tol°" wpcheck directions "back_$name.exr" "$tol"
done
# v360's names, and what the file says, need no --from.
check "v360 name e" envconvert --from e --to c1x6 d.exr c1x6.exr
check "cube:LAYOUT" envconvert --to cube:vcross d.exr vcross.exr
check "…read back from its metadata" envconvert --to equirect --size 256 vcross.exr vb.exr
check "…right" wpcheck directions vb.exr 0.2
check "flat input" envconvert --from flat --in-fov 120 --to e --size 256 to_flat.exr flat_e.exr

# Stereo: two different eyes, top-bottom and side by side, there and
# back: each eye must come out as the same conversion of it alone does.
envgen --size 128 --type uint8 grid left.png
envgen --size 128 --type uint8 sky right.png
for e in left right; do
    envconvert --to eac $e.png eac_$e.png
    envconvert --to e --size 128 eac_$e.png back_$e.png
done
if command -v oiiotool >/dev/null 2>&1; then
    oiiotool left.png right.png --mosaic 1x2 -o tb.png >/dev/null 2>&1
    oiiotool left.png right.png --mosaic 2x1 -o sbs.png >/dev/null 2>&1
    oiiotool back_left.png back_right.png --mosaic 1x2 -o want_tb.png >/dev/null 2>&1
    oiiotool back_left.png back_right.png --mosaic 2x1 -o want_sbs.png >/dev/null 2>&1
    for m in tb sbs; do
        check "stereo $m to eac" envconvert --stereo $m --to eac $m.png eac_$m.png
        check "…tagged" sh -c "wpcheck info eac_$m.png | grep -q 'worldproj:stereo=$m'"
        check "…and back, from the metadata" envconvert --to e --size 128 eac_$m.png back_$m.png
        check "…is each eye converted alone" wpcheck diff back_$m.png want_$m.png 0.002
        check "…left eye alone" envconvert --in-stereo $m --out-stereo 2d --to e --size 128 eac_$m.png left_$m.png
        check "…is the left eye" wpcheck diff left_$m.png back_left.png 0.002
    done
    # A dual fisheye whose lenses disagree (1 on the left, ½ on the right)
    # at 190° each: across the 10° both see (longitude 90°, x = 128 of 512,
    # ±3.6 pixels) the panorama must ramp from one to the other, the mean
    # at the middle, never step.
    oiiotool --pattern constant:color=1,1,1 270x270 3 \
             --pattern constant:color=0.5,0.5,0.5 270x270 3 --mosaic 2x1 -o halves.exr
    check "blended dual fisheye" envconvert --from dfisheye --to e --size 256 halves.exr blend.exr
    ramp() { wpcheck pixel blend.exr "$1" 128 | awk -v lo="$2" -v hi="$3" '{exit !($1 >= lo && $1 <= hi)}'; }
    check "…the left lens alone at 100°" ramp 114 0.999 1.001
    check "…a quarter in at 92.8°" ramp 124 0.8 0.95
    check "…the mean at 90°" ramp 128 0.7 0.8
    check "…three quarters in at 87.2°" ramp 132 0.55 0.7
    check "…the right lens alone at 80°" ramp 142 0.499 0.501
else
    echo "note: oiiotool not installed, stereo pairs and blending not checked"
fi

expect_status 64 "no --to" envconvert d.exr out.exr
expect_status 64 "unknown projection" envconvert --to nonesuch d.exr out.exr
expect_status 64 "unknown v360 layout" envconvert --to cube:nonesuch d.exr out.exr
expect_status 64 "stereo out of a mono input" envconvert --out-stereo tb --to e d.exr out.exr
expect_status 64 "a field of view the map has not" envconvert --to mercator --out-fov 90 d.exr out.exr
# Pannini's distance: d = 1 there and back, and refused for other maps.
check "--pannini 1" envconvert --to pannini --pannini 1 --out-fov 150 d.exr pan1.exr
check "…and back" envconvert --from pannini --pannini 1 --in-fov 150 --to e --size 256 pan1.exr pan1_e.exr
check "…holds its directions" wpcheck directions pan1_e.exr 0.5
# The distance is written into the output and read back: no options on
# the way back (read with v360's default 360 the directions are off).
check "…carries its distance" sh -c 'wpcheck info pan1.exr | grep -qx "meta worldproj:pannini=1"'
check "…and back with no options" envconvert --to e --size 256 pan1.exr pan1_meta.exr
check "…holds its directions" wpcheck directions pan1_meta.exr 0.5
check "…a PNG's too (XMP)" sh -c 'envconvert --to pannini --pannini 0.5 --out-fov 120 --size 64 --type uint16 d.exr pan05.png && wpcheck info pan05.png | grep -qx "meta worldproj:pannini=0.5"'
check "read with the default distance it is wrong (the test can fail)" sh -c \
    'envconvert --from pannini --pannini 360 --in-fov 150 --to e --size 256 pan1.exr pan1_wrong.exr && ! wpcheck directions pan1_wrong.exr 0.5 >/dev/null'
expect_status 64 "--pannini without a pannini map" envconvert --pannini 1 --to e d.exr out.exr
expect_status 64 "bad stereo mode" envconvert --stereo lr --to e d.exr out.exr
check "nothing written by the refusals" test ! -e out.exr

# v360 as the oracle on a real panorama.
if ! command -v ffmpeg >/dev/null 2>&1; then
    echo "note: ffmpeg not installed, v360 comparisons skipped"
    finish
fi
if [ -f "$DATA/openexr/StageEnvLatLong.jpg" ]; then
    oiiotool "$DATA/openexr/StageEnvLatLong.jpg" --resize 1024x512 -o pano.png >/dev/null 2>&1
else
    echo "note: shared images not found, the grid chart stands in for a panorama"
    envgen --size 512 --type uint8 grid pano.png
fi
ff() { ffmpeg -v error -y -i "$1" -vf "$2" -frames:v 1 -pix_fmt rgb24 "$3"; }
check "v360 e→dfisheye" ff pano.png "v360=e:dfisheye:interp=cubic:w=1024:h=512" ff_df.png
check "envconvert of v360's dual fisheye" envconvert --from dfisheye --in-fov 180 --to e --size 512 --filter bicubic ff_df.png df_back.png
check "…gives the panorama back" wpcheck diff df_back.png pano.png 0.05
# v360 fills the corners outside its circles; we leave them empty, so our
# dual fisheye is judged by what v360 reads back from it.
check "our dual fisheye at 180°" envconvert --to dfisheye --out-fov 180 --size 512 --filter bicubic pano.png our_df.png
check "v360 reads our dual fisheye" ff our_df.png "v360=dfisheye:e:interp=cubic:ih_fov=180:iv_fov=180:w=1024:h=512" ffback_df.png
check "…as the panorama" wpcheck diff ffback_df.png pano.png 0.05
check "v360 e→eac" ff pano.png "v360=e:eac:interp=cubic:w=768:h=512" ff_eac.png
check "envconvert of v360's EAC" envconvert --from eac --to e --size 512 --filter bicubic ff_eac.png eac_back.png
check "…gives the panorama back" wpcheck diff eac_back.png pano.png 0.04
check "our EAC" envconvert --to eac --size 256 --filter bicubic pano.png our_eac.png
check "…is v360's" wpcheck diff our_eac.png ff_eac.png 0.03
check "v360 reads our EAC" ff our_eac.png "v360=eac:e:interp=cubic:w=1024:h=512" ffback_eac.png
check "…as the panorama" wpcheck diff ffback_eac.png pano.png 0.04
finish
