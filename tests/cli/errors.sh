#!/usr/bin/env bash
# Errors: one line "tool: FILE: problem" on standard error, the documented
# exit status, and no output file left behind (an existing one untouched).
. "$(dirname "$0")/lib.sh"

envgen --size 16 sky good.exr
expect_status 66 "missing input" latlong2cube missing.exr out.exr
check "no output after a missing input" test ! -e out.exr
check "message names the file" grep -q "missing.exr" .stderr
printf 'this is not an image\n' > garbage.exr
expect_status 65 "unreadable input" latlong2cube garbage.exr out.exr
check "no output after unreadable input" test ! -e out.exr
for tool in latlong2cube cube2latlong envgen; do
    expect_status 64 "$tool: unknown option" $tool --frobnicate good.exr out.exr
    check "$tool: the message names the option" grep -q "^$tool: unknown option '--frobnicate'" .stderr
    expect_status 64 "$tool: missing arguments" $tool
    expect_status 64 "$tool: --size 0" $tool --size 0 sky out.exr
    expect_status 64 "$tool: option without its value" $tool sky out.exr --size
done
expect_status 64 "bad filter" latlong2cube --filter sinc good.exr out.exr
expect_status 64 "bad layout" latlong2cube --layout 7x1 good.exr out.exr
expect_status 64 "bad rotate" latlong2cube --rotate 1,2 good.exr out.exr
expect_status 64 "bad face order" latlong2cube --face-order rludfx good.exr out.exr
expect_status 73 "output directory missing" latlong2cube good.exr nodir/out.exr
check "no file in a missing directory" test ! -e nodir
mkdir adir
expect_status 73 "output is a directory" latlong2cube good.exr adir
check "directory untouched" test -d adir
# An existing output stays byte-identical when a run fails.
cp good.exr keep.exr
cksum keep.exr > keep.sum
expect_status 65 "failed run over an existing output" latlong2cube garbage.exr keep.exr
check "existing output untouched" sh -c 'cksum keep.exr | cmp - keep.sum'
check "no temporary files left" sh -c '! ls -A | grep -q "^\.keep\|\.tmp"'
# Wrong shapes: messages give the sizes.
oiiotool --create 100x70 3 -o odd.exr >/dev/null 2>&1
expect_status 65 "cube of no known proportions" cube2latlong odd.exr out.exr
check "message gives the size" grep -q "100.70" .stderr
expect_status 65 "latlong far from 2:1" latlong2cube odd.exr out.exr
check "message gives the size" grep -q "100.70" .stderr
if [ -w /dev/full ]; then
    TOOL=latlong2cube expect_status 74 "writing to /dev/full" sh -c 'latlong2cube good.exr - > /dev/full'
fi
finish
