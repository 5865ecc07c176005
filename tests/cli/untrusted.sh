#!/usr/bin/env bash
# Untrusted input (DESIGN.md): formats are chosen by their bytes from an
# allow-list, never by a file name; the OpenImageIO plugins decode in a
# limited child process, whose crash, hang or runaway allocation is status
# 65 naming the file; tiny files claiming huge images are refused before
# memory goes; FIFOs, process substitution and devices are read as
# streams; declared gamma colour spaces are read, whatever the value.
# Every run is under a memory limit (ulimit -v) and a time limit.
. "$(dirname "$0")/lib.sh"
command -v python3 >/dev/null || { echo "SKIP: python3 makes the crafted files"; exit 77; }
MEM_KB=${WORLDPROJ_HOSTILE_MEM_KB:-2000000}
if ldd "$B/tools/latlong2cube" 2>/dev/null | grep -q libasan; then
    MEM_KB=unlimited
fi
limited() { # COMMAND...: under the memory and time limits
    (ulimit -v "$MEM_KB"; exec timeout -k 5 30 "$@")
}

# refused FILE WHAT [KB]: 65, one line naming FILE, no output, quickly,
# and a peak resident size (of the tool or its decoder child) far below
# what the header asks for: 400 MB unless KB says otherwise.
refused() {
    local file=$1 what=$2 most=${3:-400000}
    rm -f o.exr
    TOOL=latlong2cube expect_status 65 "$what" sh -c "
        ulimit -v $MEM_KB
        exec timeout -k 5 30 /usr/bin/time -f %M -o .rss latlong2cube -q '$file' o.exr"
    check "$what: the message names the file" grep -qF "$file" .stderr
    check "$what: no output" test ! -e o.exr
    checks=$((checks + 1))
    local rss
    rss=$(tail -1 .rss 2>/dev/null)
    [ -n "$rss" ] && [ "$rss" -lt "$most" ] ||
        fail "$what: peak resident size ${rss:-?} KB ($most KB allowed)"
}

envgen --size 32 sky sky.exr
oiiotool sky.exr -d uint8 -o sky.tif >/dev/null 2>&1
oiiotool sky.exr -d uint8 -o sky.bmp >/dev/null 2>&1
oiiotool sky.exr -d uint8 -o sky.ppm >/dev/null 2>&1
oiiotool sky.exr -d uint8 -o sky.tga >/dev/null 2>&1
oiiotool sky.exr -d uint16 -o sky.dpx >/dev/null 2>&1
oiiotool sky.exr -d uint8 -o sky.jp2 >/dev/null 2>&1
oiiotool sky.exr --ch R -o sky.zfile >/dev/null 2>&1
oiiotool sky.exr -o sky.hdr >/dev/null 2>&1
oiiotool --pattern checker 64x32 3 --attrib jpeg:progressive 1 -o prog.jpg >/dev/null 2>&1
for f in sky.tif sky.bmp sky.ppm sky.dpx sky.jp2 sky.tga sky.zfile sky.hdr prog.jpg; do
    check "made $f" test -s "$f"
done
python3 "$S/tests/cli/untrusted.py" crafted prog.jpg sky.hdr sky.dpx

# 1. The allow-list: formats by their bytes. A pseudo-format chosen by a
# name, a format no environment map comes in, a truncated zfile: refused.
: > 'x.null?RES=40000x20000&CHANNELS=1'
refused 'x.null?RES=40000x20000&CHANNELS=1' "an empty file named as OIIO's null format"
refused sky.tga "TGA (no magic number: not on the allow-list)"
refused sky.zfile "zfile (not on the allow-list)"
head -c 200 sky.zfile > cut.zfile
refused cut.zfile "a truncated zfile"
refused crafted/broken_entry.ico "an ICO whose entry is a broken PNG"
check "the message says what is read" grep -q "EXR, PNG, JPEG" .stderr
for f in sky.tif sky.bmp sky.ppm sky.dpx sky.jp2 sky.hdr prog.jpg crafted/half.pfm crafted/gray.pgm; do
    check "allowed: $f" limited latlong2cube -q --from latlong "$f" o.exr
    check "allowed on stdin: $f" sh -c "latlong2cube -q --from latlong - o.exr < $f"
done
cp sky.exr named.tif
check "an EXR named .tif is read as EXR" limited latlong2cube -q named.tif o.exr

# 2. Containment: the plugins decode in a child (BMP here; TIFF is read
# directly now, io_tiff.c); its death is 65 naming the file (WORLDPROJ_TEST_DECODER makes the child crash, hang or allocate
# without end), never ours.
for how in fpe abort bus hang; do
    WORLDPROJ_TEST_DECODER=$how refused sky.bmp "decoder child: $how"
done
# The child's address space before the header is known: 1 GiB more.
WORLDPROJ_TEST_DECODER=alloc refused sky.bmp "decoder child: alloc" 1300000
# (AddressSanitizer's allocator aborts instead: a crash, 65 all the same.)
# Under AddressSanitizer its own handlers report the child's signals and
# allocation failures and exit (still 65 here), so the words differ.
asan=false
ldd "$B/tools/latlong2cube" 2>/dev/null | grep -q libasan && asan=true
$asan || check "running out says so" grep -q "out of memory\|crashed" .stderr
WORLDPROJ_TEST_DECODER=hang refused sky.bmp "decoder child: hang"
check "a hang says so" grep -q "time" .stderr
WORLDPROJ_TEST_DECODER=fpe refused sky.bmp "decoder child: fpe"
$asan || check "a crash says which signal" grep -q "SIGFPE\|floating" .stderr
check "built-in codecs need no child" env WORLDPROJ_TEST_DECODER=fpe latlong2cube -q sky.exr o.exr
# What the child runs under: only descriptors 0-3 (a descriptor the tool
# inherited, 7 here, is not passed on), a finite address space and CPU
# time, an alarm.
WORLDPROJ_TEST_DECODER=limits TOOL=latlong2cube expect_status 65 "decoder child: its limits" \
    bash -c 'exec 7<sky.exr; exec latlong2cube -q sky.bmp o.exr'
check "decoder child: descriptors 0-3 only" grep -q "fds 0 1 2 3;" .stderr
check "decoder child: a limited address space" grep -q "address space [0-9]* MiB" .stderr
check "decoder child: limited CPU time" grep -q "cpu [0-9]* s" .stderr
check "decoder child: an alarm" grep -q "alarm [1-9][0-9]* s" .stderr

# 3. Bounded before allocation: tiny files claiming gigabytes.
refused crafted/tiled_40000x20000.exr "a tiled EXR of 40000×20000 in $(wc -c <crafted/tiled_40000x20000.exr) bytes"
refused crafted/tiled_30000x30000.tif "a tiled TIFF of 30000×30000 in $(wc -c <crafted/tiled_30000x30000.tif) bytes"
# The same through the decoder child, real files of OpenImageIO's formats
# claiming 30000×30000 or so: refused before the pixels, from the header.
for f in crafted/huge_40000x20000.hdr crafted/huge_30000x30000.bmp \
    crafted/strip_30000x30000.tif crafted/huge_30000x30000.dpx; do
    refused $f "$(basename $f) in $(wc -c <$f) bytes"
    check "$(basename $f): refused for its size" grep -q "header claims\|exceeds" .stderr
done
refused crafted/text_2gib.png "a PNG text chunk claiming 2 GiB"
# (Under ulimit -v libpng's 2 GiB allocation fails fast; without one it
# took 2.1 GB and 18 s: the chunk must be refused before it is allocated.)
check "refused for its chunk" grep -q "chunk" .stderr
refused crafted/scans.jpg "a progressive JPEG of 3000 scans"
check "refused for its scans" grep -q "scans" .stderr

# 4. Inputs that are not regular files: streams, read once.
mkfifo fifo.exr
(cat sky.exr > fifo.exr &)
check "a FIFO is read" limited latlong2cube -q fifo.exr o.exr
(cat sky.bmp > fifo.exr &)
check "a FIFO of BMP (the decoder child) is read" limited latlong2cube -q fifo.exr o.exr
# fisheye2halfcube looks for EXIF orientation after the read: never in a
# FIFO again (its writer is gone; opening it would wait for ever).
envgen --size 64 --projection equidistant sky fish.exr
(cat fish.exr > fifo.exr &)
check "a FIFO into fisheye2halfcube" limited fisheye2halfcube -q fifo.exr o.exr
check "process substitution" limited bash -c 'latlong2cube -q <(cat sky.exr) o.exr'
check "process substitution of BMP (the decoder child)" limited bash -c 'latlong2cube -q <(cat sky.bmp) o.exr'
refused /dev/zero "/dev/zero as a path"
TOOL=latlong2cube expect_status 65 "/dev/zero as standard input" limited latlong2cube -q - o.exr </dev/zero

# 5. Declared gamma colour spaces read, whatever the value: v^gamma.
wpmean() { wpcheck stats "$1" | awk '/channel 0/ { for (i = 1; i < NF; i++) if ($i == "mean") print $(i + 1) }'; }
for g in 22 18; do
    check "PNG gAMA 1/$g without sRGB is read" limited latlong2cube -q --filter nearest --size 4 crafted/gamma$g.png g$g.exr
done
check "gamma 2.2 decodes as v^2.2" awk -v m="$(wpmean g22.exr)" 'BEGIN { e = (128 / 255) ^ 2.2; exit !(m > e - 0.002 && m < e + 0.002) }'
check "gamma 1.8 decodes as v^1.8" awk -v m="$(wpmean g18.exr)" 'BEGIN { e = (128 / 255) ^ 1.8; exit !(m > e - 0.002 && m < e + 0.002) }'
check "Radiance GAMMA=2.2 is read" limited latlong2cube -q crafted/gamma22.hdr o.exr
finish
