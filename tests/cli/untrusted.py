#!/usr/bin/env python3
"""untrusted.py — makes the crafted inputs of tests/cli/untrusted.sh from
nothing but the standard library (and hostile.py's EXR and PNG pieces).

    untrusted.py DIR [PROGRESSIVE.jpg HDR [DPX]]

Tiny files whose headers ask for gigabytes (a tiled EXR, a tiled TIFF, a
PNG text chunk of 2 GiB), an ICO whose entry is a broken PNG, a PFM and
PGM made by hand, PNGs declaring gamma 2.2 and 1.8 without an sRGB chunk,
and, from the given files, a progressive JPEG with thousands of scans and a
Radiance file with a GAMMA= line; tiny Radiance, BMP, strip TIFF and
(from the given DPX) DPX files claiming 30000×30000 or so, for the
decoder child.
"""
import os
import struct
import sys
import zlib

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from hostile import attr, exr_header, png_chunk  # noqa: E402

HALF = 1


def tiled_exr(w, h):
    """A tiled EXR whose one tile covers w×h: one 8-byte offset, no data."""
    head = exr_header(w, h, [("B", HALF), ("G", HALF), ("R", HALF)])
    head = head[:4] + struct.pack("<i", 2 | 0x200) + head[8:-1]
    head += attr("tiles", "tiledesc", struct.pack("<IIB", w, h, 0)) + b"\0"
    return head + struct.pack("<Q", len(head) + 8) + struct.pack("<ii", 0, 0) + struct.pack("<ii", 0, 0) + struct.pack("<i", 16) + bytes(16)


def tiled_tiff(w, h):
    """A little-endian RGB TIFF of w×h in one deflated tile, 10 bytes of it."""
    tags = [(256, 4, 1, w), (257, 4, 1, h), (258, 3, 1, 8), (259, 3, 1, 8),
            (262, 3, 1, 2), (277, 3, 1, 3), (284, 3, 1, 1),
            (322, 4, 1, w), (323, 4, 1, h), (324, 4, 1, 0), (325, 4, 1, 10)]
    ifd_size = 2 + 12 * len(tags) + 4
    data_at = 8 + ifd_size
    out = b"II*\0" + struct.pack("<I", 8) + struct.pack("<H", len(tags))
    for tag, typ, count, value in tags:
        if tag == 324:
            value = data_at
        if typ == 3:
            out += struct.pack("<HHIHH", tag, typ, count, value, 0)
        else:
            out += struct.pack("<HHII", tag, typ, count, value)
    return out + struct.pack("<I", 0) + zlib.compress(b"\0" * 64)[:10]


def png_huge_text():
    """A 1×1 PNG whose tEXt chunk claims 2 GiB (the bytes end at once)."""
    ihdr = png_chunk(b"IHDR", struct.pack(">IIBBBBB", 1, 1, 8, 2, 0, 0, 0))
    return b"\x89PNG\r\n\x1a\n" + ihdr + struct.pack(">I", 0x7ffffff0) + b"tEXtkey\0"


def png_gamma(gamma, value=128, w=8, h=4):
    """An 8-bit RGB PNG of one value, gAMA 1/gamma and no sRGB chunk."""
    ihdr = png_chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0))
    gama = png_chunk(b"gAMA", struct.pack(">I", round(100000 / gamma)))
    raw = b"".join(b"\0" + bytes([value]) * (3 * w) for _ in range(h))
    return (b"\x89PNG\r\n\x1a\n" + ihdr + gama + png_chunk(b"IDAT", zlib.compress(raw))
            + png_chunk(b"IEND", b""))


def ico_broken_png():
    """An ICO whose one entry is a PNG with a zero-sized IHDR."""
    png = (b"\x89PNG\r\n\x1a\n" + png_chunk(b"IHDR", struct.pack(">IIBBBBB", 0, 0, 8, 6, 0, 0, 0))
           + png_chunk(b"IDAT", zlib.compress(b"")) + png_chunk(b"IEND", b""))
    entry = struct.pack("<BBBBHHII", 0, 0, 0, 0, 1, 32, len(png), 22)
    return struct.pack("<HHH", 0, 1, 1) + entry + png


def pfm(w, h, value):
    return b"PF\n%d %d\n-1.0\n" % (w, h) + struct.pack("<f", value) * (3 * w * h)


def pgm(w, h, value):
    return b"P5\n%d %d\n255\n" % (w, h) + bytes([value]) * (w * h)


def many_scans(jpeg, copies):
    """The progressive JPEG with its last scan repeated `copies` times."""
    last = jpeg.rindex(b"\xff\xda")
    end = jpeg.rindex(b"\xff\xd9")
    return jpeg[:end] + jpeg[last:end] * copies + jpeg[end:]


def hdr_gamma(hdr, gamma):
    """A Radiance file with a GAMMA= line in its header."""
    i = hdr.index(b"\n\n")
    return hdr[:i] + b"\nGAMMA=%g" % gamma + hdr[i:]


def huge_hdr(w, h):
    """A Radiance header claiming w×h, then 8 bytes of pixels."""
    return b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y %d +X %d\n" % (h, w) + bytes(8)


def huge_bmp(w, h):
    """A 24-bit BMP claiming w×h, then 16 bytes of pixels."""
    info = struct.pack("<IiiHHIIiiII", 40, w, h, 1, 24, 0, 0, 2835, 2835, 0, 0)
    return b"BM" + struct.pack("<IHHI", 14 + 40 + 16, 0, 0, 14 + 40) + info + bytes(16)


def huge_strip_tiff(w, h):
    """A little-endian 8-bit RGB TIFF claiming w×h in one strip of 16 bytes."""
    tags = [(256, 4, 1, w), (257, 4, 1, h), (258, 3, 1, 8), (259, 3, 1, 1),
            (262, 3, 1, 2), (273, 4, 1, 0), (277, 3, 1, 3), (278, 4, 1, h),
            (279, 4, 1, 16), (284, 3, 1, 1)]
    data_at = 8 + 2 + 12 * len(tags) + 4
    out = b"II*\0" + struct.pack("<I", 8) + struct.pack("<H", len(tags))
    for tag, typ, count, value in tags:
        if tag == 273:
            value = data_at
        if typ == 3:
            out += struct.pack("<HHIHH", tag, typ, count, value, 0)
        else:
            out += struct.pack("<HHII", tag, typ, count, value)
    return out + struct.pack("<I", 0) + bytes(16)


def huge_dpx(dpx, w, h):
    """A real DPX file (its pixels cut to 16 bytes) whose image header
    claims w×h: pixels per line and lines per element at 772 and 776, in
    the file's byte order ("SDPX" big-endian, "XPDS" little)."""
    order = ">" if dpx[:4] == b"SDPX" else "<"
    start = struct.unpack(order + "I", dpx[4:8])[0]
    out = bytearray(dpx[:start + 16])
    out[772:780] = struct.pack(order + "II", w, h)
    out[16:20] = struct.pack(order + "I", len(out))  # the file size field
    return bytes(out)


def main():
    d = sys.argv[1]
    os.makedirs(d, exist_ok=True)
    files = {
        "tiled_40000x20000.exr": tiled_exr(40000, 20000),
        "tiled_30000x30000.tif": tiled_tiff(30000, 30000),
        "text_2gib.png": png_huge_text(),
        "broken_entry.ico": ico_broken_png(),
        "gamma22.png": png_gamma(2.2),
        "gamma18.png": png_gamma(1.8),
        "half.pfm": pfm(8, 4, 0.5),
        "gray.pgm": pgm(8, 4, 128),
        "huge_40000x20000.hdr": huge_hdr(40000, 20000),
        "huge_30000x30000.bmp": huge_bmp(30000, 30000),
        "strip_30000x30000.tif": huge_strip_tiff(30000, 30000),
    }
    if len(sys.argv) > 4:
        files["huge_30000x30000.dpx"] = huge_dpx(open(sys.argv[4], "rb").read(), 30000, 30000)
    if len(sys.argv) > 3:
        files["scans.jpg"] = many_scans(open(sys.argv[2], "rb").read(), 3000)
        files["gamma22.hdr"] = hdr_gamma(open(sys.argv[3], "rb").read(), 2.2)
    for name, data in files.items():
        with open(os.path.join(d, name), "wb") as f:
            f.write(data)


if __name__ == "__main__":
    main()
