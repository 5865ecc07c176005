#!/usr/bin/env bash
# Colour: 8-bit sRGB inputs are filtered in linear light and re-encoded on
# 8-bit output; float outputs are linear; broken configurations fail
# before anything is written.
. "$(dirname "$0")/lib.sh"

# A uniform sRGB 0.5 (8-bit 128) panorama: linear 0.2140 inside, 128 again
# on 8-bit output.
oiiotool --create 64x32 3 --fill:color=0.50196,0.50196,0.50196 0,0,64,32 -d uint8 -o grey.png >/dev/null 2>&1
check "grey PNG made" test -s grey.png
check "PNG → EXR cube" latlong2cube grey.png grey_cube.exr
check "EXR output is linear (0.2158 for 128)" sh -c 'wpcheck stats grey_cube.exr | head -1 | awk "{exit !(\$4 > 0.2150 && \$4 < 0.2166)}"'
check "PNG → PNG cube" latlong2cube grey.png grey_cube.png
check "PNG output is re-encoded (128)" sh -c 'wpcheck stats grey_cube.png | head -1 | awk "{m=\$4*255; exit !(m > 127.5 && m < 128.5)}"'
check "PNG output is 8-bit" sh -c 'wpcheck info grey_cube.png | grep -q "type uint8"'
# A fine black-and-white checkerboard averages in linear light: linear
# 0.5 is sRGB 188; averaging the encoded values would give 128.
oiiotool --pattern checker:width=1:height=1:color1=0,0,0:color2=1,1,1 256x128 3 -d uint8 -o checks.png >/dev/null 2>&1
check "checkerboard made" test -s checks.png
check "checkerboard → small cube" latlong2cube --filter supersample --supersample 16 --size 4 checks.png checks_cube.png
check "averaged in linear light (≈188, not 128)" sh -c 'wpcheck stats checks_cube.png | head -1 | awk "{m=\$4*255; exit !(m > 180 && m < 196)}"'
# --colorspace-in overrides the file's own: raw data is not converted.
check "--colorspace-in raw" latlong2cube --colorspace-in raw grey.png grey_raw.exr
check "raw input kept as is (0.502)" sh -c 'wpcheck stats grey_raw.exr | head -1 | awk "{exit !(\$4 > 0.50 && \$4 < 0.504)}"'
check "--colorspace-out linear on 8-bit output" latlong2cube --colorspace-out linear grey.png grey_lin.png
check "linear 8-bit output holds 55" sh -c 'wpcheck stats grey_lin.png | head -1 | awk "{m=\$4*255; exit !(m > 54 && m < 56)}"'
# Errors.
expect_status 78 "unknown colour space" latlong2cube --colorspace-in nonesuch grey.png out.exr
check "no output after a colour error" test ! -e out.exr
printf 'ocio_profile_version: 2\nthis is: [not a config\n' > bad.ocio
OCIO=$WORK/bad.ocio expect_status 78 "broken \$OCIO" latlong2cube grey.png out.exr
check "message names the config" grep -q "bad.ocio" .stderr
check "no output after a broken config" test ! -e out.exr
OCIO=$WORK/missing.ocio expect_status 78 "missing \$OCIO" latlong2cube grey.png out.exr
finish
