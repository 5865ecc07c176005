#!/usr/bin/env bash
# fisheye2halfcube: direction-encoded fisheyes of every lens onto the half
# cube, cubes and panoramas (their pixels must hold their own directions),
# the ground, the pipe into cube2latlong, the image circle, real photographs
# (skycam, a dome master), and batches (threads, GNU parallel, a corrupt
# file among good ones).
. "$(dirname "$0")/lib.sh"

# Every lens, from a direction-encoded fisheye envgen writes (the lens is in
# its metadata). Tolerances: the fisheye's rim pixels average directions
# across the circle's edge; the orthographic lens squeezes its last degrees
# into its rim, so it is judged above 5° of elevation, where one of a 256 px
# fisheye's pixels still spans 5° radially: a half-cube pixel there averages
# its box over such texels (EWA's area weights: 1.50° at worst; bilinear's
# tent 1.35°), so 1.6° is a third of a texel.
for lens in equidistant:0.6 equisolid:0.6 stereographic:0.6 orthographic:1.6; do
    tol=${lens#*:} lens=${lens%:*}
    check "envgen $lens fisheye" envgen --projection $lens --size 256 directions fe_$lens.exr
    check "$lens: the fisheye holds its directions" env WPCHECK_SKIP_BELOW=5 wpcheck directions fe_$lens.exr 0.3
    check "fisheye2halfcube $lens" fisheye2halfcube fe_$lens.exr hc_$lens.exr
    check "$lens: the half cube holds its directions" env WPCHECK_SKIP_BELOW=5 wpcheck directions hc_$lens.exr $tol
done
check "half cube is tagged" sh -c 'wpcheck info hc_equidistant.exr | grep -q "meta worldproj:projection=halfcube"'
check "half cube of a 256 px 180° fisheye is 256×256" sh -c 'wpcheck info hc_equidistant.exr | grep -q "size 256x256"'
# The frame, pixel by pixel: the zenith in the middle, north (+Z) at the
# top, east (−X) on the left.
check "half cube centre is the zenith" sh -c 'wpcheck pixel hc_equidistant.exr 128 128 | awk "{exit !(\$2 > 0.99)}"'
check "half cube top is north" sh -c 'wpcheck pixel hc_equidistant.exr 128 2 | awk "{exit !(\$3 > 0.99)}"'
check "half cube left is east (-X)" sh -c 'wpcheck pixel hc_equidistant.exr 2 128 | awk "{exit !(\$1 < -0.99)}"'
# --lens given against the file's own lens: the geometry must be wrong.
checks=$((checks + 1))
fisheye2halfcube --lens stereographic fe_equidistant.exr wrong.exr >/dev/null 2>&1
if wpcheck directions wrong.exr 2 >/dev/null; then fail "a wrong lens model goes unnoticed"; fi

# The polynomial lens with the equidistant law's coefficient reproduces it.
check "polynomial lens" fisheye2halfcube --lens polynomial --coefficients $(awk 'BEGIN{printf "%.10f", 128/(3.14159265358979/2)}') --center 128,128 fe_equidistant.exr hc_poly.exr
check "polynomial = equidistant" wpcheck diff hc_poly.exr hc_equidistant.exr 1e-4
# North: --north 90 on an image whose up is east gives back the frame.
check "north 90 from a turned fisheye" sh -c 'fisheye2halfcube --north 90 --center 128,128 --radius 128 fe_equidistant.exr n90.exr && wpcheck pixel n90.exr 128 2 | awk "{exit !(\$1 > 0.99)}"'

# Full cubes and panoramas: alpha 0 below the horizon, directions above.
check "cube output" fisheye2halfcube --layout 3x2 --size 64 fe_equidistant.exr cube.exr
check "cube holds its directions where seen" wpcheck directions cube.exr 0.6
check "cube: half of it unseen" sh -c 'wpcheck stats cube.exr | awk "NR == 4 {exit !(\$4 > 0.45 && \$4 < 0.55)}"'
check "pipe into cube2latlong" sh -c 'fisheye2halfcube fe_equidistant.exr - | cube2latlong - pano.exr'
check "panorama from the half cube holds its directions where seen" wpcheck directions pano.exr 0.8
check "panorama has alpha 0 below the horizon" sh -c 'wpcheck pixel pano.exr 100 200 | awk "{exit !(\$4 == 0)}"'
check "panorama has alpha 1 above" sh -c 'wpcheck pixel pano.exr 100 50 | awk "{exit !(\$4 > 0.999)}"'
check "ground black" sh -c 'fisheye2halfcube --ground black -p latlong --size 64 fe_equidistant.exr - | wpcheck pixel - 10 50 | awk "{exit !(\$1 == 0 && \$4 == 1)}"'
check "ground colour" sh -c 'fisheye2halfcube --ground "colour 0.2,0.3,0.4" -p latlong --size 64 fe_equidistant.exr - | wpcheck pixel - 10 50 | awk "{exit !(\$3 > 0.399 && \$3 < 0.401 && \$4 == 1)}"'
# Mirror: row 50 of 64 (below) shows what row 13 (its reflection) shows.
check "ground mirror reflects the sky" sh -c 'fisheye2halfcube --ground mirror -p latlong --size 64 fe_equidistant.exr m.exr && a=$(wpcheck pixel m.exr 10 50) && b=$(wpcheck pixel m.exr 10 13) && echo $a $b | awk "{exit !(\$2 > 0.7 && \$4 == 1 && \$1 == \$5 && \$2 == \$6)}"'
expect_status 64 "ground on a half cube" fisheye2halfcube --ground black -p halfcube fe_equidistant.exr x.exr
expect_status 64 "a bad lens" fisheye2halfcube --lens fish fe_equidistant.exr x.exr
expect_status 64 "polynomial without coefficients" fisheye2halfcube --lens polynomial fe_equidistant.exr x.exr

# The image circle of a photograph: off-centre, in a wider frame. Made by
# placing an equidistant fisheye into a larger dark frame with oiiotool.
if command -v oiiotool >/dev/null 2>&1; then
    check "envgen sky fisheye" envgen --projection equidistant --size 200 sky fe_sky.exr
    check "off-centre circle in a 360×260 frame" oiiotool fe_sky.exr --ch R,G,B --cut 360x260-130-40 --eraseattrib "worldproj:.*" -d uint8 -o frame.png
    # Within 0.3 px: the 8-bit edge, encoded, leans outward by a fifth of a pixel.
    check "the circle is found" sh -c 'fisheye2halfcube -v frame.png found.exr 2> v.txt && sed -n "s/.*centre (\([0-9.]*\), \([0-9.]*\)) radius \([0-9.]*\) px (found.*/\1 \2 \3/p" v.txt | awk "{exit !(\$1 > 229.8 && \$1 < 230.2 && \$2 > 139.8 && \$2 < 140.2 && \$3 > 99.7 && \$3 < 100.3)}" || { cat v.txt; false; }'
    check "and gives the same half cube as the given circle" sh -c 'fisheye2halfcube --center 230,140 --radius 100 frame.png given.exr && wpcheck diff found.exr given.exr 0.03'
    # EXIF orientation 6 (turn 90° clockwise to display): OpenImageIO
    # reports it and leaves the pixels; the tool turns them, so the circle
    # at (230, 140) of the stored 360×260 is at (120, 230) of a 260×360.
    check "EXIF orientation 6" oiiotool frame.png --attrib:type=int Orientation 6 -o o6.jpg
    check "EXIF orientation is applied" sh -c 'fisheye2halfcube -v o6.jpg o6.exr 2> o6.txt && sed -n "s/.*: \([0-9]*\)×\([0-9]*\), image circle centre (\([0-9.]*\), \([0-9.]*\)).*/\1 \2 \3 \4/p" o6.txt | awk "{exit !(\$1 == 260 && \$2 == 360 && \$3 > 119.7 && \$3 < 120.3 && \$4 > 229.7 && \$4 < 230.3)}" || { cat o6.txt; false; }'
    # A batch from one fixed camera: the median circle for every frame, so
    # a frame whose rim is mostly hidden converts as the others do; alone
    # (--circle-per-frame) it stops as doubtful.
    mkdir -p fixed
    cp frame.png fixed/a.png && cp frame.png fixed/b.png
    check "a frame with most of its rim hidden" oiiotool frame.png --fill:color=0,0,0 300x260+0+0 -o fixed/c.png
    check "batch: one circle for all frames" sh -c 'fisheye2halfcube -v -o fixed_out/ fixed 2> fixed.txt && grep -q "median of 2 of 3 frames" fixed.txt || { cat fixed.txt; false; }'
    check "…the hidden frame with the camera's circle" sh -c 'fisheye2halfcube --center 230,140 --radius 100 fixed/c.png fixed_c.exr && wpcheck diff fixed_out/c.exr fixed_c.exr 0.03'
    checks=$((checks + 1))
    if fisheye2halfcube -q --circle-per-frame -o fixed_own/ fixed 2>/dev/null; then fail "--circle-per-frame: the hidden frame converts"; fi
    # Self-calibration from the sun: a day of envgen skies (equidistant,
    # 384 px, north up) with the sun at SPA's positions for Brétigny on
    # 2025-07-06 from 06:00 to 18:00 UTC, named by their UTC times, the
    # lens tags removed.
    mkdir -p sunf
    for h in 06 07 08 10 12 14 16 17 18; do
        read -r z a <<EOF_SUN
$(wpcheck sun 20250706${h}0000 48.600518 2.346795)
EOF_SUN
        el=$(awk "BEGIN{print 90 - $z}")
        envgen --projection equidistant --size 384 --sun "$a,$el" --sun-radius 1.5 sky sun_t.exr &&
            oiiotool sun_t.exr --eraseattrib "worldproj:.*" -o sunf/sky_20250706${h}0000.exr ||
            fail "sun frame $h"
    done
    check "--sun-calibrate" sh -c "fisheye2halfcube --sun-calibrate --site 48.600518,2.346795 --time-pattern 'sky_%Y%m%d%H%M%S' --write-lens sun_lens.json -o sunout/ sunf 2> sun.txt || { cat sun.txt; false; }"
    check "…9 frames, each residual under 0.1°" sh -c 'test "$(grep -c "residual" sun.txt)" = 9 && sed -n "s/.*residual \([0-9.]*\)°.*/\1/p" sun.txt | awk "\$1 >= 0.1 {bad = 1} END {exit bad}" || { cat sun.txt; false; }'
    check "…the camera: north 0, centre (192, 192)" sh -c 'sed -n "s/.*camera from 9 suns: centre (\([0-9.]*\), \([0-9.]*\)), north \([0-9.]*\)°.*/\1 \2 \3/p" sun.txt | awk "{n = \$3 > 180 ? \$3 - 360 : \$3; exit !(\$1 > 191.5 && \$1 < 192.5 && \$2 > 191.5 && \$2 < 192.5 && n > -0.2 && n < 0.2)}" || { cat sun.txt; false; }'
    check "…the converted frames hold the sky" test -s sunout/sky_20250706120000.exr
    expect_status 64 "--sun-calibrate without --site" fisheye2halfcube --sun-calibrate --time-pattern 'sky_%Y' -o sunout2/ sunf
    check "a grey frame" oiiotool --pattern constant:color=0.5,0.5,0.5 64x64 3 -d uint8 -o grey.png
    expect_status 65 "no dark surround: no circle" fisheye2halfcube grey.png x.exr
fi

# Batches: threads, a corrupt file among good ones, GNU parallel.
mkdir -p in out
for i in 1 2 3; do cp fe_equidistant.exr in/sky$i.exr; done
printf 'not an image at all' > in/sky0.exr
checks=$((checks + 1))
fisheye2halfcube -q -j 4 -o 'out/{name}_{n}.exr' in > batch.out 2> batch.err
st=$?
[ $st -ne 0 ] || fail "batch with a corrupt file exits 0"
grep -q "in/sky0.exr" batch.err || { fail "batch does not name the corrupt file"; cat batch.err; }
grep -q "1 of 4 files failed" batch.err || { fail "batch does not count the failure"; cat batch.err; }
for i in 1 2 3; do
    n=$((i + 1))
    check "batch wrote sky$i" wpcheck directions out/sky${i}_$n.exr 0.6
done
check "batch wrote nothing for the corrupt file" sh -c '! ls out | grep -q sky0'
check "batch of files named one by one" fisheye2halfcube -q -o 'out/{n}.exr' in/sky1.exr in/sky2.exr
check "…numbered" test -s out/2.exr
expect_status 64 "batch template without {name} or {n}" fisheye2halfcube -o out/x.exr in/sky1.exr in/sky2.exr
if command -v parallel >/dev/null 2>&1; then
    check "GNU parallel batch" sh -c 'ls in/sky[123].exr | parallel --will-cite -j 3 fisheye2halfcube -q -j 1 {} out/{/.}_p.exr'
    for i in 1 2 3; do
        check "parallel wrote sky$i" wpcheck diff out/sky${i}_p.exr hc_equidistant.exr 0 0
    done
    checks=$((checks + 1))
    if ls in/sky*.exr | parallel --will-cite fisheye2halfcube -q {} out/{/.}_q.exr 2>/dev/null; then
        fail "GNU parallel batch with a corrupt file exits 0"
    fi
fi

# Real photographs.
if [ -d "$DATA" ]; then
    if [ -f "$DATA/skycam/image_20250706152130.jpg" ]; then
        # Its rim is soft and busy (trees darker than the housing's halo over
        # a third of it): the automatic circle is refused as doubtful,
        # naming the options, not used several pixels off.
        expect_status 65 "skycam: a doubtful circle stops" fisheye2halfcube --size 64 "$DATA/skycam/image_20250706152130.jpg" sky_auto.png
        check "…naming --center and --radius" sh -c "fisheye2halfcube --size 64 '$DATA/skycam/image_20250706152130.jpg' sky_auto.png 2>&1 | grep -q -- '--center and --radius'"
        check "skycam photograph, circle given" sh -c "fisheye2halfcube -v --north 135 --center 1210.1,1032.5 --radius 825.4 --size 256 '$DATA/skycam/image_20250706152130.jpg' sky_half.png 2> sky.txt"
        check "skycam half cube is 512×512 uint8 sRGB" sh -c 'wpcheck info sky_half.png | grep -q "size 512x512"'
        # Its calibration maps (uint16: raw × 90/64000, raw × 360/64000;
        # 65535 outside): the fitted lens within 0.1° at the 95th percentile.
        if [ -f "$DATA/skycam/zenith_visible.jp2" ]; then
            maps="$DATA/skycam/zenith_visible.jp2,$DATA/skycam/azimuth_visible.jp2"
            expect_status 64 "integer maps need --calibration-scale" fisheye2halfcube --calibration "$maps" --size 64 "$DATA/skycam/image_20250706152130.jpg" x.png
            check "skycam with its calibration maps" sh -c "fisheye2halfcube --calibration '$maps' --calibration-scale 0.00140625,0.005625 --write-lens sky_lens.json --size 128 '$DATA/skycam/image_20250706152130.jpg' sky_cal.exr 2> cal.txt"
            check "…the fit's 95th percentile under 0.1°" sh -c 'sed -n "s/.*95th percentile \([0-9.]*\)°.*/\1/p" cal.txt | awk "{exit !(\$1 < 0.1)}" || { cat cal.txt; false; }'
            check "…the lens file names the polynomial and the maps' zenith" sh -c 'grep -q "\"model\": \"polynomial\"" sky_lens.json && grep -q "\"center\": \[1210\.0" sky_lens.json'
            check "…the output carries the lens" sh -c 'wpcheck info sky_cal.exr | grep -q "worldproj:lens-file={\"model\": \"polynomial\""'
            check "the lens file gives the same half cube" sh -c "fisheye2halfcube --lens-file sky_lens.json --size 128 '$DATA/skycam/image_20250706152130.jpg' sky_lf.exr && wpcheck diff sky_lf.exr sky_cal.exr 0 0"
        fi
    else
        echo "SKIP: skycam photograph not in $DATA"
    fi
    if [ -f "$DATA/domemaster3d/fulldome_2K.jpg" ]; then
        check "dome master converts" fisheye2halfcube -v --north 180 --size 256 "$DATA/domemaster3d/fulldome_2K.jpg" dome.exr
        check "dome master as a panorama" fisheye2halfcube --north 180 -p latlong --size 128 "$DATA/domemaster3d/fulldome_2K.jpg" dome_ll.exr
    else
        echo "SKIP: dome master not in $DATA"
    fi
else
    echo "SKIP: test images not found (\$WORLDPROJ_DATA)"
fi
# A lens file: written from a fisheye's own lens, read back (options
# beside it win); a broken one is bad data.
check "--write-lens" fisheye2halfcube --write-lens lens.json --size 64 fe_stereographic.exr lf1.exr
check "…a stereographic lens file" grep -q '"model": "stereographic"' lens.json
check "--lens-file gives the same half cube" sh -c 'fisheye2halfcube --lens-file lens.json --size 64 fe_stereographic.exr lf2.exr && wpcheck diff lf1.exr lf2.exr 0 0'
printf '{"model": "fish"}' > bad_lens.json
expect_status 65 "a lens file with an unknown model" fisheye2halfcube --lens-file bad_lens.json fe_stereographic.exr x.exr
expect_status 66 "a missing lens file" fisheye2halfcube --lens-file no_such_lens.json fe_stereographic.exr x.exr
# Dome masters from cube2omnimax carry their geometry (worldproj:circle,
# fov, north): read back with no --north 180 they hold their directions;
# with the lens named (the metadata then unused) they do not.
check "envgen directions cube" envgen --size 64 directions dcube.exr
check "cube2omnimax dome master" cube2omnimax --size 256 dcube.exr dm.exr
check "the dome master read back needs no --north" sh -c 'fisheye2halfcube --size 64 dm.exr dm_half.exr && env WPCHECK_SKIP_BELOW=5 wpcheck directions dm_half.exr 0.6'
fisheye2halfcube --lens equidistant --size 64 dm.exr dm_wrong.exr >/dev/null 2>&1
checks=$((checks + 1))
if env WPCHECK_SKIP_BELOW=5 wpcheck directions dm_wrong.exr 2 >/dev/null; then fail "the dome master's own geometry is not what makes it right"; fi
# cube2omnimax --lens-file: a polynomial dome master, its lens carried
# whole (worldproj:lens-file), read back with no options.
printf '{"model": "polynomial", "coefficients": [38, 3, -1.5], "fov": 180}' > poly_lens.json
check "cube2omnimax --lens-file" cube2omnimax --lens-file poly_lens.json --center 64,64 --size 128 dcube.exr dmp.exr
check "…tagged with its lens" sh -c 'wpcheck info dmp.exr | grep -q "worldproj:lens-file={\"model\": \"polynomial\".*\"coefficients\": \[38, 3, -1.5\]"'
check "the polynomial dome master read back with no options" sh -c 'fisheye2halfcube --size 32 dmp.exr dmp_half.exr && env WPCHECK_SKIP_BELOW=5 wpcheck directions dmp_half.exr 0.6'
# Tilt correction: a camera pitched 10° (or rolled 8°) off the zenith,
# made by envgen with that rotation, comes back level with the inverse
# --rotate. Measured: worst 1.0° (rim pixels; the part of the sky the tilted
# camera missed has alpha 0 and is not judged); uncorrected, 10.5° and 8.5°.
for r in 0,10,0:0,-10,0 0,0,8:0,0,-8; do
    tilt=${r%:*} inv=${r#*:}
    check "envgen fisheye of a camera turned $tilt" envgen --projection equidistant --rotate $tilt --size 256 directions tilt.exr
    check "fisheye2halfcube --rotate $inv" fisheye2halfcube --rotate $inv --size 64 tilt.exr level.exr
    check "the corrected half cube holds its directions" wpcheck directions level.exr 1.5
    fisheye2halfcube --size 64 tilt.exr unlevel.exr >/dev/null 2>&1
    checks=$((checks + 1))
    if wpcheck directions unlevel.exr 3 >/dev/null; then fail "a tilt of $tilt goes unnoticed without --rotate"; fi
done
# -o naming a directory: created, one EXR per input named after it.
mkdir -p dirin
check "photos for a directory batch" envgen --projection equidistant --size 64 sky dirin/one.exr
check "second photo" envgen --projection equidistant --size 64 gradient dirin/two.exr
check "batch from a directory into a new directory" fisheye2halfcube -o newdir/ dirin
check "…writes newdir/one.exr and newdir/two.exr" test -s newdir/one.exr -a -s newdir/two.exr
finish
