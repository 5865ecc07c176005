/* io_dds.c — DirectDraw Surface textures (cube maps with their mip levels,
 * or 2D images), written and read directly after Microsoft's DDS reference
 * ("DDS_HEADER", "DDS_HEADER_DXT10", "DDS_PIXELFORMAT" in the Direct3D
 * documentation).
 *
 * The file is the magic "DDS ", the 124-byte header (caps TEXTURE, and
 * COMPLEX | MIPMAP with mip levels, CUBEMAP with all six faces for a cube),
 * a pixel format of FourCC "DX10" and the DX10 header (DXGI format
 * R16G16B16A16_FLOAT, R32G32B32A32_FLOAT or R9G9B9E5_SHAREDEXP, a 2D
 * resource, TEXTURECUBE for a cube, one array element), then the texels
 * face by face, each face with all its levels from the largest. Direct3D's
 * faces are KTX's (+X −X +Y −Y +Z −Z of a left-handed world, first row at
 * the top), so the packing is io_ktx.c's. Legacy files holding
 * A16B16G16R16F or A32B32G32R32F (FourCC 113, 116) are read too.
 */
#include "io/io_private.h"

#include <stdlib.h>
#include <string.h>

enum {
    DDSD_CAPS = 0x1, DDSD_HEIGHT = 0x2, DDSD_WIDTH = 0x4, DDSD_PITCH = 0x8,
    DDSD_PIXELFORMAT = 0x1000, DDSD_MIPMAPCOUNT = 0x20000,
    DDPF_FOURCC = 0x4,
    DDSCAPS_COMPLEX = 0x8, DDSCAPS_TEXTURE = 0x1000, DDSCAPS_MIPMAP = 0x400000,
    DDSCAPS2_CUBEMAP_ALLFACES = 0x200 | 0xFC00,
    DXGI_R32G32B32A32_FLOAT = 2, DXGI_R16G16B16A16_FLOAT = 10, DXGI_R9G9B9E5_SHAREDEXP = 67,
    D3D10_RESOURCE_DIMENSION_TEXTURE2D = 3, DDS_RESOURCE_MISC_TEXTURECUBE = 0x4,
    HEADER = 4 + 124 + 20,
};

static const uint32_t dxgi[] = {DXGI_R16G16B16A16_FLOAT, DXGI_R32G32B32A32_FLOAT,
                                DXGI_R9G9B9E5_SHAREDEXP}; /* by wp__gpu_format */

/* Bytes of one face with all its levels. */
static size_t face_chain(const wp__gpu_texture *t)
{
    size_t n = 0;
    for (size_t l = 0; l < t->levels; l++)
        n += wp__gpu_face_bytes(t, l);
    return n;
}

wp_status wp__dds_write(const wp_image *const levels[], size_t n, const wp_write_options *opt,
                        int fd, const char *name, wp_error *err)
{
    wp__gpu_texture t;
    wp_status s = wp__gpu_plan(levels, n, opt, &t, name, err);
    if (s != WP_OK)
        return s;
    size_t chain = face_chain(&t), total = HEADER + chain * (size_t)t.faces;
    unsigned char *b = calloc(1, total);
    if (!b)
        return wp_error_set(err, WP_ERR_INTERNAL, "%s: out of memory", name);
    memcpy(b, "DDS ", 4);
    unsigned char *h = b + 4;
    wp__put32(h, 124);
    wp__put32(h + 4, DDSD_CAPS | DDSD_HEIGHT | DDSD_WIDTH | DDSD_PITCH | DDSD_PIXELFORMAT |
                         DDSD_MIPMAPCOUNT);
    wp__put32(h + 8, (uint32_t)t.height);
    wp__put32(h + 12, (uint32_t)t.width);
    wp__put32(h + 16, (uint32_t)((size_t)t.width * wp__gpu_texel_bytes(t.format)));
    wp__put32(h + 24, (uint32_t)n);
    wp__put32(h + 72, 32); /* the pixel format's size */
    wp__put32(h + 76, DDPF_FOURCC);
    memcpy(h + 80, "DX10", 4);
    wp__put32(h + 104, DDSCAPS_TEXTURE | (n > 1 || t.faces == 6 ? DDSCAPS_COMPLEX : 0) |
                           (n > 1 ? DDSCAPS_MIPMAP : 0));
    wp__put32(h + 108, t.faces == 6 ? DDSCAPS2_CUBEMAP_ALLFACES : 0);
    unsigned char *x = b + 128;
    wp__put32(x, dxgi[t.format]);
    wp__put32(x + 4, D3D10_RESOURCE_DIMENSION_TEXTURE2D);
    wp__put32(x + 8, t.faces == 6 ? DDS_RESOURCE_MISC_TEXTURECUBE : 0);
    wp__put32(x + 12, 1);
    unsigned char *p = b + HEADER;
    for (int f = 0; f < t.faces; f++)
        for (size_t l = 0; l < n; l++) {
            wp__gpu_pack(&t, levels[l], f, p);
            p += wp__gpu_face_bytes(&t, l);
        }
    s = wp__write_bytes(fd, b, total, name, err);
    free(b);
    return s;
}

/* The format of a DDS header (at least 128 bytes) this file reads, or -1;
 * *dx10 tells whether the DX10 header follows. */
static int dds_format(const unsigned char *d, size_t size, bool *dx10)
{
    *dx10 = false;
    if (size < 128 || memcmp(d, "DDS ", 4) || wp__get32(d + 4) != 124 ||
        !(wp__get32(d + 80) & DDPF_FOURCC))
        return -1;
    const unsigned char *cc = d + 84;
    if (!memcmp(cc, "DX10", 4)) {
        *dx10 = true;
        if (size < HEADER)
            return -1;
        uint32_t f = wp__get32(d + 128);
        for (int i = 0; i < 3; i++)
            if (f == dxgi[i])
                return i;
        return -1;
    }
    uint32_t legacy = wp__get32(cc);
    return legacy == 113 ? WP__GPU_RGBA16F : legacy == 116 ? WP__GPU_RGBA32F : -1;
}

bool wp__dds_is_ours(const unsigned char *data, size_t size)
{
    bool dx10;
    return dds_format(data, size, &dx10) >= 0;
}

wp_status wp__dds_read_level(wp_image **out, const unsigned char *d, size_t size, size_t level,
                             const wp_read_options *opt, const char *name, wp_error *err)
{
    *out = NULL;
    bool dx10;
    int f = dds_format(d, size, &dx10);
    if (f < 0)
        return wp_error_set(err, WP_ERR_DATA,
                            "%s: only float RGBA and RGB9E5 DDS textures are read here", name);
    wp__gpu_texture t;
    t.format = (wp__gpu_format)f;
    uint32_t w = wp__get32(d + 16), h = wp__get32(d + 12), mips = wp__get32(d + 28);
    bool cube = (wp__get32(d + 112) & DDSCAPS2_CUBEMAP_ALLFACES) == DDSCAPS2_CUBEMAP_ALLFACES ||
                (dx10 && (wp__get32(d + 136) & DDS_RESOURCE_MISC_TEXTURECUBE));
    if ((wp__get32(d + 112) & 0x200) && !cube)
        return wp_error_set(err, WP_ERR_DATA, "%s: a DDS cube without all six faces", name);
    if (dx10 && (wp__get32(d + 132) != D3D10_RESOURCE_DIMENSION_TEXTURE2D ||
                 wp__get32(d + 140) > 1))
        return wp_error_set(err, WP_ERR_DATA, "%s: only 2D DDS textures and single cubes are read",
                            name);
    if (mips == 0)
        mips = 1;
    if (w == 0 || h == 0 || w > (uint32_t)opt->max_side || h > (uint32_t)opt->max_side ||
        (cube && w != h) || mips > 32 || ((w > h ? w : h) >> (mips - 1)) == 0)
        return wp_error_set(err, WP_ERR_DATA, "%s: damaged DDS header", name);
    t.width = (int)w;
    t.height = (int)h;
    t.faces = cube ? 6 : 1;
    t.levels = mips;
    wp_status s = wp__io_check_header(t.width, t.height * t.faces, 1, 4, 0, 0, opt, name,
                                      err);
    if (s != WP_OK)
        return s;
    if (level >= t.levels)
        return wp_error_set(err, WP_ERR_DATA, "%s: no level %zu", name, level);
    size_t at = dx10 ? HEADER : 128, chain = face_chain(&t);
    if (chain * (size_t)t.faces > size - at)
        return wp_error_set(err, WP_ERR_DATA, "%s: truncated DDS file", name);
    for (size_t l = 0; l < level; l++)
        at += wp__gpu_face_bytes(&t, l);
    return wp__gpu_unpack(&t, level, d + at, chain, out, name, err);
}

wp_status wp__dds_read(wp_image **out, const unsigned char *data, size_t size,
                       const wp_read_options *opt, const char *name, wp_error *err)
{
    return wp__dds_read_level(out, data, size, 0, opt, name, err);
}
