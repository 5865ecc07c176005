#!/usr/bin/env bash
# seeds.sh DIR — writes the seed corpora of the fuzz targets into
# DIR/read, DIR/meta, DIR/options, DIR/seq and DIR/write: small real
# files of every format the tools read (made by envgen and oiiotool), the
# hostile files of tests/cli/hostile.py, metadata lines, command lines,
# sequence patterns, paths and templates, and small images for each
# output extension. Needs the built tools on PATH.
set -eu
S=$(cd "$(dirname "$0")/../.." && pwd)
D=$(mkdir -p "$1" && cd "$1" && pwd)
mkdir -p "$D/read" "$D/meta" "$D/options"
cd "$D/read"
envgen --size 8 sky sky.exr
envgen --size 4 --projection cube --type half directions cube.exr
envgen --size 4 --projection cube --layout vcross directions vcross.exr
envgen --size 4 --projection cube --layout 6x1 --format png directions c6x1.png
envgen --size 8 --format hdr sky sky.hdr
envgen --size 8 --format pfm sky sky.pfm
envgen --size 8 --format ppm --type uint8 sky sky.ppm
envgen --size 8 --format pgm --type uint16 sky sky.pgm
envgen --size 8 --format jpg --type uint8 sky sky.jpg
envgen --size 8 --type uint16 --format tif sky sky.tif 2>/dev/null || true
oiiotool sky.exr --compression piz -o piz.exr >/dev/null 2>&1 || true
oiiotool sky.exr --tile 8 8 -o tiled.exr >/dev/null 2>&1 || true
oiiotool sky.exr --ch R -o gray.png >/dev/null 2>&1 || true
# TIFF kinds the direct reader takes (io_tiff.c): tiles, planes, half,
# float with the floating-point predictor, grey with alpha.
oiiotool sky.exr -d float --tile 16 16 --compression zip -o tiled.tif >/dev/null 2>&1 || true
oiiotool sky.exr -d uint16 --planarconfig separate --compression lzw -o planar.tif >/dev/null 2>&1 || true
oiiotool sky.exr -d half --compression none -o half.tif >/dev/null 2>&1 || true
oiiotool sky.exr -d float --compression zip --attrib tiff:Predictor 3 -o fpred.tif >/dev/null 2>&1 || true
oiiotool sky.exr --ch R,G --chnames Y,A -d uint8 -o ya.tif >/dev/null 2>&1 || true
python3 "$S/tests/cli/hostile.py" forged . 
# The other formats of the allow-list, and the crafted untrusted inputs.
oiiotool sky.exr -d uint8 -o sky.ppm >/dev/null 2>&1 || true
oiiotool sky.exr -d uint8 -o sky.bmp >/dev/null 2>&1 || true
oiiotool sky.exr -d uint8 -o sky.webp >/dev/null 2>&1 || true
python3 "$S/tests/cli/untrusted.py" untrusted && mv untrusted/* . && rmdir untrusted
python3 "$S/tests/cli/hostile.py" pixels .
# Files above 64 KB teach the fuzzer little and slow it down.
find . -size +64k -delete
cd "$D/meta"
printf 'envmap=cube\n' > cube
printf 'envmap=latlong\n' > latlong
printf 'worldproj:projection=equalarea\n' > equalarea
printf 'worldproj:projection=cube\nworldproj:layout=3x2\n' > layout
printf 'worldproj:projection=cube\nworldproj:layout=custom\nworldproj:face-order=rludfb\nworldproj:face-rotation=0,1,2,3,0,1\n' > custom
printf 'worldproj:projection=halfcube\n' > halfcube
printf 'worldproj:projection=angular\n' > angular
printf 'worldproj:projection=equisolid\nworldproj:fov=200\nworldproj:circle=8,8,7.5\n' > fisheye
# XMP packets: a cropped GPano panorama (as attributes and as elements),
# worldproj's namespace, and a Radiance header.
printf '<x:xmpmeta xmlns:x="adobe:ns:meta/"><rdf:RDF xmlns:rdf="http://www.w3.org/1999/02/22-rdf-syntax-ns#"><rdf:Description xmlns:GPano="http://ns.google.com/photos/1.0/panorama/" GPano:ProjectionType="equirectangular" GPano:FullPanoWidthPixels="16" GPano:FullPanoHeightPixels="8" GPano:CroppedAreaImageWidthPixels="3" GPano:CroppedAreaImageHeightPixels="2" GPano:CroppedAreaLeftPixels="14" GPano:CroppedAreaTopPixels="3"/></rdf:RDF></x:xmpmeta>' > gpano_attr
printf '<rdf:Description xmlns:G="http://ns.google.com/photos/1.0/panorama/"><G:ProjectionType>equirectangular</G:ProjectionType><G:FullPanoWidthPixels>14</G:FullPanoWidthPixels><G:FullPanoHeightPixels>7</G:FullPanoHeightPixels><G:CroppedAreaImageWidthPixels>7</G:CroppedAreaImageWidthPixels><G:CroppedAreaImageHeightPixels>3</G:CroppedAreaImageHeightPixels><G:CroppedAreaLeftPixels>10</G:CroppedAreaLeftPixels><G:CroppedAreaTopPixels>4</G:CroppedAreaTopPixels></rdf:Description>' > gpano_elem
printf '<rdf:Description xmlns:worldproj="urn:worldproj:xmp:1.0/" worldproj:projection="cube" worldproj:layout="custom" worldproj:face-order="rludfb" worldproj:face-rotation="0,1,2,3,0,1" worldproj:envmap="cube" worldproj:fov="&#x31;80&amp;"/>' > wp_xmp
cp "$D/read/sky.tif" "$D/read/sky.jpg" . 2>/dev/null || true
printf '#?RADIANCE\nFORMAT=32-bit_rle_rgbe\nworldproj:projection=equisolid\nworldproj:fov=190\n\n-Y 8 +X 8\n' > hdr_lines
cd "$D/options"
printf -- '--size\n64\n--filter\nbilinear\n' > size
printf -- '--size=128x64\n-j\n2\nIN\nOUT\n' > sizewh
printf -- '--layout\n6x1\n--face-order\nlrudbf\n--face-rotation\n0,1,2,3,0,1\n' > custom
printf -- '--layout\n3x2\n--face-order\nfbudlr\n' > grid
printf -- '--rotate\n90,-10.5,3\n--type\nhalf\n' > rotate
printf -- '-r10,20,30\n-tuint8\n--max-pixels\n1000\n--strict\n' > short
printf -- '--colorspace-in\nsRGB\n--supersample\n8\n-q\n--\n-x\n' > misc
# tools/seq.c: the first byte picks the reader (fuzz_seq.c).
mkdir -p "$D/seq"
cd "$D/seq"
printf '\x00sky.####.exr' > name-hash
printf '\x00sky.%%04d.%%s.exr' > name-printf
printf '\x00%%%%d.%%0300d.exr' > name-wide
printf '\x00a.######################################################################.exr' > name-long
printf '\x01# camera\n0 0 0 0\n10 90 10 5\n20.5 180 0 0\n' > path
printf '\x012147483647 0 0 0\n2147483648 1 0 0\n' > path-big
printf '\x010.2 0 0 0\n0.8 1 0 0\n' > path-frac
printf '\x02half/{name}.{n}.exr' > batch
printf '\x02{name}{name}{n}{n' > batch-odd
printf '\x030-99' > frames
printf '\x0399999999999999999999-1' > frames-big
# fuzz_write.c: extension, width, height, channels, type, alpha, samples;
# one seed per extension (index 0 to 27), 2×2 and 3 channels.
mkdir -p "$D/write"
cd "$D/write"
for i in $(seq 0 27); do
    printf "\\x$(printf %02x $i)\\x01\\x01\\x02\\x00\\x00\\x00\\x00\\x00\\x3f\\x00\\x00\\x80\\x3f" > "ext$i"
done
printf '\x07\x05\x03\x01\x03\x00\x00\x00\xc0\x7f' > dpx-2ch-half-nan
