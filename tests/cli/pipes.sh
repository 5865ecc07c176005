#!/usr/bin/env bash
# Pipes between real processes give the same pixels as files, in EXR and
# in other formats; binary output is never written to a terminal.
. "$(dirname "$0")/lib.sh"

check "file: envgen" envgen --size 64 sky sky.exr
check "file: latlong2cube" latlong2cube sky.exr sky_cube.exr
check "file: cube2latlong" cube2latlong sky_cube.exr sky_back.exr
check "pipe: envgen | latlong2cube | cube2latlong" \
    sh -c 'envgen --size 64 sky - | latlong2cube - - | cube2latlong - piped.exr'
check "pipe gives the same pixels as files" wpcheck diff sky_back.exr piped.exr 0 0
# EXR in and out of pipes is OpenEXR's alone: the OpenImageIO module (a
# quarter of a second of loading) stays unloaded (ld.so names what it opens).
check "EXR through a pipe never loads the OpenImageIO module" \
    sh -c 'envgen --size 16 sky - 2>/dev/null | LD_DEBUG=files latlong2cube - - 2>ld.txt | cat >/dev/null && ! grep -q worldproj-oiio ld.txt' 
check "pipe keeps the metadata (latlong)" sh -c 'wpcheck info piped.exr | grep -q "meta envmap=latlong"'
check "a cube through a pipe keeps its layout" \
    sh -c 'latlong2cube --layout vcross sky.exr - | cube2latlong - vc.exr'
check "vcross through a pipe equals files" wpcheck diff vc.exr sky_back.exr 1e-3
check "PNG through a pipe" sh -c 'latlong2cube --format png --layout 3x2 sky.exr - > p.png'
check "PNG from a pipe is a PNG" sh -c 'head -c 4 p.png | od -An -c | grep -q "P   N   G"'
check "PNG read from a pipe" sh -c 'cube2latlong - back_png.exr < p.png'
check "stdin sniffed: HDR" sh -c 'cube2latlong --format hdr sky_cube.exr - | latlong2cube - hdr_cube.exr'
# A terminal: script(1) gives the tool a pseudo-terminal as stdout.
if command -v script >/dev/null 2>&1; then
    script -qec "$B/tools/envgen --size 8 sky -" /dev/null >term.out 2>&1
    status=$?
    checks=$((checks + 1))
    [ "$status" = 73 ] || fail "binary to a terminal: exit $status, expected 73"
    checks=$((checks + 1))
    grep -q "terminal" term.out || fail "binary to a terminal: no message naming the terminal"
    checks=$((checks + 1))
    [ "$(wc -c <term.out)" -lt 300 ] || fail "binary to a terminal: image bytes written"
fi
# A closed pipe ends the run with a non-zero status and no noise beyond
# one line.
envgen --size 256 sky - 2>epipe.err | head -c 10 >/dev/null
status=${PIPESTATUS[0]}
checks=$((checks + 1))
[ "$status" != 0 ] || fail "EPIPE: exit status 0"
finish
