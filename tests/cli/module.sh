#!/usr/bin/env bash
# module.sh — OpenImageIO is a module loaded on demand: no program links
# it, OpenEXR and PNG files and pipes work without it (and never load it),
# and a format that needs it
# fails cleanly (status 78, one line naming the file and the module, no
# output) when it cannot be loaded.
. "$(dirname "$0")/lib.sh"

if command -v readelf >/dev/null; then
    for t in latlong2cube cube2latlong envgen mipcube; do
        checks=$((checks + 1))
        if readelf -d "$B/tools/$t" | grep NEEDED | grep -qi openimageio; then
            fail "$t links OpenImageIO"
        fi
    done
fi

export WORLDPROJ_OIIO_MODULE=$WORK/no-such-module.so
check "EXR written without the module" envgen -q --size 16 --projection cube directions cube.exr
check "EXR pipe without the module" sh -c \
    'envgen -q --size 16 --projection cube directions - | cube2latlong -q - - | latlong2cube -q - back.exr'
# Two resamplings of 16-pixel faces: corner pixels within 2 degrees.
check "EXR round trip keeps directions" wpcheck directions back.exr 2
check "mip-mapped EXR without the module" mipcube -q --size 8 cube.exr mip.exr
expect_status 78 "TIFF output needs the module" cube2latlong -q cube.exr out.tif
check "message names the file and the module" sh -c \
    'grep -q "^cube2latlong: out.tif: .*OpenImageIO module.*no-such-module.so" .stderr'
check "no partial output" sh -c '! ls -a | grep -q "out\.tif"'

# PNG is read and written directly (libproj/io/io_png.c): files, pipes, every
# pixel type; its image data one valid zlib stream (Python's zlib checks
# the adler32 of the strips compressed in parallel) of the right size.
envgen -q --size 64 sky sky.exr
check "PNG written without the module" latlong2cube -q --size 32 sky.exr cube.png
check "PNG read without the module" cube2latlong -q cube.png ll.exr
check "16-bit PNG round trip without the module" sh -c \
    'latlong2cube -q --type uint16 sky.exr c16.png && cube2latlong -q --type uint8 c16.png l8.png'
check "PNG pipe without the module" sh -c \
    'envgen -q --size 32 --format png grid - | latlong2cube -q --format png - - | cube2latlong -q - back.png'
check "the PNG envmap attribute read back" sh -c \
    'cube2latlong -q back.png - | latlong2cube -q - again.exr'
if command -v python3 >/dev/null; then
    check "PNG image data is one zlib stream" python3 - cube.png c16.png back.png <<'PY'
import struct, sys, zlib
for name in sys.argv[1:]:
    d = open(name, "rb").read()
    assert d[:8] == b"\x89PNG\r\n\x1a\n", name
    p, idat, ihdr = 8, b"", None
    while p < len(d):
        n, = struct.unpack(">I", d[p:p + 4])
        kind, body = d[p + 4:p + 8], d[p + 8:p + 8 + n]
        assert zlib.crc32(kind + body) == struct.unpack(">I", d[p + 8 + n:p + 12 + n])[0], name
        if kind == b"IHDR":
            ihdr = struct.unpack(">IIBBBBB", body)
        if kind == b"IDAT":
            idat += body
        p += 12 + n
    w, h, depth, ctype = ihdr[:4]
    ch = {0: 1, 2: 3, 4: 2, 6: 4}[ctype]
    raw = zlib.decompress(idat)
    assert len(raw) == h * (1 + w * ch * depth // 8), (name, len(raw))
PY
fi
unset WORLDPROJ_OIIO_MODULE
check "TIFF written with the module" cube2latlong -q cube.exr ll.tif
check "TIFF read without the module (libproj/io/io_tiff.c)" \
    env WORLDPROJ_OIIO_MODULE=$WORK/no-such-module.so latlong2cube -q ll.tif c.exr
check "TIFF input does not load the module" sh -c \
    'LD_DEBUG=files latlong2cube -q ll.tif c.exr 2>&1 | grep -c worldproj-oiio | grep -qx 0'
check "Radiance HDR written with the module" cube2latlong -q cube.exr ll.hdr
WORLDPROJ_OIIO_MODULE=$WORK/no-such-module.so expect_status 78 "Radiance HDR input needs the module" \
    latlong2cube -q ll.hdr c2.exr
check "no output" test ! -e c2.exr
# Found and loadable, the module is still not loaded for PNG.
check "PNG in and out do not load the module" sh -c \
    'LD_DEBUG=files cube2latlong -q cube.png out.png 2>&1 | grep -c worldproj-oiio | grep -qx 0'
check "PNG output is there" test -s out.png

# JPEG is read and written directly (libproj/io/io_jpeg.c; tests/test_jpeg.c
# compares it with the module): files and pipes work without the module.
export WORLDPROJ_OIIO_MODULE=$WORK/no-such-module.so
check "JPEG written without the module" cube2latlong -q cube.exr ll.jpg
check "JPEG read without the module" latlong2cube -q ll.jpg c_jpg.exr
check "JPEG pipe without the module" sh -c \
    'cube2latlong -q --format jpeg cube.exr - | latlong2cube -q - c_pipe.exr'
check "…the same image as through the file" cmp c_pipe.exr c_jpg.exr
check "JPEG to JPEG without the module" latlong2cube -q --layout 3x2 ll.jpg c32.jpg
check "…a 3x2 cube of 8-bit JPEG" sh -c 'wpcheck info c32.jpg | grep -qx "type uint8"'
unset WORLDPROJ_OIIO_MODULE

# A tiled header claiming 1×1 tiles over 60000×30000 pixels in a file of
# a few hundred bytes: OpenEXR would allocate a 14 GB tile offset table
# before reading a pixel; refused as damaged data instead.
python3 - <<'PY'
import struct
def attr(name, type, data):
    return name.encode() + b"\0" + type.encode() + b"\0" + struct.pack("<i", len(data)) + data
ch = b"".join(c.encode() + b"\0" + struct.pack("<iBBBBii", 1, 0, 0, 0, 0, 1, 1) for c in "BGR") + b"\0"
box = struct.pack("<iiii", 0, 0, 59999, 29999)
h = (attr("channels", "chlist", ch) + attr("compression", "compression", b"\3") +
     attr("dataWindow", "box2i", box) + attr("displayWindow", "box2i", box) +
     attr("lineOrder", "lineOrder", b"\0") + attr("pixelAspectRatio", "float", struct.pack("<f", 1)) +
     attr("screenWindowCenter", "v2f", struct.pack("<ff", 0, 0)) +
     attr("screenWindowWidth", "float", struct.pack("<f", 1)) +
     attr("tiles", "tiledesc", struct.pack("<IIB", 1, 1, 0)) + b"\0")
open("forged_tiles.exr", "wb").write(b"\x76\x2f\x31\x01" + struct.pack("<I", 2 | 0x200) + h + bytes(64))
PY
expect_status 65 "tiled EXR claiming 1.8e9 tiles in a small file" latlong2cube -q forged_tiles.exr o.exr
check "refused for its tile count" grep -q "tiles in a file of only" .stderr
finish
