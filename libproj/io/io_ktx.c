/* io_ktx.c — KTX 2.0 and KTX 1.1 textures (cube maps with their mip
 * levels, or 2D images such as a BRDF table), written and read directly,
 * after the Khronos KTX File Format Specification (2.0, and 1.1 for older
 * loaders) and the Khronos Data Format Specification (1.3); also the texel
 * packing that io_dds.c shares.
 *
 * A cube is given as N × 6N strips, one a level, holding the faces in the
 * order and orientation KTX and Vulkan define: +X −X +Y −Y +Z −Z of their
 * left-handed world (+Y up, +Z forward, +X on the right: our −X), each face
 * with its first row at t = 0 ("rd", the only orientation KTX allows for
 * cubes). That is the cube layout 1x6 of libproj/proj/layout.c, which the
 * metadata of each strip must name; any other cube layout is refused
 * rather than written with its faces in the wrong places. Images without
 * cube metadata are written as 2D textures.
 *
 * Texels are RGBA half or float (VK_FORMAT_R16G16B16A16_SFLOAT,
 * R32G32B32A32_SFLOAT; GL_RGBA16F, GL_RGBA32F), or RGB with a shared
 * exponent (E5B9G9R9_UFLOAT_PACK32, GL_RGB9_E5) where an engine wants HDR in
 * 32 bits; one colour channel is spread to R, G and B, a missing alpha is
 * 1. The whole file is encoded into memory and then written.
 *
 * KTX 2.0: header, level index, data format descriptor, key/value data
 * (KTXorientation "rd", KTXwriter, the image's "worldproj:*" tags and
 * its envmap as "worldproj:envmap", read back), then the levels from the smallest to
 * the largest, each at an offset aligned to lcm(texel size, 4); faces of a
 * level follow each other, rows tightly packed. KTX 1.1: header, key/value
 * data (KTXorientation "S=r,T=d"), then from the largest level each level's
 * imageSize (one face's bytes for a cube) and its faces.
 */
#include "io/io_private.h"

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* ---- texels ----------------------------------------------------------- */

static uint16_t half_bits(float f)
{
    uint32_t x;
    memcpy(&x, &f, 4);
    uint32_t sign = (x >> 16) & 0x8000u, e = (x >> 23) & 0xffu, m = x & 0x7fffffu;
    if (e == 0xff) /* clamped before: only for completeness */
        return (uint16_t)(sign | 0x7c00u | (m ? 0x200u : 0));
    int he = (int)e - 127 + 15;
    if (he >= 31)
        return (uint16_t)(sign | 0x7bffu);
    if (he <= 0) { /* subnormal half: round the shifted mantissa to even */
        if (he < -10)
            return (uint16_t)sign;
        m |= 0x800000u;
        int shift = 14 - he;
        uint32_t r = m >> shift, rest = m & ((1u << shift) - 1), halfway = 1u << (shift - 1);
        if (rest > halfway || (rest == halfway && (r & 1)))
            r++;
        return (uint16_t)(sign | r);
    }
    uint32_t r = ((uint32_t)he << 10) | (m >> 13), rest = m & 0x1fffu;
    if (rest > 0x1000u || (rest == 0x1000u && (r & 1)))
        r++; /* a carry into the exponent is the right result */
    return (uint16_t)(sign | (r > 0x7bffu ? 0x7bffu : r));
}

static float half_value(uint16_t h)
{
    int e = (h >> 10) & 0x1f, m = h & 0x3ff;
    float v = e == 0 ? ldexpf((float)m, -24)
              : e == 31 ? (m ? NAN : INFINITY)
                        : ldexpf((float)(m | 0x400), e - 25);
    return (h & 0x8000) ? -v : v;
}

/* The EXT_texture_shared_exponent encoding: 9-bit mantissas sharing a
 * 5-bit exponent (bias 15), rounded to nearest. */
static uint32_t rgb9e5_bits(const float rgb[3])
{
    const float max_value = 65408.0f; /* (511 / 512) · 2^16 */
    float c[3];
    for (int i = 0; i < 3; i++)
        c[i] = rgb[i] > 0 ? (rgb[i] < max_value ? rgb[i] : max_value) : 0; /* NaN too */
    float mx = fmaxf(c[0], fmaxf(c[1], c[2]));
    if (mx <= 0)
        return 0;
    int e2;
    (void)frexpf(mx, &e2); /* mx = m · 2^e2, m in [0.5, 1): floor(log2 mx) = e2 − 1 */
    int exp = (e2 - 1 < -16 ? -16 : e2 - 1) + 1 + 15;
    if (floorf(ldexpf(mx, 9 + 15 - exp) + 0.5f) == 512.0f)
        exp++;
    uint32_t bits = (uint32_t)exp << 27;
    for (int i = 0; i < 3; i++)
        bits |= (uint32_t)floorf(ldexpf(c[i], 9 + 15 - exp) + 0.5f) << (9 * i);
    return bits;
}

static void rgb9e5_value(uint32_t bits, float rgb[3])
{
    int exp = (int)(bits >> 27);
    for (int i = 0; i < 3; i++)
        rgb[i] = ldexpf((float)((bits >> (9 * i)) & 0x1ff), exp - 15 - 9);
}

size_t wp__gpu_texel_bytes(wp__gpu_format f)
{
    return f == WP__GPU_RGBA32F ? 16 : f == WP__GPU_RGBA16F ? 8 : 4;
}

wp_status wp__gpu_plan(const wp_image *const levels[], size_t n, const wp_write_options *opt,
                       wp__gpu_texture *t, const char *name, wp_error *err)
{
    const char *c = opt->compression;
    if (c && strcmp(c, "none") && strcmp(c, "rgb9e5"))
        return wp_error_set(err, WP_ERR_USAGE,
                            "%s: compression '%s': KTX and DDS textures take none "
                            "(RGBA half or float) or rgb9e5",
                            name, c);
    wp_pixeltype type = opt->type ? opt->type : levels[0]->type;
    t->format = c && !strcmp(c, "rgb9e5") ? WP__GPU_RGB9E5
                : type == WP_TYPE_FLOAT   ? WP__GPU_RGBA32F
                                          : WP__GPU_RGBA16F;
    const char *proj = wp_meta_get(&levels[0]->meta, "worldproj:projection");
    const char *layout = wp_meta_get(&levels[0]->meta, "worldproj:layout");
    const char *envmap = wp_meta_get(&levels[0]->meta, "envmap");
    bool cube = (proj && !strcmp(proj, "cube")) || (envmap && !strcmp(envmap, "cube"));
    if (cube && !(layout && !strcmp(layout, "1x6") && !(envmap && !strcmp(envmap, "cube"))))
        return wp_error_set(err, WP_ERR_USAGE,
                            "%s: a KTX or DDS cube holds its faces in KTX order and "
                            "orientation, the 1x6 layout; this cube is in layout %s",
                            name, envmap && !strcmp(envmap, "cube") ? "exr" : layout ? layout : "(unknown)");
    t->faces = cube ? 6 : 1;
    t->width = levels[0]->width;
    t->height = levels[0]->height / t->faces;
    t->levels = n;
    if (t->height * t->faces != levels[0]->height || (cube && t->height != t->width))
        return wp_error_set(err, WP_ERR_USAGE, "%s: a 1x6 cube is N x 6N, not %d x %d", name,
                            levels[0]->width, levels[0]->height);
    for (size_t l = 1; l < n; l++) {
        int w = t->width >> l ? t->width >> l : 1, h = t->height >> l ? t->height >> l : 1;
        if (levels[l]->width != w || levels[l]->height != h * t->faces)
            return wp_error_set(err, WP_ERR_USAGE,
                                "%s: level %zu is %d x %d, not %d x %d", name, l,
                                levels[l]->width, levels[l]->height, w, h * t->faces);
    }
    return WP_OK;
}

void wp__gpu_level_size(const wp__gpu_texture *t, size_t level, int *w, int *h)
{
    *w = t->width >> level ? t->width >> level : 1;
    *h = t->height >> level ? t->height >> level : 1;
}

size_t wp__gpu_face_bytes(const wp__gpu_texture *t, size_t level)
{
    int w, h;
    wp__gpu_level_size(t, level, &w, &h);
    return (size_t)w * (size_t)h * wp__gpu_texel_bytes(t->format);
}

void wp__gpu_pack(const wp__gpu_texture *t, const wp_image *img, int face, unsigned char *dst)
{
    const int w = img->width, h = img->height / t->faces;
    const int C = img->channels, a = img->alpha >= 0 && img->alpha < C ? img->alpha : -1;
    int col[3], ncol = 0;
    for (int c = 0; c < C && ncol < 3; c++)
        if (c != a)
            col[ncol++] = c;
    const size_t tb = wp__gpu_texel_bytes(t->format);
    for (int y = 0; y < h; y++)
        for (int x = 0; x < w; x++, dst += tb) {
            const float *p = wp_image_pixel(img, x, face * h + y);
            float v[4] = {0, 0, 0, a >= 0 ? p[a] : 1.0f};
            for (int i = 0; i < 3; i++)
                v[i] = ncol == 1 ? p[col[0]] : i < ncol ? p[col[i]] : 0.0f;
            if (t->format == WP__GPU_RGB9E5) {
                wp__put32(dst, rgb9e5_bits(v));
                continue;
            }
            float lim = t->format == WP__GPU_RGBA16F ? 65504.0f : 3.4028235e38f;
            wp__clamp_finite(v, v, 4, lim);
            for (int i = 0; i < 4; i++) {
                if (t->format == WP__GPU_RGBA16F)
                    wp__put16(dst + 2 * i, half_bits(v[i]));
                else {
                    uint32_t b;
                    memcpy(&b, &v[i], 4);
                    wp__put32(dst + 4 * i, b);
                }
            }
        }
}

wp_status wp__gpu_unpack(const wp__gpu_texture *t, size_t level, const unsigned char *src,
                         size_t face_stride, wp_image **out, const char *name, wp_error *err)
{
    int w, h;
    wp__gpu_level_size(t, level, &w, &h);
    const int C = t->format == WP__GPU_RGB9E5 ? 3 : 4;
    wp_status s = wp_image_create(out, w, h * t->faces, C, err);
    if (s != WP_OK)
        return wp_error_prefix(err, name);
    wp_image *img = *out;
    img->type = t->format == WP__GPU_RGBA32F ? WP_TYPE_FLOAT : WP_TYPE_HALF;
    const size_t tb = wp__gpu_texel_bytes(t->format);
    for (int f = 0; f < t->faces; f++) {
        const unsigned char *p = src + (size_t)f * face_stride;
        for (int y = 0; y < h; y++)
            for (int x = 0; x < w; x++, p += tb) {
                float *o = wp_image_pixel(img, x, f * h + y);
                if (t->format == WP__GPU_RGB9E5)
                    rgb9e5_value(wp__get32(p), o);
                else
                    for (int i = 0; i < 4; i++) {
                        if (t->format == WP__GPU_RGBA16F)
                            o[i] = half_value((uint16_t)(p[2 * i] | p[2 * i + 1] << 8));
                        else {
                            uint32_t b = wp__get32(p + 4 * i);
                            memcpy(&o[i], &b, 4);
                        }
                    }
            }
    }
    /* RGB written with alpha 1 reads back as RGB. */
    bool opaque = C == 4;
    for (int y = 0; opaque && y < img->height; y++)
        for (int x = 0; opaque && x < w; x++)
            opaque = wp_image_pixel(img, x, y)[3] == 1.0f;
    if (opaque) {
        wp_image *rgb = NULL;
        if ((s = wp_image_create(&rgb, w, img->height, 3, err)) != WP_OK) {
            wp_image_destroy(img);
            *out = NULL;
            return wp_error_prefix(err, name);
        }
        for (int y = 0; y < img->height; y++)
            for (int x = 0; x < w; x++)
                memcpy(wp_image_pixel(rgb, x, y), wp_image_pixel(img, x, y), 3 * sizeof(float));
        rgb->type = img->type;
        wp_image_destroy(img);
        *out = img = rgb;
    }
    if (t->faces == 6 &&
        ((s = wp_meta_set(&img->meta, "worldproj:projection", "cube", err)) != WP_OK ||
         (s = wp_meta_set(&img->meta, "worldproj:layout", "1x6", err)) != WP_OK)) {
        wp_image_destroy(img);
        *out = NULL;
        return wp_error_prefix(err, name);
    }
    return WP_OK;
}

/* ---- KTX 2.0 ---------------------------------------------------------- */

static const unsigned char ktx2_id[12] = {0xAB, 'K', 'T', 'X', ' ', '2', '0', 0xBB,
                                          '\r', '\n', 0x1A, '\n'};
static const unsigned char ktx1_id[12] = {0xAB, 'K', 'T', 'X', ' ', '1', '1', 0xBB,
                                          '\r', '\n', 0x1A, '\n'};

enum { VK_RGBA16F = 97, VK_RGBA32F = 109, VK_E5B9G9R9 = 123 };

static uint32_t vk_format(wp__gpu_format f)
{
    return f == WP__GPU_RGBA16F ? VK_RGBA16F : f == WP__GPU_RGBA32F ? VK_RGBA32F : VK_E5B9G9R9;
}

/* The basic data format descriptor block (KDFS 1.3 §5): colour model
 * RGBSDA, BT.709 primaries, linear transfer, straight alpha, one sample
 * per channel (RGBA float: FLOAT | SIGNED, bounds −1.0f and 1.0f) or, for
 * the shared exponent, a mantissa and an exponent sample per channel
 * (mantissa bounds 0 and 8448, exponent EXPONENT-qualified, bias 15 up
 * to 31). Returns its size, dfdTotalSize included; dst NULL only measures. */
static size_t ktx2_dfd(wp__gpu_format f, unsigned char *dst)
{
    const int ns = f == WP__GPU_RGB9E5 ? 6 : 4;
    const size_t total = 4 + 24 + 16 * (size_t)ns;
    if (!dst)
        return total;
    memset(dst, 0, total);
    wp__put32(dst, (uint32_t)total);
    unsigned char *b = dst + 4;
    wp__put32(b, 0);                          /* vendor Khronos, basic descriptor */
    wp__put16(b + 4, 2);                      /* version 1.3 */
    wp__put16(b + 6, (uint32_t)(24 + 16 * ns)); /* descriptorBlockSize */
    b[8] = 1;                             /* KHR_DF_MODEL_RGBSDA */
    b[9] = 1;                             /* KHR_DF_PRIMARIES_BT709 */
    b[10] = 1;                            /* KHR_DF_TRANSFER_LINEAR */
    b[11] = 0;                            /* straight alpha */
    b[16] = (unsigned char)wp__gpu_texel_bytes(f); /* bytesPlane0 */
    for (int i = 0; i < ns; i++) {
        unsigned char *s = b + 24 + 16 * i;
        if (f == WP__GPU_RGB9E5) {
            int ch = i / 2;
            bool e = i % 2;
            wp__put16(s, e ? 27 : (uint32_t)(9 * ch));
            s[2] = e ? 4 : 8;
            s[3] = (unsigned char)(ch | (e ? 0x20 : 0)); /* KHR_DF_SAMPLE_DATATYPE_EXPONENT */
            wp__put32(s + 8, e ? 15 : 0);
            wp__put32(s + 12, e ? 31 : 8448);
        } else {
            int bits = f == WP__GPU_RGBA16F ? 16 : 32;
            wp__put16(s, (uint32_t)(bits * i));
            s[2] = (unsigned char)(bits - 1);
            s[3] = (unsigned char)((i == 3 ? 15 : i) | 0xC0); /* FLOAT | SIGNED */
            wp__put32(s + 8, 0xBF800000u);  /* -1.0f */
            wp__put32(s + 12, 0x3F800000u); /* 1.0f */
        }
    }
    return total;
}

/* One key/value entry: its length, key NUL value NUL, padding to 4. */
static size_t kv_entry(unsigned char *dst, const char *key, const char *value)
{
    size_t kl = strlen(key) + 1, vl = strlen(value) + 1, n = kl + vl;
    size_t padded = 4 + ((n + 3) & ~(size_t)3);
    if (dst) {
        memset(dst, 0, padded);
        wp__put32(dst, (uint32_t)n);
        memcpy(dst + 4, key, kl);
        memcpy(dst + 4 + kl, value, vl);
    }
    return padded;
}

static int by_key(const void *a, const void *b)
{
    return strcmp((*(const wp_attr *const *)a)->name, (*(const wp_attr *const *)b)->name);
}

/* Key/value data, sorted by key as KTX 2.0 requires: the orientation, the
 * writer, and the image's tags ("worldproj:*", its envmap as
 * "worldproj:envmap"), which the reader gives back. */
static size_t kv_data(unsigned char *dst, const char *orientation, const wp_meta *meta)
{
    size_t n = kv_entry(dst, "KTXorientation", orientation);
    n += kv_entry(dst ? dst + n : NULL, "KTXwriter", "worldproj");
    wp_attr env = {"worldproj:envmap", ""};
    const wp_attr *tags[WP_META_MAX + 1];
    int k = 0;
    for (int i = 0; i < meta->count; i++)
        if (strncmp(meta->attr[i].name, "worldproj:", 10) == 0 &&
            strcmp(meta->attr[i].name, "worldproj:envmap") != 0)
            tags[k++] = &meta->attr[i];
    const char *e = wp_meta_get(meta, "envmap");
    if (e) {
        snprintf(env.value, sizeof env.value, "%s", e);
        tags[k++] = &env;
    }
    qsort(tags, (size_t)k, sizeof tags[0], by_key);
    for (int i = 0; i < k; i++)
        n += kv_entry(dst ? dst + n : NULL, tags[i]->name, tags[i]->value);
    return n;
}

/* The tags in key/value data (kv_data's) into meta; other keys, and
 * entries that are not a key and a value, are skipped. */
static wp_status kv_read(const unsigned char *d, size_t n, wp_meta *meta, wp_error *err)
{
    (void)err;
    for (size_t at = 0; n - at >= 4;) {
        size_t len = wp__get32(d + at);
        at += 4;
        if (len > n - at)
            break;
        const char *k = (const char *)d + at;
        const char *nul = memchr(k, '\0', len);
        size_t kl = nul ? (size_t)(nul - k) : len;
        char key[WP_META_NAME_SIZE], value[WP_META_VALUE_SIZE];
        size_t vl = nul ? len - kl - 1 : 0;
        if (vl && k[kl + vl] == '\0')
            vl--; /* the value's own NUL */
        if (nul && kl > 10 && kl < sizeof key && vl < sizeof value &&
            strncmp(k, "worldproj:", 10) == 0 && !memchr(k + kl + 1, '\0', vl)) {
            memcpy(key, k, kl);
            key[kl] = '\0';
            memcpy(value, k + kl + 1, vl);
            value[vl] = '\0';
            wp_error ignored; /* one that does not fit is skipped */
            if (strcmp(key, "worldproj:envmap") != 0)
                (void)wp_meta_set(meta, key, value, &ignored);
            else if (!strcmp(value, "latlong") || !strcmp(value, "cube"))
                (void)wp_meta_set(meta, "envmap", value, &ignored);
        }
        at += (len + 3) & ~(size_t)3;
        if (at > n)
            break;
    }
    return WP_OK;
}

static size_t align_up(size_t x, size_t a)
{
    return (x + a - 1) / a * a;
}

static wp_status encode(const wp_image *const levels[], size_t n, const wp_write_options *opt,
                        bool v2, wp__bytes *out, const char *name, wp_error *err)
{
    wp__gpu_texture t;
    wp_status s = wp__gpu_plan(levels, n, opt, &t, name, err);
    if (s != WP_OK)
        return s;
    const size_t tb = wp__gpu_texel_bytes(t.format);
    size_t total, data_at, kvd_at, kvd_len = kv_data(NULL, v2 ? "rd" : "S=r,T=d", &levels[0]->meta);
    size_t dfd_at = 0, dfd_len = 0;
    if (v2) {
        dfd_at = 80 + 24 * n;
        dfd_len = ktx2_dfd(t.format, NULL);
        kvd_at = dfd_at + dfd_len;
        total = kvd_at + kvd_len;
        for (size_t l = n; l-- > 0;)
            total = align_up(total, tb % 4 ? 4 * tb : tb) + t.faces * wp__gpu_face_bytes(&t, l);
    } else {
        kvd_at = 64;
        total = kvd_at + kvd_len;
        for (size_t l = 0; l < n; l++) /* faces and levels stay 4-aligned: 4 | tb */
            total += 4 + t.faces * wp__gpu_face_bytes(&t, l);
    }
    if (wp__bytes_reserve(out, total) != 0)
        return wp_error_set(err, WP_ERR_INTERNAL, "%s: out of memory", name);
    unsigned char *b = out->data;
    memset(b, 0, total);
    out->size = total;
    if (v2) {
        memcpy(b, ktx2_id, 12);
        wp__put32(b + 12, vk_format(t.format));
        wp__put32(b + 16, t.format == WP__GPU_RGBA16F ? 2 : 4); /* typeSize */
        wp__put32(b + 20, (uint32_t)t.width);
        wp__put32(b + 24, t.faces == 6 ? (uint32_t)t.width : (uint32_t)t.height);
        wp__put32(b + 36, (uint32_t)t.faces);
        wp__put32(b + 40, (uint32_t)n);
        wp__put32(b + 48, (uint32_t)dfd_at);
        wp__put32(b + 52, (uint32_t)dfd_len);
        wp__put32(b + 56, (uint32_t)kvd_at);
        wp__put32(b + 60, (uint32_t)kvd_len);
        ktx2_dfd(t.format, b + dfd_at);
        kv_data(b + kvd_at, "rd", &levels[0]->meta);
        data_at = kvd_at + kvd_len;
        for (size_t l = n; l-- > 0;) {
            data_at = align_up(data_at, tb % 4 ? 4 * tb : tb);
            size_t fb = wp__gpu_face_bytes(&t, l);
            wp__put64(b + 80 + 24 * l, data_at);
            wp__put64(b + 80 + 24 * l + 8, t.faces * fb);
            wp__put64(b + 80 + 24 * l + 16, t.faces * fb);
            for (int f = 0; f < t.faces; f++)
                wp__gpu_pack(&t, levels[l], f, b + data_at + f * fb);
            data_at += t.faces * fb;
        }
    } else {
        static const uint32_t gl_type[] = {0x140B, 0x1406, 0x8C3E}; /* HALF_FLOAT, FLOAT, UNSIGNED_INT_5_9_9_9_REV */
        static const uint32_t gl_internal[] = {0x881A, 0x8814, 0x8C3D}; /* RGBA16F, RGBA32F, RGB9_E5 */
        memcpy(b, ktx1_id, 12);
        wp__put32(b + 12, 0x04030201u);
        wp__put32(b + 16, gl_type[t.format]);
        wp__put32(b + 20, t.format == WP__GPU_RGBA16F ? 2 : 4); /* glTypeSize */
        wp__put32(b + 24, t.format == WP__GPU_RGB9E5 ? 0x1907 : 0x1908); /* glFormat RGB, RGBA */
        wp__put32(b + 28, gl_internal[t.format]);
        wp__put32(b + 32, t.format == WP__GPU_RGB9E5 ? 0x1907 : 0x1908); /* glBaseInternalFormat */
        wp__put32(b + 36, (uint32_t)t.width);
        wp__put32(b + 40, (uint32_t)t.height);
        wp__put32(b + 52, (uint32_t)t.faces);
        wp__put32(b + 56, (uint32_t)n);
        wp__put32(b + 60, (uint32_t)kvd_len);
        kv_data(b + kvd_at, "S=r,T=d", &levels[0]->meta);
        data_at = kvd_at + kvd_len;
        for (size_t l = 0; l < n; l++) {
            size_t fb = wp__gpu_face_bytes(&t, l);
            /* imageSize: one face of a non-array cube, else the level */
            wp__put32(b + data_at, (uint32_t)(t.faces == 6 ? fb : fb * (size_t)t.faces));
            data_at += 4;
            for (int f = 0; f < t.faces; f++, data_at += fb)
                wp__gpu_pack(&t, levels[l], f, b + data_at);
        }
    }
    return WP_OK;
}

static wp_status write_encoded(const wp_image *const levels[], size_t n,
                               const wp_write_options *opt, bool v2, int fd, const char *name,
                               wp_error *err)
{
    wp__bytes buf = {NULL, 0, 0};
    wp_status s = encode(levels, n, opt, v2, &buf, name, err);
    if (s == WP_OK)
        s = wp__write_bytes(fd, buf.data, buf.size, name, err);
    free(buf.data);
    return s;
}

wp_status wp__ktx2_write(const wp_image *const levels[], size_t n, const wp_write_options *opt,
                         int fd, const char *name, wp_error *err)
{
    return write_encoded(levels, n, opt, true, fd, name, err);
}

wp_status wp__ktx1_write(const wp_image *const levels[], size_t n, const wp_write_options *opt,
                         int fd, const char *name, wp_error *err)
{
    return write_encoded(levels, n, opt, false, fd, name, err);
}

/* ---- reading ---------------------------------------------------------- */

static wp_status bad(wp_error *err, const char *name, const char *what)
{
    return wp_error_set(err, WP_ERR_DATA, "%s: damaged or unsupported KTX file: %s", name, what);
}

/* The geometry of a KTX file's texture, checked against the file's size
 * and the read limits. */
static wp_status check_texture(wp__gpu_texture *t, uint32_t w, uint32_t h, uint32_t depth,
                               uint32_t layers, uint32_t faces, uint32_t levels,
                               const wp_read_options *opt, const char *name, wp_error *err)
{
    if (depth > 1 || layers > 1)
        return bad(err, name, "3D and array textures are not read");
    if (faces != 1 && faces != 6)
        return bad(err, name, "a face count other than 1 or 6");
    if (w == 0 || w > (uint32_t)opt->max_side || h > (uint32_t)opt->max_side ||
        (faces == 6 && h != w))
        return bad(err, name, "impossible size");
    if (levels == 0)
        levels = 1;
    if (levels > 32 || ((w > h ? w : h) >> (levels - 1)) == 0)
        return bad(err, name, "more mip levels than the size allows");
    t->width = (int)w;
    t->height = h ? (int)h : 1;
    t->faces = (int)faces;
    t->levels = levels;
    return wp__io_check_header(t->width, t->height * t->faces, 1, 4, 0, 0, opt, name, err);
}

/* The tags of a file read (kv_read), or the image freed and the error. */
static wp_status tags(wp_image **out, const unsigned char *kv, size_t n, const char *name,
                      wp_error *err)
{
    wp_status s = kv_read(kv, n, &(*out)->meta, err);
    if (s != WP_OK) {
        wp_image_destroy(*out);
        *out = NULL;
        wp_error_prefix(err, name);
    }
    return s;
}

wp_status wp__ktx_read_level(wp_image **out, const unsigned char *data, size_t size,
                             size_t level, const wp_read_options *opt, const char *name,
                             wp_error *err)
{
    *out = NULL;
    wp__gpu_texture t;
    wp_status s;
    if (size >= 80 && !memcmp(data, ktx2_id, 12)) {
        uint32_t vk = wp__get32(data + 12);
        t.format = vk == VK_RGBA16F ? WP__GPU_RGBA16F
                   : vk == VK_RGBA32F ? WP__GPU_RGBA32F
                   : vk == VK_E5B9G9R9 ? WP__GPU_RGB9E5
                                       : (wp__gpu_format)-1;
        if ((int)t.format < 0)
            return bad(err, name, "only RGBA16F, RGBA32F and E5B9G9R9 textures are read");
        if (wp__get32(data + 44) != 0)
            return bad(err, name, "supercompressed");
        s = check_texture(&t, wp__get32(data + 20), wp__get32(data + 24), wp__get32(data + 28),
                          wp__get32(data + 32), wp__get32(data + 36), wp__get32(data + 40), opt, name, err);
        if (s != WP_OK)
            return s;
        if (level >= t.levels)
            return bad(err, name, "no such level");
        if (80 + 24 * t.levels > size)
            return bad(err, name, "truncated level index");
        for (size_t l = 0; l < t.levels; l++) { /* every level, so that damage shows */
            uint64_t at = wp__get64(data + 80 + 24 * l), len = wp__get64(data + 88 + 24 * l);
            if (at > size || len > size - at || len != wp__gpu_face_bytes(&t, l) * (size_t)t.faces)
                return bad(err, name, "a level outside the file or of the wrong size");
        }
        size_t fb = wp__gpu_face_bytes(&t, level);
        s = wp__gpu_unpack(&t, level, data + wp__get64(data + 80 + 24 * level), fb, out,
                           name, err);
        uint32_t kv_at = wp__get32(data + 56), kv_len = wp__get32(data + 60);
        if (s == WP_OK && kv_at <= size && kv_len <= size - kv_at)
            s = tags(out, data + kv_at, kv_len, name, err);
        return s;
    }
    if (size >= 64 && !memcmp(data, ktx1_id, 12)) {
        if (wp__get32(data + 12) != 0x04030201u)
            return bad(err, name, "big-endian");
        uint32_t type = wp__get32(data + 16), internal = wp__get32(data + 28);
        t.format = type == 0x140B && internal == 0x881A   ? WP__GPU_RGBA16F
                   : type == 0x1406 && internal == 0x8814 ? WP__GPU_RGBA32F
                   : type == 0x8C3E && internal == 0x8C3D ? WP__GPU_RGB9E5
                                                          : (wp__gpu_format)-1;
        if ((int)t.format < 0)
            return bad(err, name, "only RGBA16F, RGBA32F and RGB9_E5 textures are read");
        s = check_texture(&t, wp__get32(data + 36), wp__get32(data + 40), wp__get32(data + 44),
                          wp__get32(data + 48), wp__get32(data + 52), wp__get32(data + 56), opt, name, err);
        if (s != WP_OK)
            return s;
        if (level >= t.levels)
            return bad(err, name, "no such level");
        size_t at = 64, kvd = wp__get32(data + 60);
        if (kvd > size - at)
            return bad(err, name, "truncated key/value data");
        at += kvd;
        const unsigned char *found = NULL;
        for (size_t l = 0; l < t.levels; l++) { /* every level, so that damage shows */
            size_t fb = wp__gpu_face_bytes(&t, l), stride = align_up(fb, 4);
            if (size - at < 4)
                return bad(err, name, "truncated");
            size_t image = wp__get32(data + at);
            at += 4;
            if (image != (t.faces == 6 ? fb : fb * (size_t)t.faces) ||
                stride * (size_t)t.faces > size - at)
                return bad(err, name, "a level outside the file or of the wrong size");
            if (l == level)
                found = data + at;
            at += align_up(stride * (size_t)t.faces, 4);
        }
        s = wp__gpu_unpack(&t, level, found, align_up(wp__gpu_face_bytes(&t, level), 4), out,
                           name, err);
        if (s == WP_OK)
            s = tags(out, data + 64, kvd, name, err);
        return s;
    }
    return bad(err, name, "not a KTX 1.1 or 2.0 file");
}

wp_status wp__ktx_read(wp_image **out, const unsigned char *data, size_t size,
                       const wp_read_options *opt, const char *name, wp_error *err)
{
    return wp__ktx_read_level(out, data, size, 0, opt, name, err);
}
