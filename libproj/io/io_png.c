/* io_png.c — PNG read with libpng and written with zlib directly, without
 * the OpenImageIO module (whose loading alone cost 0.3 s and 120 MB a
 * process, and whose PNG encoder is single-threaded).
 *
 * Both directions give what the module gives, bit for bit, so that a
 * file means the same whichever path reads or wrote it:
 * - reading expands every colour type and depth as OpenImageIO does
 *   (png_set_expand: palette to RGB, tRNS to alpha, low depths to 8 bits),
 *   associates alpha on the integer samples as its PNG reader does (with
 *   the file's gamma when a gAMA chunk without sRGB gives one), then
 *   converts code / 255 or / 65535 to float. The colour space is sRGB
 *   (sRGB chunk, or nothing said), "linear" or "Gamma<g>" from
 *   gAMA, unless an "oiio:ColorSpace" text chunk names one; text chunks
 *   before the image data give "textureformat" (the envmap) and
 *   "worldproj:*", an iTXt "XML:com.adobe.xmp" the GPano fields (xmp.c).
 *   Rows are decoded one at a time straight into the
 *   image; an interlaced file is decoded whole first (libpng's passes).
 * - writing quantises as OpenImageIO's conversion does (round half away
 *   from zero after clamping to [0, 1]), de-associates alpha on the
 *   integers (the last of 2 or 4 channels is alpha), and writes the chunks the module's writer writes (gAMA,
 *   sRGB and cHRM or gAMA alone, oFFs, tEXt), and for a panorama an iTXt
 *   XMP packet with its GPano fields (which the module does not). The image data is filtered
 *   (per row, the filter with the least sum of absolute values) and
 *   compressed at zlib level 1 in one strip of rows per thread: each strip
 *   is a raw deflate stream ending on a byte boundary (Z_SYNC_FLUSH; the
 *   last Z_FINISH), so that the strips concatenated behind a zlib header
 *   and followed by the adler32 of the whole (adler32_combine of the
 *   strips') form one zlib stream. Each strip becomes one IDAT chunk.
 *
 * libpng's errors come back through setjmp as "NAME: problem"
 * (WP_ERR_DATA, as from the module); its warnings are dropped; its default
 * limits on chunk counts stay, and no chunk allocates more than the file
 * holds (a 50-byte file's text chunk claimed 2 GiB); the header is checked
 * (wp__io_check_header, at most 10^4 pixels a byte) before any pixel
 * memory is allocated.
 */
#include "io/io_private.h"

#include <limits.h>
#include <math.h>
#include <pthread.h>
#include <setjmp.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <unistd.h>

#include <png.h>
#include <zlib.h>

/* The module's bound for PNG (io_oiio.cpp): deflate stays under 1032:1,
 * so 1-bit PNG under about 8300 pixels a byte. */
#define MAX_PIXELS_PER_BYTE 1e4
/* The least bound on a chunk's allocation (see wp__png_read). */
#define CHUNK_MIN_MAX ((size_t)8 << 20)

wp_pixeltype wp__png_type(wp_pixeltype want)
{
    return want == WP_TYPE_UINT8 ? WP_TYPE_UINT8 : WP_TYPE_UINT16;
}

/* ---- reading ---------------------------------------------------------- */

typedef struct reader {
    const unsigned char *data;
    size_t size, pos;
    char msg[200];
} reader;

static void on_error(png_structp png, png_const_charp msg)
{
    reader *r = png_get_error_ptr(png);
    snprintf(r->msg, sizeof r->msg, "%s", msg);
    png_longjmp(png, 1);
}

static void on_warning(png_structp png, png_const_charp msg)
{
    (void)png;
    (void)msg;
}

static void on_read(png_structp png, png_bytep out, size_t n)
{
    reader *r = png_get_io_ptr(png);
    if (n > r->size - r->pos)
        png_error(png, "file is truncated");
    memcpy(out, r->data + r->pos, n);
    r->pos += n;
}

/* What OpenImageIO's PNG reader makes of the colour chunks: its colour
 * space name (cs) and the gamma it associates alpha with. */
static float file_colorspace(png_structp png, png_infop info, char *cs, size_t n)
{
    int intent;
    double g = 0;
    if (png_get_sRGB(png, info, &intent) || !png_get_gAMA(png, info, &g) || !(g > 0)) {
        snprintf(cs, n, "sRGB");
        return 1;
    }
    /* Rounded to hundredths, as OpenImageIO does (2.2, not 2.19998). */
    float f = (float)(1.0 / g);
    f = roundf((float)(100.0 * f)) / 100.0f;
    if (f == 1.0f)
        snprintf(cs, n, "linear");
    else
        snprintf(cs, n, "Gamma%.2g", f); /* OpenImageIO 2.4's name */
    return f;
}

/* Text chunks: the colour space override and the metadata we keep. */
static wp_status file_text(wp_image *img, png_structp png, png_infop info, char *cs,
                           size_t n, const char *name, wp_error *err)
{
    png_textp text;
    int count = png_get_text(png, info, &text, NULL);
    const char *envmap = NULL;
    for (int i = 0; i < count; i++) {
        const char *k = text[i].key, *v = text[i].text ? text[i].text : "";
        if (strcasecmp(k, "oiio:ColorSpace") == 0)
            snprintf(cs, n, "%s", v);
        else if (strcasecmp(k, "textureformat") == 0)
            envmap = strcasecmp(v, "LatLong Environment") == 0   ? "latlong"
                     : strcasecmp(v, "CubeFace Environment") == 0 ? "cube"
                                                                  : NULL;
    }
    if (envmap && wp_meta_set(&img->meta, "envmap", envmap, err) != WP_OK)
        return wp_error_prefix(err, name);
    for (int i = 0; i < count; i++)
        if (strncmp(text[i].key, "worldproj:", 10) == 0 &&
            wp_meta_set(&img->meta, text[i].key, text[i].text ? text[i].text : "",
                        err) != WP_OK)
            return wp_error_prefix(err, name);
    /* The XMP packet (GPano): the first one. */
    for (int i = 0; i < count; i++)
        if (strcmp(text[i].key, "XML:com.adobe.xmp") == 0 && text[i].text) {
            if (wp__xmp_read(text[i].text, strlen(text[i].text), &img->meta, err) != WP_OK)
                return wp_error_prefix(err, name);
            break;
        }
    return WP_OK;
}

/* One row of decoded samples (8 or 16 bits, big-endian) into floats,
 * alpha associated first as OpenImageIO's reader does it: on the
 * integers, (c × a) / max truncated, or with gamma c × (a / max)^gamma.
 * lut holds 3 floats a code (R, G, B; a grey or alpha takes the first,
 * the last): the caller's colour table, or code / 255; NULL for 16 bits
 * without one. */
static void convert_row(float *dst, const unsigned char *src, int w, int ch, int alpha,
                        bool sixteen, float gamma, const float *lut)
{
    const unsigned max = sixteen ? 65535u : 255u;
    const float inv_max = (float)(1.0 / max);
    for (int x = 0; x < w; x++, dst += ch) {
        unsigned v[4];
        for (int c = 0; c < ch; c++)
            v[c] = sixteen ? (unsigned)src[2 * (x * ch + c)] << 8 | src[2 * (x * ch + c) + 1]
                           : src[x * ch + c];
        if (alpha >= 0) {
            unsigned a = v[alpha];
            if (gamma == 1.0f) {
                for (int c = 0; c < ch; c++)
                    if (c != alpha)
                        v[c] = v[c] * a / max;
            } else {
                float k = powf((float)a * inv_max, gamma);
                for (int c = 0; c < ch; c++)
                    if (c != alpha)
                        v[c] = (unsigned)((float)v[c] * k);
            }
        }
        if (!lut)
            for (int c = 0; c < ch; c++)
                dst[c] = (float)v[c] * (1.0f / 65535.0f);
        else
            for (int c = 0; c < ch; c++)
                dst[c] = lut[3 * v[c] + (c < 3 ? (unsigned)c : 2u)];
    }
}

/* libpng 1.6.39 allocates a chunk before the image data at the length it
 * claims, whatever png_set_chunk_malloc_max says (a 50-byte file asked
 * for 2 GiB): those chunks' lengths are checked against the file first. */
static bool chunks_fit(const unsigned char *data, size_t size)
{
    size_t p = 8;
    while (p + 8 <= size) {
        size_t len = (size_t)data[p] << 24 | (size_t)data[p + 1] << 16 |
                     (size_t)data[p + 2] << 8 | data[p + 3];
        if (memcmp(data + p + 4, "IDAT", 4) == 0)
            return true;
        if (len > size - p - 8 || size - p - 8 - len < 4)
            return false;
        p += 12 + len;
    }
    return true;
}

wp_status wp__png_read(wp_image **out, const unsigned char *data, size_t size,
                       const wp_read_options *opt, const char *name, wp_error *err)
{
    *out = NULL;
    reader r = {data, size, 0, ""};
    png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &r, on_error, on_warning);
    png_infop info = png ? png_create_info_struct(png) : NULL;
    if (!info) {
        png_destroy_read_struct(&png, NULL, NULL);
        return wp_error_set(err, WP_ERR_INTERNAL, "%s: out of memory", name);
    }
    /* Everything the error path frees is volatile: setjmp. */
    wp_image *volatile img = NULL;
    unsigned char *volatile buf = NULL;
    volatile bool pixels = false;
    if (setjmp(png_jmpbuf(png))) {
        wp_image_destroy(img);
        free(buf);
        png_destroy_read_struct(&png, &info, NULL);
        return pixels ? wp_error_set(err, WP_ERR_DATA, "%s: damaged image data: %s", name, r.msg)
                      : wp_error_set(err, WP_ERR_DATA, "%s: %s", name, r.msg);
    }
    png_set_read_fn(png, &r, on_read);
    /* A compressed text or profile is inflated to at most the file's
     * size, or a few megabytes for a tiny file. */
    png_set_chunk_malloc_max(png, size > CHUNK_MIN_MAX ? size : CHUNK_MIN_MAX);
    if (!chunks_fit(data, size)) {
        png_destroy_read_struct(&png, &info, NULL);
        return wp_error_set(err, WP_ERR_DATA, "%s: a chunk runs past the end of the file",
                            name);
    }
    png_read_info(png, info);
    png_set_expand(png);
    int passes = png_set_interlace_handling(png);
    png_read_update_info(png, info);
    int w = (int)png_get_image_width(png, info), h = (int)png_get_image_height(png, info);
    int ch = png_get_channels(png, info);
    bool sixteen = png_get_bit_depth(png, info) == 16;
    size_t rowbytes = png_get_rowbytes(png, info);
    wp_image *im = NULL;
    wp_status s = wp__io_check_header(w, h, 1, ch, MAX_PIXELS_PER_BYTE, size, opt,
                                      name, err);
    if (s == WP_OK && (s = wp_image_create_padded(&im, w, h, ch, WP_IMAGE_PAD, err)) != WP_OK)
        wp_error_prefix(err, name);
    img = im;
    size_t total;
    if (s == WP_OK && (wp_size_mul(&total, rowbytes, passes > 1 ? (size_t)h : 1) ||
                       !(buf = malloc(total))))
        s = wp_error_set(err, WP_ERR_INTERNAL, "%s: out of memory", name);
    if (s != WP_OK) {
        wp_image_destroy(img);
        free(buf);
        png_destroy_read_struct(&png, &info, NULL);
        return s;
    }
    if (ch == 2) /* gray and alpha */
        snprintf(im->chname[0], sizeof im->chname[0], "Y");
    char cs[sizeof im->colorspace];
    float gamma = file_colorspace(png, info, cs, sizeof cs);
    im->type = sixteen ? WP_TYPE_UINT16 : WP_TYPE_UINT8;
    if ((s = file_text(im, png, info, cs, sizeof cs, name, err)) != WP_OK) {
        wp_image_destroy(img);
        free(buf);
        png_destroy_read_struct(&png, &info, NULL);
        return s;
    }
    wp__colorspace_from_oiio(im->colorspace, sizeof im->colorspace, cs, im->type);
    float lut8[3 * 256];
    for (int i = 0; i < 3 * 256; i++)
        lut8[i] = (float)(i / 3) * (1.0f / 255.0f);
    const float *lut = sixteen ? NULL : lut8, *table = NULL;
    const char *space = NULL;
    if (im->alpha < 0 && opt->decode_table &&
        (table = opt->decode_table(opt->decode_user, im, &space))) {
        lut = table;
        snprintf(im->colorspace, sizeof im->colorspace, "%s", space);
    }
    pixels = true;
    if (passes > 1) {
        for (int p = 0; p < passes; p++)
            for (int y = 0; y < h; y++)
                png_read_row(png, buf + rowbytes * (size_t)y, NULL);
        for (int y = 0; y < h; y++)
            convert_row(wp_image_pixel(im, 0, y), buf + rowbytes * (size_t)y, w, ch, im->alpha,
                        sixteen, gamma, lut);
    } else {
        for (int y = 0; y < h; y++) {
            png_read_row(png, buf, NULL);
            convert_row(wp_image_pixel(im, 0, y), buf, w, ch, im->alpha, sixteen, gamma, lut);
        }
    }
    free(buf);
    png_destroy_read_struct(&png, &info, NULL);
    *out = im;
    return WP_OK;
}

/* ---- writing ---------------------------------------------------------- */

static void put32(unsigned char *p, uint32_t v)
{
    p[0] = (unsigned char)(v >> 24);
    p[1] = (unsigned char)(v >> 16);
    p[2] = (unsigned char)(v >> 8);
    p[3] = (unsigned char)v;
}

/* Appends a chunk (length, type, data, CRC) to b; -1 out of memory. */
static int add_chunk(wp__bytes *b, const char *type, const void *data, size_t n)
{
    if (wp__bytes_reserve(b, b->size + n + 12) != 0)
        return -1;
    unsigned char *p = b->data + b->size;
    put32(p, (uint32_t)n);
    memcpy(p + 4, type, 4);
    if (n)
        memcpy(p + 8, data, n);
    put32(p + 8 + n, (uint32_t)crc32(0, p + 4, (uInt)(n + 4)));
    b->size += n + 12;
    return 0;
}

typedef struct encoder {
    const wp_image *img;
    int ch, alpha, bps;  /* bytes a sample: 1 or 2 */
    size_t rowbytes;     /* without the filter byte */
    float gamma;         /* de-association gamma (OpenImageIO's) */
} encoder;

/* One strip of rows, compressed by one thread. */
typedef struct strip {
    const encoder *enc;
    int y0, y1;
    bool first, last;
    wp__bytes out;  /* the strip's deflate data (the first has the zlib header) */
    uLong adler;    /* adler32 of the strip's filtered bytes */
    size_t raw;     /* their count */
    uLong crc;      /* CRC of "IDAT" and out */
    bool failed;
} strip;

/* Row y quantised: OpenImageIO's float to integer conversion (clamped to
 * [0, max], rounded half away from zero), then alpha de-associated on the
 * integers as its PNG writer does. */
static void quantise_row(const encoder *e, int y, unsigned char *dst, unsigned *q)
{
    const int w = e->img->width, ch = e->ch;
    const size_t n = (size_t)w * (size_t)ch;
    const float *src = wp_image_pixel(e->img, 0, y);
    const unsigned max = e->bps == 2 ? 65535u : 255u;
    const float fmax = (float)max;
    for (size_t i = 0; i < n; i++) {
        float v = src[i];
        float x = isnan(v) ? 0.0f : v * fmax;
        unsigned k;
        if (!(x > 0.0f))
            k = 0;
        else if (x >= fmax)
            k = max;
        else {
            k = (unsigned)x;
            k += x - (float)k >= 0.5f;
        }
        q[i] = k;
    }
    if (e->alpha >= 0) {
        for (int x = 0; x < w; x++) {
            unsigned *p = q + (size_t)x * (size_t)ch, a = p[e->alpha];
            if (!a)
                continue;
            if (e->gamma == 1.0f) {
                for (int c = 0; c < ch; c++)
                    if (c != e->alpha) {
                        unsigned f = p[c] * max / a;
                        p[c] = f < max ? f : max;
                    }
            } else {
                float k = powf(fmax / (float)a, e->gamma);
                for (int c = 0; c < ch; c++)
                    if (c != e->alpha) {
                        /* clamped before the conversion, which overflows
                         * for a large colour over a tiny alpha */
                        float f = (float)p[c] * k;
                        p[c] = f < fmax ? (unsigned)f : max;
                    }
            }
        }
    }
    if (e->bps == 1)
        for (size_t i = 0; i < n; i++)
            dst[i] = (unsigned char)q[i];
    else
        for (size_t i = 0; i < n; i++) {
            dst[2 * i] = (unsigned char)(q[i] >> 8);
            dst[2 * i + 1] = (unsigned char)q[i];
        }
}

static unsigned sum_abs(const unsigned char *f, size_t n)
{
    unsigned s = 0;
    for (size_t i = 0; i < n; i++)
        s += f[i] < 128 ? f[i] : 256u - f[i];
    return s;
}

/* PNG's Paeth predictor, with p − a = b − c and so on written out so
 * that the loop over a row vectorises. */
static inline unsigned char paeth(unsigned char a, unsigned char b, unsigned char c)
{
    short pa = (short)(b - c), pb = (short)(a - c), pc = (short)(a + b - 2 * c);
    pa = pa < 0 ? (short)-pa : pa;
    pb = pb < 0 ? (short)-pb : pb;
    pc = pc < 0 ? (short)-pc : pc;
    return pa <= pb && pa <= pc ? a : pb <= pc ? b : c;
}

/* Filters row cur (prev: the row above, zeros for the first) into
 * dst[0 … n] with the filter byte first: each of PNG's five filters is
 * tried and the one with the least sum of absolute (signed) values kept,
 * the usual heuristic (libpng's). tmp holds 4 × n bytes. */
static void filter_row(unsigned char *dst, const unsigned char *restrict cur,
                       const unsigned char *restrict prev, size_t n, size_t bpp,
                       unsigned char *restrict tmp)
{
    unsigned char *restrict sub = tmp, *restrict up = tmp + n, *restrict avg = tmp + 2 * n,
                            *restrict pae = tmp + 3 * n;
    for (size_t i = 0; i < bpp; i++) {
        sub[i] = cur[i];
        avg[i] = (unsigned char)(cur[i] - (prev[i] >> 1));
        pae[i] = (unsigned char)(cur[i] - prev[i]);
    }
    /* One loop a filter: each vectorises. */
    for (size_t i = 0; i < n; i++)
        up[i] = (unsigned char)(cur[i] - prev[i]);
    for (size_t i = bpp; i < n; i++)
        sub[i] = (unsigned char)(cur[i] - cur[i - bpp]);
    for (size_t i = bpp; i < n; i++)
        avg[i] = (unsigned char)(cur[i] - ((cur[i - bpp] + prev[i]) >> 1));
    for (size_t i = bpp; i < n; i++)
        pae[i] = (unsigned char)(cur[i] - paeth(cur[i - bpp], prev[i], prev[i - bpp]));
    const unsigned char *cand[5] = {cur, sub, up, avg, pae};
    unsigned sums[5] = {sum_abs(cur, n), sum_abs(sub, n), sum_abs(up, n), sum_abs(avg, n),
                        sum_abs(pae, n)};
    int best = 0;
    unsigned least = sums[0];
    for (int k = 1; k < 5; k++) {
        unsigned s = sums[k];
        if (s < least) {
            least = s;
            best = k;
        }
    }
    dst[0] = (unsigned char)best;
    memcpy(dst + 1, cand[best], n);
}

/* Compresses out->avail_in bytes into st->out, growing it as needed. */
static bool deflate_into(strip *st, z_stream *z, int flush)
{
    for (;;) {
        if (st->out.cap - st->out.size < 64 &&
            wp__bytes_reserve(&st->out, st->out.size + (st->out.size >> 3) + 4096) != 0)
            return false;
        z->next_out = st->out.data + st->out.size;
        z->avail_out = (uInt)(st->out.cap - st->out.size > UINT_MAX ? UINT_MAX
                                                                     : st->out.cap - st->out.size);
        uInt before = z->avail_out;
        int rc = deflate(z, flush);
        st->out.size += before - z->avail_out;
        if (rc == Z_STREAM_ERROR)
            return false;
        if (flush == Z_FINISH ? rc == Z_STREAM_END : z->avail_in == 0 && z->avail_out > 0)
            return true;
    }
}

static void *compress_strip(void *arg)
{
    strip *st = arg;
    const encoder *e = st->enc;
    const size_t n = e->rowbytes, bpp = (size_t)e->ch * (size_t)e->bps;
    /* Bands of rows of about 256 KiB go to zlib at a time. */
    size_t band = (((size_t)1 << 18) / (n + 1)) + 1;
    unsigned char *rows = malloc(2 * n + 4 * n + band * (n + 1));
    unsigned *q = malloc((size_t)e->img->width * (size_t)e->ch * sizeof *q);
    z_stream z;
    memset(&z, 0, sizeof z);
    st->adler = adler32(0, NULL, 0);
    size_t raw = (size_t)(st->y1 - st->y0) * (n + 1);
    st->failed = !rows || !q ||
                 deflateInit2(&z, 1, Z_DEFLATED, -15, 8, Z_DEFAULT_STRATEGY) != Z_OK;
    if (!st->failed &&
        wp__bytes_reserve(&st->out, deflateBound(&z, (uLong)raw) + 64) != 0)
        st->failed = true;
    if (!st->failed && st->first) {
        st->out.data[0] = 0x78; /* deflate, 32 KiB window, level 1: the "fastest" hint */
        st->out.data[1] = 0x01;
        st->out.size = 2;
    }
    unsigned char *prev = rows, *cur = rows + n, *tmp = rows + 2 * n, *b = rows + 6 * n;
    if (!st->failed) {
        if (st->y0 > 0)
            quantise_row(e, st->y0 - 1, prev, q);
        else
            memset(prev, 0, n);
    }
    size_t fill = 0;
    for (int y = st->y0; y < st->y1 && !st->failed; y++) {
        quantise_row(e, y, cur, q);
        filter_row(b + fill * (n + 1), cur, prev, n, bpp, tmp);
        unsigned char *t = prev;
        prev = cur;
        cur = t;
        fill++;
        bool end = y + 1 == st->y1;
        if (fill == band || end) {
            size_t len = fill * (n + 1);
            st->adler = adler32_z(st->adler, b, len);
            z.next_in = b;
            z.avail_in = (uInt)len;
            int flush = !end ? Z_NO_FLUSH : st->last ? Z_FINISH : Z_SYNC_FLUSH;
            if (!deflate_into(st, &z, flush))
                st->failed = true;
            fill = 0;
        }
    }
    deflateEnd(&z);
    free(rows);
    free(q);
    st->raw = raw;
    if (!st->failed && st->out.size <= 0x7fffffffu) {
        st->crc = crc32(0, (const unsigned char *)"IDAT", 4);
        st->crc = crc32_z(st->crc, st->out.data, st->out.size);
    }
    return NULL;
}

/* The chunks before the image data, as the module's writer writes them:
 * colour (Linear: gAMA 1; [GammaCorrected|Gamma]<g>: gAMA 1/g; sRGB: gAMA, sRGB
 * and cHRM), oFFs, and a tEXt chunk for the colour space name, the
 * envmap ("textureformat") and each "worldproj:*" attribute. Sets the
 * de-association gamma. */
static int header_chunks(wp__bytes *b, const wp_image *img, int bits, int ctype, float *gamma)
{
    static const unsigned char sig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
    unsigned char ihdr[13], v[32];
    if (wp__bytes_reserve(b, 4096) != 0)
        return -1;
    memcpy(b->data, sig, 8);
    b->size = 8;
    put32(ihdr, (uint32_t)img->width);
    put32(ihdr + 4, (uint32_t)img->height);
    ihdr[8] = (unsigned char)bits;
    ihdr[9] = (unsigned char)ctype;
    ihdr[10] = ihdr[11] = ihdr[12] = 0;
    if (add_chunk(b, "IHDR", ihdr, 13) != 0)
        return -1;
    /* Named for OpenImageIO, as the module names it. */
    const char *cs = wp__colorspace_to_oiio(img->colorspace);
    *gamma = 1;
    if (strcasecmp(cs, "Linear") == 0) {
        put32(v, 100000);
        if (add_chunk(b, "gAMA", v, 4) != 0)
            return -1;
    } else if (strncasecmp(cs, "Gamma", 5) == 0) { /* GammaCorrected<g>, Gamma<g> */
        float g = strtof(cs + (strncasecmp(cs, "GammaCorrected", 14) == 0 ? 14 : 5), NULL);
        *gamma = g;
        double fg = (double)(1.0f / g);
        if (fg > 0 && fg * 100000 < 2147483647.0) {
            put32(v, (uint32_t)floor(fg * 100000 + 0.5));
            if (add_chunk(b, "gAMA", v, 4) != 0)
                return -1;
        }
    } else if (strcasecmp(cs, "sRGB") == 0) {
        static const uint32_t chrm[8] = {31270, 32900, 64000, 33000, 30000, 60000, 15000, 6000};
        put32(v, 45455);
        if (add_chunk(b, "gAMA", v, 4) != 0)
            return -1;
        v[0] = 3; /* absolute colorimetric: libpng's png_set_sRGB_gAMA_and_cHRM as OIIO calls it */
        if (add_chunk(b, "sRGB", v, 1) != 0)
            return -1;
        for (int i = 0; i < 8; i++)
            put32(v + 4 * i, chrm[i]);
        if (add_chunk(b, "cHRM", v, 32) != 0)
            return -1;
    }
    memset(v, 0, 9);
    if (add_chunk(b, "oFFs", v, 9) != 0)
        return -1;
    /* tEXt: keyword, NUL, text (keywords of 1 to 79 bytes, as libpng). */
    const char *envmap = wp_meta_get(&img->meta, "envmap");
    const char *tf = !envmap ? NULL
                     : strcmp(envmap, "latlong") == 0 ? "LatLong Environment"
                     : strcmp(envmap, "cube") == 0    ? "CubeFace Environment"
                                                      : NULL;
    const char *keys[WP_META_MAX + 2], *vals[WP_META_MAX + 2];
    int nt = 0;
    keys[nt] = "oiio:ColorSpace", vals[nt++] = cs;
    if (tf)
        keys[nt] = "textureformat", vals[nt++] = tf;
    for (int i = 0; i < img->meta.count; i++)
        if (strncmp(img->meta.attr[i].name, "worldproj:", 10) == 0)
            keys[nt] = img->meta.attr[i].name, vals[nt++] = img->meta.attr[i].value;
    for (int i = 0; i < nt; i++) {
        size_t kl = strlen(keys[i]), vl = strlen(vals[i]);
        if (kl < 1 || kl > 79)
            continue;
        unsigned char t[80 + WP_META_VALUE_SIZE];
        memcpy(t, keys[i], kl + 1);
        memcpy(t + kl + 1, vals[i], vl);
        if (add_chunk(b, "tEXt", t, kl + 1 + vl) != 0)
            return -1;
    }
    /* iTXt "XML:com.adobe.xmp" (keyword, NUL, uncompressed, method, empty
     * language and translated keyword, the packet): GPano for a panorama;
     * the tags are in tEXt already. */
    char *xmp;
    size_t xl;
    wp_error e;
    if (wp__xmp_make(img, false, &xmp, &xl, &e) != WP_OK)
        return -1;
    if (xmp) {
        static const char key[] = "XML:com.adobe.xmp";
        unsigned char *t = malloc(sizeof key + 4 + xl);
        int r = -1;
        if (t) {
            memcpy(t, key, sizeof key);
            memset(t + sizeof key, 0, 4);
            memcpy(t + sizeof key + 4, xmp, xl);
            r = add_chunk(b, "iTXt", t, sizeof key + 4 + xl);
        }
        free(t);
        free(xmp);
        if (r != 0)
            return -1;
    }
    return 0;
}

/* Writes one stored strip as IDAT chunks of at most 1 GiB. */
static wp_status write_strip(int fd, const strip *st, const char *name, wp_error *err)
{
    const size_t piece = (size_t)1 << 30;
    for (size_t off = 0; off < st->out.size || off == 0; off += piece) {
        size_t n = st->out.size - off < piece ? st->out.size - off : piece;
        unsigned char head[8], tail[4];
        put32(head, (uint32_t)n);
        memcpy(head + 4, "IDAT", 4);
        uLong crc = st->crc;
        if (n != st->out.size)
            crc = crc32_z(crc32(0, head + 4, 4), st->out.data + off, n);
        put32(tail, (uint32_t)crc);
        wp_status s;
        if ((s = wp__write_bytes(fd, head, 8, name, err)) != WP_OK ||
            (s = wp__write_bytes(fd, st->out.data + off, n, name, err)) != WP_OK ||
            (s = wp__write_bytes(fd, tail, 4, name, err)) != WP_OK)
            return s;
        if (n == 0)
            break;
    }
    return WP_OK;
}

static int thread_count(int threads, const encoder *e, int height)
{
    if (threads <= 0) {
        long n = sysconf(_SC_NPROCESSORS_ONLN);
        threads = n > 0 ? (int)n : 1;
    }
    /* Strips of at least 1 MiB of samples and 8 rows: below that a thread
     * costs more than it saves. */
    size_t by_size = (e->rowbytes * (size_t)height >> 20) + 1;
    int most = height / 8 > 0 ? height / 8 : 1;
    if ((size_t)threads > by_size)
        threads = (int)by_size;
    if (threads > most)
        threads = most;
    return threads < 1 ? 1 : threads > 64 ? 64 : threads;
}

wp_status wp__png_write(const wp_image *img, const wp_write_options *opt, int fd, int threads,
                        const char *name, wp_error *err)
{
    if (img->channels < 1 || img->channels > 4)
        return wp_error_set(err, WP_ERR_CANTCREATE, "%s: PNG only supports 1-4 channels, not %d",
                            name, img->channels);
    wp_pixeltype type = wp__png_type(opt->type ? opt->type : img->type);
    static const int ctypes[5] = {0, 0, 4, 2, 6};
    /* The module's writer takes the last of 2 or 4 channels for alpha,
     * whatever img->alpha says. */
    encoder e = {img, img->channels, img->channels == 2 ? 1 : img->channels == 4 ? 3 : -1,
                 type == WP_TYPE_UINT8 ? 1 : 2, 0, 1};
    e.rowbytes = (size_t)img->width * (size_t)e.ch * (size_t)e.bps;
    wp__bytes head = {NULL, 0, 0};
    if (header_chunks(&head, img, 8 * e.bps, ctypes[e.ch], &e.gamma) != 0) {
        free(head.data);
        return wp_error_set(err, WP_ERR_INTERNAL, "%s: out of memory", name);
    }
    int nt = thread_count(threads, &e, img->height);
    strip st[64];
    pthread_t tid[64];
    bool started[64];
    memset(st, 0, sizeof st);
    for (int i = 0; i < nt; i++) {
        st[i].enc = &e;
        st[i].y0 = (int)((long long)img->height * i / nt);
        st[i].y1 = (int)((long long)img->height * (i + 1) / nt);
        st[i].first = i == 0;
        st[i].last = i == nt - 1;
    }
    for (int i = 1; i < nt; i++)
        started[i] = pthread_create(&tid[i], NULL, compress_strip, &st[i]) == 0;
    compress_strip(&st[0]);
    for (int i = 1; i < nt; i++) {
        if (started[i])
            pthread_join(tid[i], NULL);
        else
            compress_strip(&st[i]);
    }
    wp_status s = WP_OK;
    uLong adler = st[0].adler;
    for (int i = 0; i < nt; i++) {
        if (st[i].failed && s == WP_OK)
            s = wp_error_set(err, WP_ERR_INTERNAL, "%s: out of memory", name);
        if (i > 0)
            adler = adler32_combine(adler, st[i].adler, (z_off_t)st[i].raw);
    }
    unsigned char a[4];
    put32(a, (uint32_t)adler);
    wp__bytes tail = {NULL, 0, 0};
    if (s == WP_OK && (add_chunk(&tail, "IDAT", a, 4) != 0 || add_chunk(&tail, "IEND", NULL, 0) != 0))
        s = wp_error_set(err, WP_ERR_INTERNAL, "%s: out of memory", name);
    if (s == WP_OK)
        s = wp__write_bytes(fd, head.data, head.size, name, err);
    for (int i = 0; i < nt && s == WP_OK; i++)
        s = write_strip(fd, &st[i], name, err);
    if (s == WP_OK)
        s = wp__write_bytes(fd, tail.data, tail.size, name, err);
    for (int i = 0; i < nt; i++)
        free(st[i].out.data);
    free(head.data);
    free(tail.data);
    return s;
}
