#!/usr/bin/env bash
# GPU textures: KTX 2.0, KTX 1.1 and DDS cubes with all mip levels from
# mipcube, one level from latlong2cube and diffusemap; the BRDF table;
# per-level face files; tiled mip-mapped TIFF (.tx). Checked by our own
# readers (the library reads them back: directions, values against the
# EXR levels) and, for KTX 2.0, by ktx-parse, the parser three.js uses,
# installed with npm into this test's folder in the build tree (the KTX2
# part skips, saying so, without node, npm or the registry), and by
# three.js's KTX2Loader.
#
# No independent reader here takes float DDS or uncompressed KTX 1.1:
# OpenImageIO 2.4 ("Unsupported compression type"), FFmpeg's dds decoder
# and three.js's DDSLoader and KTXLoader all refuse them; those files are
# checked by our readers and their header fields below.
. "$(dirname "$0")/lib.sh"

check "directions" envgen --size 64 directions dir.exr
check "mipcube box to KTX2, and the levels as EXR" \
    mipcube --kind box --size 32 --levels-template lev_%d.exr dir.exr box.ktx2
check "level files in KTX order (1x6) by default" sh -c 'wpcheck info lev_0.exr | grep -q "worldproj:layout=1x6"'
for e in ktx dds; do
    check "mipcube box to .$e" mipcube --kind box --size 32 dir.exr box.$e
done
for e in ktx2 ktx dds; do
    check "$e read back: each texel its own direction" wpcheck directions box.$e 1.5
    check "$e level 0 is the EXR level 0" wpcheck diff box.$e lev_0.exr 1e-6 1e-6
    check "$e to latlong is the EXR's" sh -c "cube2latlong --size 32 box.$e a.exr && cube2latlong --size 32 lev_0.exr b.exr && wpcheck diff a.exr b.exr 1e-6 1e-6"
done
check "half KTX2" mipcube --kind box --size 32 --type half dir.exr half.ktx2
check "half: within half precision of float" wpcheck diff half.ktx2 lev_0.exr 1e-3 1e-3
check "constant" oiiotool --pattern constant:color=0.5,3,100 64x32 3 -d float -o const.exr
check "RGB9E5 of a constant" mipcube --kind box --size 16 --compression rgb9e5 const.exr e.ktx2
check "RGB9E5 reads back within its 9-bit mantissa" sh -c 'wpcheck stats e.ktx2 | awk "
    NR == 1 && (\$6 < 0.49 || \$8 > 0.51) { exit 1 }
    NR == 2 && (\$6 < 2.95 || \$8 > 3.05) { exit 1 }
    NR == 3 && (\$6 < 99.5 || \$8 > 100.5) { exit 1 }"'

# The sizes and offsets, against the specifications' field positions.
check "KTX2 header: 6 faces, 6 levels, level 0 data at the end" python3 - box.ktx2 <<'PY'
import struct, sys
b = open(sys.argv[1], "rb").read()
assert b[:12] == b"\xabKTX 20\xbb\r\n\x1a\n"
vk, ts, w, h, d, layers, faces, levels, sc = struct.unpack_from("<9I", b, 12)
assert (vk, ts, w, h, d, layers, faces, levels, sc) == (109, 4, 32, 32, 0, 0, 6, 6, 0), (vk, ts, w, h, faces, levels)
prev_end = None
for l in range(levels - 1, -1, -1):
    off, n, un = struct.unpack_from("<3Q", b, 80 + 24 * l)
    side = max(1, 32 >> l)
    assert n == un == 6 * side * side * 16 and off % 16 == 0, (l, off, n)
    if prev_end is not None:
        assert prev_end <= off < prev_end + 16, (l, prev_end, off)
    prev_end = off + n
assert prev_end == len(b)
PY
check "KTX 1.1 header: GL_RGBA32F, 6 faces, 6 levels, imageSize per face" python3 - box.ktx <<'PY'
import struct, sys
b = open(sys.argv[1], "rb").read()
assert b[:12] == b"\xabKTX 11\xbb\r\n\x1a\n"
f = struct.unpack_from("<13I", b, 12)
assert f[0] == 0x04030201 and f[1] == 0x1406 and f[2] == 4 and f[3] == 0x1908, f
assert f[4] == 0x8814 and f[5] == 0x1908 and f[6:9] == (32, 32, 0) and f[9:12] == (0, 6, 6), f
p = 64 + f[12]
kv = b[64:p]
assert b"KTXorientation\0S=r,T=d\0" in kv, kv
for l in range(6):
    side = max(1, 32 >> l)
    (size,) = struct.unpack_from("<I", b, p)
    assert size == side * side * 16, (l, size)
    p += 4 + 6 * size
assert p == len(b)
PY
check "DDS header: DX10, cube, 6 mips, R32G32B32A32_FLOAT" python3 - box.dds <<'PY'
import struct, sys
b = open(sys.argv[1], "rb").read()
assert b[:4] == b"DDS "
size, flags, h, w, pitch, depth, mips = struct.unpack_from("<7I", b, 4)
assert size == 124 and (h, w, mips) == (32, 32, 6) and flags & 0x20007 == 0x20007 and pitch == 32 * 16
pf_size, pf_flags = struct.unpack_from("<2I", b, 76)
assert pf_size == 32 and pf_flags & 4 and b[84:88] == b"DX10"
caps, caps2 = struct.unpack_from("<2I", b, 108)
assert caps == 0x401008 and caps2 == 0xFE00, (hex(caps), hex(caps2))
fmt, dim, misc, arr, misc2 = struct.unpack_from("<5I", b, 128)
assert (fmt, dim, misc, arr) == (2, 3, 4, 1), (fmt, dim, misc, arr)
assert len(b) == 148 + 6 * sum(max(1, 32 >> l) ** 2 * 16 for l in range(6))
PY

# One level from the conversion tools.
check "latlong2cube to KTX2" latlong2cube --size 16 dir.exr one.ktx2
check "latlong2cube KTX2: directions" wpcheck directions one.ktx2 4
check "diffusemap --projection cube to DDS" diffusemap --projection cube --size 8 dir.exr diffuse.dds
check "diffusemap DDS reads back as a cube" sh -c 'wpcheck info diffuse.dds | grep -q "size 8x48"'
TOOL=latlong2cube expect_status 64 "another layout into KTX refused" latlong2cube --layout exr --size 16 dir.exr bad.ktx2
TOOL=mipcube expect_status 64 "an unknown KTX compression refused" mipcube --size 16 --compression zip dir.exr bad.ktx2
check "no partial output left" sh -c '! ls bad.ktx2 .bad* 2>/dev/null'

# The BRDF table beside the cube, as a 2D texture and as EXR.
check "one command: GGX cube and BRDF table as KTX2" mipcube --size 16 --brdf-lut lut.ktx2 dir.exr spec.ktx2
check "the BRDF table as EXR" mipcube --size 16 --levels 1 --brdf-lut lut.exr dir.exr spec1.ktx2
check "BRDF KTX2 is the EXR table" wpcheck diff lut.ktx2 lut.exr 1e-6 1e-6
check "BRDF KTX2 is a 128x128 2D texture" sh -c 'wpcheck info lut.ktx2 | grep -q "size 128x128"'
check "multiscatter: G = A + B" sh -c 'mipcube --size 16 --levels 1 --brdf-form multiscatter --brdf-lut ms.exr dir.exr spec2.ktx2 && python3 -c "
import subprocess
def px(f, x, y): return [float(v) for v in subprocess.check_output([\"wpcheck\", \"pixel\", f, str(x), str(y)]).split()[-3:]]
for x, y in ((0, 0), (40, 90), (127, 127)):
    a, m = px(\"lut.exr\", x, y), px(\"ms.exr\", x, y)
    assert abs(m[0] - a[1]) < 1e-6 and abs(m[1] - a[0] - a[1]) < 1e-5 and abs(m[2] - a[2]) < 1e-6, (a, m)
"'

# Per-level files in every layout, faces included.
check "--layout faces level files" mipcube --size 16 --kind box --layout faces --levels-template 'fl_%d_%s.exr' dir.exr fl.ktx2
check "face files: level 2, six of them" sh -c 'ls fl_2_px.exr fl_2_nx.exr fl_2_py.exr fl_2_ny.exr fl_2_pz.exr fl_2_nz.exr'
check "face files read as a cube: directions" sh -c "cube2latlong --size 32 'fl_0_%s.exr' fl.exr && wpcheck directions fl.exr 2"
TOOL=mipcube expect_status 64 "--layout faces without %s refused" mipcube --size 16 --layout faces --levels-template 'fl_%d.exr' dir.exr fl.ktx2

# Tiled mip-mapped TIFF (.tx, as maketx writes it) through OpenImageIO:
# the same levels as the EXR, which OpenImageIO reads as MIP levels.
check "mipcube to .tx" mipcube --size 16 dir.exr s.tx
check "mipcube to .exr" mipcube --size 16 dir.exr s.exr
check ".tx: a cube-face environment with 7 MIP levels" sh -c 'iinfo -v s.tx | grep -q "MIP-map levels: 16x96 8x48 4x24 2x12 1x6 1x3 1x1" && iinfo -v s.tx | grep -q "textureformat: \"CubeFace Environment\""'
check ".tx: every level the EXR's (idiff -a)" idiff -a s.tx s.exr
check "mipcube to .tif too" sh -c 'mipcube --size 16 dir.exr s.tif && iinfo -v s.tif | grep -q "MIP-map levels: 16x96"'

# ktx-parse, the independent reader.
. "$(dirname "$0")/npm.sh"
if npm_readers "KTX2 by ktx-parse"; then
    check "ktx-parse: mipcube KTX2 (float), directions in KTX's convention" \
        node "$NPM/check.mjs" box.ktx2 rgba32f 32 6 1 kp
    for l in 0 1 2 3 4 5; do
        check "ktx-parse: level $l's values are the EXR level's" wpcheck diff kp_$l.pfm lev_$l.exr 1e-6 1e-6
    done
    check "ktx-parse: half" node "$NPM/check.mjs" half.ktx2 rgba16f 32 6 1
    check "ktx-parse: RGB9E5" node "$NPM/check.mjs" e.ktx2 rgb9e5 16 5 0
    check "ktx-parse: latlong2cube's one level" node "$NPM/check.mjs" one.ktx2 rgba32f 16 1 1
    # three.js's KTX2Loader (r187): RGBAFormat 1023, FloatType 1015,
    # HalfFloatType 1016, RGBFormat 1022 with UnsignedInt5999Type 35902,
    # linear sRGB from the DFD, every level with all six faces' samples.
    # It makes an uncompressed cube a DataTexture (2D, faces stacked), not
    # a cube texture: three.js builds cubes only from compressed formats.
    check "three.js KTX2Loader: float cube, 6 levels" sh -c "node '$NPM/loader.mjs' box.ktx2 | grep -qx 'DataTexture 1023 1015 srgb-linear 6 32,32,24576 16,16,6144 8,8,1536 4,4,384 2,2,96 1,1,24'"
    check "three.js KTX2Loader: half cube" sh -c "node '$NPM/loader.mjs' half.ktx2 | grep -q '^DataTexture 1023 1016 srgb-linear 6 32,32,24576 '"
    check "three.js KTX2Loader: RGB9E5 cube" sh -c "node '$NPM/loader.mjs' e.ktx2 | grep -q '^DataTexture 1022 35902 srgb-linear 5 16,16,1536 '"
    check "three.js KTX2Loader: the BRDF table" sh -c "node '$NPM/loader.mjs' lut.ktx2 | grep -qx 'DataTexture 1023 1015 srgb-linear 1 128,128,65536'"
    check "charlie" mipcube --kind charlie --size 16 dir.exr sheen.ktx2
    check "ktx-parse: the sheen cube" node "$NPM/check.mjs" sheen.ktx2 rgba32f 16 5 0
    check "ggx" mipcube --size 16 dir.exr ggx.ktx2
    check "ktx-parse: GGX cube, level 0 a mirror" node "$NPM/check.mjs" ggx.ktx2 rgba32f 16 5 1
fi
finish
