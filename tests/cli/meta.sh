#!/usr/bin/env bash
# Metadata in every format: worldproj's tags (projection, layout, face
# order, field of view, fisheye circle) written and read back in PNG,
# JPEG, TIFF, EXR, Radiance HDR and KTX; GPano XMP on panoramas in JPEG,
# PNG and TIFF, checked by an independent reader (exiftool); cropped GPano
# panoramas (GPano tags written by exiftool onto crops made here) placed
# where their CroppedArea fields say, checked on a direction-encoded image
# and on a real panorama; GPano's pose (exiftool's) undone on reading and
# a rotated output's written; damaged GPano fields refused; a format without
# metadata warned about, naming what is lost and the option that gives it
# back.
. "$(dirname "$0")/lib.sh"
if ! command -v exiftool >/dev/null 2>&1; then
    echo "SKIP: exiftool not installed (Debian's libimage-exiftool-perl is the independent XMP reader)"
    exit 77
fi
envgen --size 32 directions dir.exr

has_meta() { wpcheck info "$1" | grep -qx "meta $2"; }

# ---- worldproj's tags in every format that holds text -----------------
for ext in png jpg tif exr hdr ktx2; do
    check ".$ext: a half cube written" envconvert --to halfcube --size 16 dir.exr half.$ext
    check ".$ext: the half cube is recognised by its metadata" \
        sh -c "envinfo half.$ext | grep -q '^  projection:  halfcube' && envinfo half.$ext | grep -q 'identified:  by metadata: the worldproj:projection'"
    check ".$ext: a 200° equisolid fisheye written" \
        envconvert --to equisolid --out-fov 200 --size 32 dir.exr fish.$ext
    check ".$ext: its field of view read back" has_meta fish.$ext worldproj:fov=200
    [ $ext = ktx2 ] && continue # a KTX cube is in KTX's own face order
    check ".$ext: a custom 3x2 cube written" \
        latlong2cube --out-layout 3x2 --out-face-order fbudlr --out-face-rotation 0,1,0,0,2,3 --size 8 dir.exr grid.$ext
    check ".$ext: its face order and rotations read back" \
        sh -c "has() { wpcheck info grid.$ext | grep -qx \"meta \$1\"; }; has worldproj:layout=custom && has worldproj:face-order=fbudlr && has worldproj:face-rotation=0,1,0,0,2,3"
done
# The KTX file holds its 1x6 cube only (its faces are fixed): a half cube
# and a fisheye are 2D textures whose tags are key/values.
check ".ktx (1.1): the half cube's tag" sh -c 'envconvert --to halfcube --size 16 dir.exr half.ktx && has_meta() { wpcheck info "$1" | grep -qx "meta $2"; }; has_meta half.ktx worldproj:projection=halfcube'

# The field of view given back: a 220° fisheye converted back to a
# panorama with no options lands each direction where it belongs (with
# the default 180° it would be off by tens of degrees). Formats that hold
# negative values (a direction image's).
for ext in exr tif ktx2; do
    check ".$ext: 220° fisheye" envconvert --to equisolid --out-fov 220 --size 128 dir.exr wide.$ext
    check ".$ext: back with no options" envconvert --to latlong --size 64 --filter nearest wide.$ext wide_back.exr
    check ".$ext: every seen direction right (fov from the metadata)" \
        env WPCHECK_SKIP_BELOW=-15 wpcheck directions wide_back.exr 2
done
check "the same file read as a 180° fisheye is wrong (the test can fail)" sh -c \
    'envconvert --from equisolid --to latlong --size 64 --filter nearest wide.exr wrong.exr && ! WPCHECK_SKIP_BELOW=-15 wpcheck directions wrong.exr 2 >/dev/null'

# ---- GPano XMP, read by exiftool ----------------------------------------
gp() { exiftool -s -s -s "-XMP-GPano:$2" "$1"; }
for ext in jpg png tif; do
    check ".$ext: a panorama written" envgen --size 32 --type uint8 grid pano.$ext
    check ".$ext: exiftool reads GPano ProjectionType" test "$(gp pano.$ext ProjectionType)" = equirectangular
    check ".$ext: UsePanoramaViewer" test "$(gp pano.$ext UsePanoramaViewer)" = True
    check ".$ext: FullPanoWidthPixels" test "$(gp pano.$ext FullPanoWidthPixels)" = 64
    check ".$ext: FullPanoHeightPixels" test "$(gp pano.$ext FullPanoHeightPixels)" = 32
    check ".$ext: CroppedAreaImageWidthPixels" test "$(gp pano.$ext CroppedAreaImageWidthPixels)" = 64
    check ".$ext: CroppedAreaImageHeightPixels" test "$(gp pano.$ext CroppedAreaImageHeightPixels)" = 32
    check ".$ext: CroppedAreaLeftPixels" test "$(gp pano.$ext CroppedAreaLeftPixels)" = 0
    check ".$ext: CroppedAreaTopPixels" test "$(gp pano.$ext CroppedAreaTopPixels)" = 0
    check ".$ext: no XMP problem in exiftool's validation" \
        sh -c "! exiftool -validate -warning -a pano.$ext | grep -i 'xmp'"
done
check ".jpg: exiftool reads worldproj's namespace" \
    sh -c 'envconvert --to halfcube --size 16 dir.exr hx.jpg && test "$(exiftool -s -s -s -XMP-worldproj:Projection hx.jpg)" = halfcube'
check ".tif: exiftool reads worldproj's namespace" \
    test "$(exiftool -s -s -s -XMP-worldproj:Projection half.tif)" = halfcube
check "a cube or half cube carries no GPano" sh -c '! exiftool -XMP-GPano:all hx.jpg | grep -q .'

# GPano tags written by exiftool (no envmap, no worldproj tags) are what
# identifies a panorama of any format that holds XMP.
mark() {
    exiftool -q -overwrite_original -XMP-GPano:ProjectionType=equirectangular \
        "-XMP-GPano:FullPanoWidthPixels=$2" "-XMP-GPano:FullPanoHeightPixels=$3" \
        "-XMP-GPano:CroppedAreaImageWidthPixels=$4" "-XMP-GPano:CroppedAreaImageHeightPixels=$5" \
        "-XMP-GPano:CroppedAreaLeftPixels=$6" "-XMP-GPano:CroppedAreaTopPixels=$7" "$1"
}
# ---- a cropped panorama placed on the sphere ----------------------------
# A 100×40 window at (200, 30) of a 256×128 direction image, wrapping past
# its right edge (cut from two copies side by side).
envgen --size 128 directions dir256.exr
check "a window cut, wrapping" oiiotool dir256.exr dir256.exr --mosaic 2x1 --cut 100x40+200+30 -d float -o crop.tif
check "exiftool writes its GPano tags" mark crop.tif 256 128 100 40 200 30
check "identified by GPano's cropped area" sh -c "envinfo crop.tif | grep -q 'identified:  by metadata: GPano.s cropped area: 100×40 at (200, 30) of a 256×128'"
check "placed in the whole panorama" envconvert --to latlong --size 128 --filter nearest crop.tif placed.exr
check "every window pixel's direction is its own, the rest unseen" \
    sh -c 'wpcheck directions placed.exr 0.01 | grep -q "over 4000 px (28768 with alpha < 0.5 skipped)"'
check "to a cube: directions right where seen" sh -c 'envconvert --to cube --size 32 crop.tif pc.exr && wpcheck directions pc.exr 2'
# Resized after the fields were written: a 50×20 image of that 100×40
# window is placed at half the scale.
check "the window resized" oiiotool crop.tif --resize 50x20 -o small.tif
check "…placed in a 128×64 panorama" \
    sh -c 'envconvert --to latlong --size 64 --filter nearest small.tif placed_small.exr && wpcheck info placed_small.exr | grep -qx "size 128x64" && wpcheck directions placed_small.exr 2 | grep -q "over 1000 px"'
# Damaged fields: refused, naming the field and the option that reads the
# image as a whole panorama.
cp crop.tif bad.tif
check "a window below the panorama's bottom" mark bad.tif 256 128 100 40 200 100
TOOL=envconvert expect_status 65 "…refused" envconvert --to cube bad.tif bad.exr
check "…naming the option" grep -q -- "--from latlong" .stderr
cp crop.tif nan.tif
check "a field that is not a pixel count" exiftool -q -overwrite_original -XMP-GPano:CroppedAreaLeftPixels=-5 nan.tif
TOOL=envconvert expect_status 65 "…refused" envconvert --to cube nan.tif nan.exr
check "--from latlong reads it as a whole panorama (refused: not 2:1)" \
    sh -c 'envconvert --from latlong --to cube bad.tif x.exr 2>&1 | grep -q "must be 2:1"'

# A real panorama: a 400×160 window of Venice at (700, 120), as a JPEG with
# exiftool's GPano tags, comes back at its place, pixel for pixel.
if [ -f "$DATA/polyhaven/venice_sunset_1k.hdr" ]; then
    check "a window of a real panorama" sh -c "oiiotool '$DATA/polyhaven/venice_sunset_1k.hdr' --cut 400x160+700+120 --colorconvert linear sRGB -d uint8 -o real.jpg >/dev/null 2>&1"
    check "exiftool writes its GPano tags" mark real.jpg 1024 512 400 160 700 120
    check "placed at full size" envconvert --to latlong --size 512 --filter nearest real.jpg real_placed.png
    # RMSE 0.001 at its place (a few pixels of its edge rows are the
    # nearest filter's neighbours), 0.06 a pixel off.
    check "the window at its place is the JPEG's pixels" \
        sh -c 'oiiotool real_placed.png --cut 400x160+700+120 --ch R,G,B -o back_window.png && wpcheck diff back_window.png real.jpg 0.005'
    check "…and not a pixel to the side (the check can fail)" \
        sh -c 'oiiotool real_placed.png --cut 400x160+701+120 --ch R,G,B -o off_window.png && ! wpcheck diff off_window.png real.jpg 0.005'
    check "and nothing seen outside it" \
        sh -c 'oiiotool real_placed.png --cut 300x120+100+300 --ch A -o outside.png && wpcheck stats outside.png | grep -q "max 0$"'
else
    echo "SKIP (part): ../shared/data not found: the real panorama's crop is not checked"
fi

# ---- GPano's pose ---------------------------------------------------------
# A camera turned to heading 40°, pitched up 15° and rolled −10° (GPano:
# the horizon turns clockwise in the image) sees the direction image as
# --rotate 40,15,-10 renders it. With exiftool's pose fields on that view
# (made in EXR, which carries no GPano, then as float TIFF) envconvert,
# latlong2cube, cube2latlong, cube2persp, cube2omnimax and mipcube set it
# level again, north at the centre.
check "a camera's view" envconvert --to e --rotate 40,15,-10 dir256.exr cam.exr
check "…as TIFF" envconvert --to e cam.exr cam.tif
pose() { exiftool -q -overwrite_original "-XMP-GPano:PoseHeadingDegrees=$2" \
    "-XMP-GPano:PosePitchDegrees=$3" "-XMP-GPano:PoseRollDegrees=$4" "$1"; }
check "exiftool writes its pose" pose cam.tif 40 15 -10
check "…named by identification" sh -c "envinfo cam.tif | grep -q \"GPano's pose: heading 40°, pitch 15°, roll -10°\""
check "envconvert levels it" envconvert --to e cam.tif level.exr
check "…every direction its own" wpcheck directions level.exr 1
check "…and latlong2cube" sh -c 'latlong2cube --size 64 cam.tif level_cube.exr && wpcheck directions level_cube.exr 1'
check "…cube2persp's view of it is the level world's" sh -c 'cube2persp --size 128 cam.tif p_cam.exr && cube2persp --size 128 dir256.exr p_world.exr && wpcheck diff p_cam.exr p_world.exr 0.001'
check "…cube2omnimax's dome" sh -c 'cube2omnimax --size 64 cam.tif o_cam.exr && cube2omnimax --size 64 dir256.exr o_world.exr && wpcheck diff o_cam.exr o_world.exr 0.001'
check "…and mipcube's cube" sh -c 'mipcube --size 32 cam.tif m_cam.exr && mipcube --size 32 dir256.exr m_world.exr && wpcheck diff m_cam.exr m_world.exr 0.001'
check "without the pose (--from latlong) it is not (the test can fail)" \
    sh -c 'envconvert --from latlong --to e cam.tif unlevel.exr && ! wpcheck directions unlevel.exr 1 >/dev/null'
check "a heading alone (GPano's usual field)" sh -c 'envconvert --to e --rotate 250,0,0 dir256.exr h.exr && envconvert --to e h.exr h.tif && exiftool -q -overwrite_original -XMP-GPano:PoseHeadingDegrees=250 h.tif && envconvert --to e h.tif h_level.exr && wpcheck directions h_level.exr 1'
# The same on a JPEG, a picture rather than directions: the grid seen by
# the posed camera comes back as the grid.
check "the grid" envgen --size 128 grid grid.exr
check "…the camera's view of it as JPEG" sh -c 'envconvert --to e --rotate 40,15,-10 grid.exr camgrid.exr && envconvert --to e --type uint8 camgrid.exr camgrid.jpg'
check "…with exiftool's pose" pose camgrid.jpg 40 15 -10
check "…levelled" envconvert --to e --type float camgrid.jpg grid_level.exr
check "…is the grid" wpcheck diff grid_level.exr grid.exr 0.12
check "…read without it is not (the test can fail)" sh -c \
    'envconvert --from latlong --to e --type float camgrid.jpg grid_raw.exr && ! wpcheck diff grid_raw.exr grid.exr 0.12'
# Written: a rotated latlong output carries its orientation as GPano's
# pose, which exiftool reads and our tools undo; a level one carries none.
check "a rotated panorama as TIFF" envconvert --to e --rotate 200,-20,-170 dir256.exr rot.tif
check "…exiftool reads its heading" test "$(gp rot.tif PoseHeadingDegrees)" = 200
check "…its pitch" test "$(gp rot.tif PosePitchDegrees)" = -20
check "…its roll" test "$(gp rot.tif PoseRollDegrees)" = -170
check "…read back level" sh -c 'envconvert --to e rot.tif rot_back.exr && wpcheck directions rot_back.exr 1'
check "a JPEG's too" sh -c 'envconvert --to e --rotate -30,0,0 --type uint8 grid.exr rot.jpg && test "$(exiftool -s -s -s -XMP-GPano:PoseHeadingDegrees rot.jpg)" = 330'
check "…no XMP problem in exiftool's validation" sh -c "! exiftool -validate -warning -a rot.jpg | grep -i 'xmp'"
check "the posed input turned back by --rotate: no pose left" sh -c \
    'envconvert --to e --rotate 0,0,0 rot.tif level.tif && ! exiftool -XMP-GPano:PoseHeadingDegrees level.tif | grep -q .'
check "turned by another: the output's own pose" sh -c \
    'envconvert --to e --rotate 90,0,0 cam.tif cam90.tif && test "$(exiftool -s -s -s -XMP-GPano:PoseHeadingDegrees cam90.tif)" = 90 && test "$(exiftool -s -s -s -XMP-GPano:PosePitchDegrees cam90.tif)" = 0'
cp cam.tif badpose.tif
check "a pitch beyond 90°" exiftool -q -overwrite_original -XMP-GPano:PosePitchDegrees=120 badpose.tif
TOOL=envconvert expect_status 65 "…refused" envconvert --to e badpose.tif bp.exr
check "…naming the field and the option" grep -q -- "PosePitchDegrees.*--from latlong" .stderr

# ---- formats without metadata -------------------------------------------
TOOL=envconvert expect_status 0 "a half cube as PPM" envconvert --to halfcube --size 16 dir.exr half.ppm
check "…warned: the tag lost and the option that gives it back" \
    grep -q "^envconvert: half.ppm: warning: .*worldproj:projection=halfcube lost (--from halfcube" .stderr
check "…which reads it back" sh -c 'envconvert --from halfcube --to latlong --size 16 half.ppm hb.exr'
check "a panorama as PFM: no warning (2:1 says it)" sh -c 'envgen --size 16 directions p.pfm 2>w.err && test ! -s w.err'
check "an exr cube as PFM: no warning (1:6 says it)" sh -c 'latlong2cube --size 8 dir.exr c.pfm 2>w.err && test ! -s w.err'
check "a cube as a DDS texture: no warning (DDS says cube)" sh -c 'latlong2cube --size 8 dir.exr c.dds 2>w.err && test ! -s w.err'
check "to a stream: no warning" sh -c 'envconvert --to halfcube --size 16 --format ppm dir.exr - 2>w.err >/dev/null && test ! -s w.err'
finish
