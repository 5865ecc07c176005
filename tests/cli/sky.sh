#!/usr/bin/env bash
# fisheye2halfcube's sky outputs: the horizon band, the cloud plane and
# the keogram (their geometry is checked pixel by pixel in test_sky.c;
# here the options, sizes, metadata and orientation through the tool), and
# frame times from EXIF (written by exiftool) for the keogram.
. "$(dirname "$0")/lib.sh"

check "envgen directions fisheye" envgen --projection equidistant --size 256 directions fe.exr

# Horizon: 30° over the fisheye's 90/128 degrees per pixel is 43 rows, 12
# times as wide; north (+Z) in the middle, west (+X) a quarter in, the
# top row at 40°.
check "horizon band" fisheye2halfcube --to horizon --altitudes 10,40 fe.exr hz.exr
check "horizon: 516×43, tagged" sh -c 'wpcheck info hz.exr | grep -q "size 516x43" && wpcheck info hz.exr | grep -q "meta worldproj:altitudes=10,40" && wpcheck info hz.exr | grep -q "meta worldproj:projection=horizon"'
check "horizon: north in the middle at 40° (top row)" sh -c 'wpcheck pixel hz.exr 258 0 | awk "{exit !(\$3 > 0.74 && \$3 < 0.78 && \$2 > 0.62 && \$2 < 0.66)}"'
check "horizon: west a quarter in, 10° (bottom row)" sh -c 'wpcheck pixel hz.exr 129 42 | awk "{exit !(\$1 > 0.97 && \$2 > 0.16 && \$2 < 0.19)}"'
check "horizon: east three quarters in" sh -c 'wpcheck pixel hz.exr 387 20 | awk "{exit !(\$1 < -0.85)}"'
check "horizon --size 20: 20 rows, square pixels" sh -c 'fisheye2halfcube --to horizon --altitudes 10,40 --size 20 fe.exr - | wpcheck info - | grep -q "size 240x20"'
expect_status 64 "altitudes reversed" fisheye2halfcube --to horizon --altitudes 40,10 fe.exr x.exr
expect_status 64 "altitudes without --to horizon" fisheye2halfcube --altitudes 0,30 fe.exr x.exr

# Cloud plane: 20 km across 64 px at 2 km, seen from below: the middle is
# the zenith, north (+Z) up, east (−X) on the left.
check "cloud plane" fisheye2halfcube --to cloudplane --cloud-height 2000 --extent 20000 --size 64 fe.exr cp.exr
check "cloud plane: tagged in metres" sh -c 'wpcheck info cp.exr | grep -q "meta worldproj:metres-per-pixel=312.5" && wpcheck info cp.exr | grep -q "meta worldproj:extent=20000,20000" && wpcheck info cp.exr | grep -q "meta worldproj:cloud-height=2000"'
check "cloud plane: middle is the zenith" sh -c 'wpcheck pixel cp.exr 32 32 | awk "{exit !(\$2 > 0.99)}"'
# Pixel (0, 32): 31.5 px west of the middle is −9843.75 m, at 2000 m up.
check "cloud plane: left is east, at the plane's distance" sh -c 'wpcheck pixel cp.exr 0 32 | awk "{exit !(\$1 < -0.97 && \$2 > 0.19 && \$2 < 0.21)}"'
check "cloud plane: top is north" sh -c 'wpcheck pixel cp.exr 32 0 | awk "{exit !(\$3 > 0.97)}"'
check "cloud plane: extent and scale set the size" sh -c 'fisheye2halfcube --to cloudplane --extent 8000 --metres-per-pixel 100 fe.exr - | wpcheck info - | grep -q "size 80x80"'
expect_status 64 "size, extent and scale together" fisheye2halfcube --to cloudplane --size 10 --extent 8000 --metres-per-pixel 100 fe.exr x.exr
expect_status 64 "cloud height without --to cloudplane" fisheye2halfcube --cloud-height 100 fe.exr x.exr

# Read back by the other tools from their metadata alone: the band's
# altitudes and the plane's scale are the file's, not the defaults.
check "horizon read back" sh -c 'envconvert --to latlong --size 128 hz.exr hz_pano.exr && wpcheck directions hz_pano.exr 0.5'
check "cloud plane read back" sh -c 'fisheye2halfcube --to cloudplane --cloud-height 500 --extent 3000 --size 64 fe.exr cp3.exr && envconvert --to latlong --size 128 cp3.exr cp_pano.exr && WPCHECK_SKIP_BELOW=20 wpcheck directions cp_pano.exr 0.5'

# Dome masters carry their geometry, tilt included: a tilted dome of the
# direction-encoded world reads back with no options (no --north 180, no
# --rotate) into a panorama that holds its directions.
check "envgen directions cube" envgen --size 64 directions world.exr
check "tilted dome master" cube2omnimax --tilt 30 --size 256 world.exr dome30.exr
check "dome master: tilt tagged" sh -c 'wpcheck info dome30.exr | grep -q "meta worldproj:tilt=30"'
check "tilted dome back to a panorama" fisheye2halfcube --to latlong --size 128 dome30.exr pano30.exr
check "…holds its directions, tilt undone" wpcheck directions pano30.exr 0.5
check "…and its lens-file keeps the tilt" sh -c 'wpcheck info pano30.exr | grep -q "\"tilt\": \[30, 0\]"'
check "an upright dome back to a panorama" sh -c 'cube2omnimax --size 256 world.exr dome0.exr && fisheye2halfcube --to latlong --size 128 dome0.exr pano0.exr && wpcheck directions pano0.exr 0.5'
check "--rotate given wins over the file's tilt" sh -c 'fisheye2halfcube --to latlong --size 128 --rotate 0,0,0 dome30.exr p.exr && ! wpcheck directions p.exr 5'

# Keogram: three frames of one sky, each brighter than the last by its
# name (a, b, c), their EXIF times out of that order (b first, then c,
# then a, with c's time given in +02:00 and a sub-second), so the columns
# must come out b, c, a.
if command -v exiftool >/dev/null 2>&1; then
    check "envgen sky fisheye" envgen --projection equidistant --size 128 sky sky.exr
    for f in a:3 b:1 c:2; do
        check "frame ${f%:*}" oiiotool sky.exr --mulc ${f#*:},${f#*:},${f#*:},1 -d float -o ${f%:*}.tif
    done
    check "EXIF times" sh -c 'exiftool -q -overwrite_original -DateTimeOriginal="2026:06:21 04:32:00" a.tif &&
        exiftool -q -overwrite_original -DateTimeOriginal="2026:06:21 04:30:00" b.tif &&
        exiftool -q -overwrite_original -DateTimeOriginal="2026:06:21 06:31:00" -OffsetTimeOriginal="+02:00" -SubSecTimeOriginal=25 c.tif'
    check "keogram from EXIF times" fisheye2halfcube --to keogram --center 64,64 --radius 64 --verbose -o keo.exr a.tif b.tif c.tif
    check "keogram: 3 columns of 128 rows" sh -c 'wpcheck info keo.exr | grep -q "size 3x128"'
    check "keogram: the time axis" sh -c 'wpcheck info keo.exr | grep -q "meta worldproj:keogram-ticks=0.5=2026-06-21T04:30:00Z,1.5=2026-06-21T04:31:00.250Z,2.5=2026-06-21T04:32:00Z"'
    check "keogram: columns in time order (b, c, a)" sh -c 'b=$(wpcheck pixel keo.exr 0 64) c=$(wpcheck pixel keo.exr 1 64) a=$(wpcheck pixel keo.exr 2 64); echo $b $c $a | awk "{exit !(\$2 > 0 && \$6 > 1.9 * \$2 && \$6 < 2.1 * \$2 && \$10 > 2.9 * \$2 && \$10 < 3.1 * \$2)}"'
    check "keogram: --verbose names each column" sh -c 'fisheye2halfcube --to keogram --center 64,64 --radius 64 --verbose -o keo2.exr a.tif b.tif c.tif 2>&1 | grep -q "keogram column 1: 2026-06-21T04:31:00.250Z (c.tif)"'
    # JPEG's EXIF (an APP1 segment) as well as TIFF's.
    check "JPEG frames with EXIF times" sh -c 'oiiotool sky.exr -o j1.jpg && oiiotool sky.exr --mulc 2,2,2,1 -o j2.jpg &&
        exiftool -q -overwrite_original -DateTimeOriginal="2026:06:21 05:00:00" j1.jpg &&
        exiftool -q -overwrite_original -DateTimeOriginal="2026:06:21 04:59:59" -SubSecTimeOriginal=5 j2.jpg'
    check "keogram of JPEGs by their EXIF times" sh -c 'fisheye2halfcube --to keogram --center 64,64 --radius 64 -o keoj.exr j1.jpg j2.jpg && wpcheck info keoj.exr | grep -q "keogram-ticks=0.5=2026-06-21T04:59:59.500Z,1.5=2026-06-21T05:00:00Z"'
    # By name instead: a pattern wins over EXIF.
    check "names with times" sh -c 'cp a.tif s_20260621_0500.tif && cp b.tif s_20260621_0400.tif'
    check "keogram from --time-pattern" fisheye2halfcube --to keogram --center 64,64 --radius 64 --time-pattern s_%Y%m%d_%H%M -o keo3.exr s_20260621_0500.tif s_20260621_0400.tif
    check "keogram by name: b's frame first" sh -c 'wpcheck info keo3.exr | grep -q "keogram-start=2026-06-21T04:00:00Z" && x=$(wpcheck pixel keo3.exr 0 64) y=$(wpcheck pixel keo3.exr 1 64) && echo $x $y | awk "{exit !(\$6 > 2.9 * \$2)}"'
    check "a frame without a time" oiiotool sky.exr -d float -o notime.tif
    expect_status 65 "keogram with a frame without time" fisheye2halfcube --to keogram --center 64,64 --radius 64 -o keo4.exr notime.tif
    # The sun self-calibration from EXIF times: a day of envgen skies
    # (equidistant, 384 px, north up) with the sun at SPA's positions for
    # Brétigny on 2025-07-06, named without times, each carrying its time
    # in EXIF as the local clock (UTC+02:00) with OffsetTimeOriginal.
    mkdir -p sunx
    i=0
    for h in 06 07 08 10 12 14 16 17 18; do
        i=$((i + 1))
        read -r z a <<EOF_SUN
$(wpcheck sun 20250706${h}0000 48.600518 2.346795)
EOF_SUN
        el=$(awk "BEGIN{print 90 - $z}")
        local_h=$(printf %02d $((10#$h + 2)))
        envgen --projection equidistant --size 384 --sun "$a,$el" --sun-radius 1.5 sky sun_t.exr &&
            oiiotool sun_t.exr --eraseattrib "worldproj:.*" -d float -o sunx/frame$i.tif &&
            exiftool -q -overwrite_original -DateTimeOriginal="2025:07:06 $local_h:00:00" \
                -OffsetTimeOriginal="+02:00" sunx/frame$i.tif || fail "sun frame $h"
    done
    check "--sun-calibrate from EXIF times" sh -c "fisheye2halfcube --sun-calibrate --site 48.600518,2.346795 -o sunxout/ sunx 2> sunx.txt || { cat sunx.txt; false; }"
    check "…9 frames, each residual under 0.1°" sh -c 'test "$(grep -c "residual" sunx.txt)" = 9 && sed -n "s/.*residual \([0-9.]*\)°.*/\1/p" sunx.txt | awk "\$1 >= 0.1 {bad = 1} END {exit bad}" || { cat sunx.txt; false; }'
    check "…the camera: north 0, centre (192, 192)" sh -c 'sed -n "s/.*camera from 9 suns: centre (\([0-9.]*\), \([0-9.]*\)), north \([0-9.]*\)°.*/\1 \2 \3/p" sunx.txt | awk "{n = \$3 > 180 ? \$3 - 360 : \$3; exit !(\$1 > 191.5 && \$1 < 192.5 && \$2 > 191.5 && \$2 < 192.5 && n > -0.2 && n < 0.2)}" || { cat sunx.txt; false; }'
    expect_status 64 "keogram without -o" fisheye2halfcube --to keogram --center 64,64 --radius 64 a.tif keo5.exr
else
    echo "SKIP: exiftool not installed (Debian: libimage-exiftool-perl): keogram checks"
fi
finish
