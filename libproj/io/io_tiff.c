/* io_tiff.c — TIFF read directly with libtiff, without the OpenImageIO
 * module (whose loading cost every TIFF input 0.6 s), giving what the
 * module gives (tests/test_tiff.c compares the two).
 *
 * Read here: the first image of the file, strips or tiles, samples
 * contiguous or in planes, any compression libtiff decodes, of 1 to 4
 * channels (grey, grey + alpha, RGB, RGBA: photometric min-is-black or
 * RGB), 8- or 16-bit unsigned integers or 16- or 32-bit floats. The
 * samples become float as the module converts them (code / 255 or
 * / 65535, or through the caller's decode table when there is no alpha);
 * unassociated alpha on 32-bit floats is associated (colour × alpha), as
 * the module's reader does. Channels are named R G B A, or Y (and A) for
 * grey; the type is uint8, uint16, half or float; the colour space is
 * that of an unlabelled file (sRGB for integers, linear for floats); the
 * private tag that OpenImageIO writes for environment maps (33302,
 * "textureformat") gives the "envmap" metadata. Everything else (palette,
 * YCbCr, CMYK, other depths, signed or 32-bit integers, unassociated
 * alpha on integers and halves, other extra samples, the floating-point
 * predictor in big-endian files) goes to the module, which reads
 * it in its child process.
 *
 * Hostile input: libtiff reads from the bytes in memory (as a mapped
 * file: nothing is copied before decoding), allocates no more than the
 * image's size (or 64 MiB) at once, and reports errors through a handler
 * that keeps the first message; the header is checked (wp__io_check_header,
 * at most 3·10^4 pixels a byte, the module's bound, tiled files too)
 * before any pixel memory is allocated, and a strip or tile larger than
 * the image it holds (rounded up to 16 × 16 blocks) is refused. A chunk
 * that fails to decode makes the whole read fail, as in the module.
 */
#include "io/io_private.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include <tiffio.h>

#define MAX_PIXELS_PER_BYTE 3e4
#define TAG_TEXTUREFORMAT 33302 /* OpenImageIO's (Pixar's) texture format */

typedef struct memfile {
    const unsigned char *data;
    size_t size, pos;
    char msg[200];
} memfile;

static tmsize_t mem_read(thandle_t h, void *buf, tmsize_t n)
{
    memfile *m = h;
    if (n < 0)
        return -1;
    size_t k = m->pos < m->size ? m->size - m->pos : 0;
    if ((size_t)n < k)
        k = (size_t)n;
    memcpy(buf, m->data + m->pos, k);
    m->pos += k;
    return (tmsize_t)k;
}

static tmsize_t mem_write(thandle_t h, void *buf, tmsize_t n)
{
    (void)h;
    (void)buf;
    (void)n;
    return -1;
}

static toff_t mem_seek(thandle_t h, toff_t off, int whence)
{
    memfile *m = h;
    uint64_t base = whence == SEEK_CUR ? m->pos : whence == SEEK_END ? m->size : 0;
    if (off > UINT64_MAX - base)
        return (toff_t)-1;
    m->pos = (size_t)(base + off);
    return m->pos;
}

static int mem_close(thandle_t h)
{
    (void)h;
    return 0;
}

static toff_t mem_size(thandle_t h)
{
    return ((memfile *)h)->size;
}

static int mem_map(thandle_t h, void **base, toff_t *size)
{
    memfile *m = h;
    *base = (void *)m->data;
    *size = m->size;
    return 1;
}

static void mem_unmap(thandle_t h, void *base, toff_t size)
{
    (void)h;
    (void)base;
    (void)size;
}

static int on_error(TIFF *tif, void *user, const char *module, const char *fmt, va_list ap)
{
    (void)tif;
    (void)module;
    memfile *m = user;
    if (!m->msg[0])
        vsnprintf(m->msg, sizeof m->msg, fmt, ap);
    return 1;
}

static int on_warning(TIFF *tif, void *user, const char *module, const char *fmt, va_list ap)
{
    (void)tif;
    (void)user;
    (void)module;
    (void)fmt;
    (void)ap;
    return 1;
}

/* A half's bits as a float. */
static float half_to_float(uint16_t h)
{
    unsigned s = h >> 15, e = h >> 10 & 31, m = h & 1023;
    float v = e == 0    ? ldexpf((float)m, -24)
              : e == 31 ? (m ? NAN : INFINITY)
                        : ldexpf((float)(m | 1024), (int)e - 25);
    return s ? -v : v;
}

/* What the file holds, as far as reading it goes. */
typedef struct layout {
    uint32_t w, h, cw, ch; /* image; chunk (strip: cw = w, ch = rows a strip) */
    int spp, bits, fmt, alpha;
    bool tiled, planes, unassoc;
    size_t sample; /* bytes */
} layout;

/* Converts n samples of one chunk row, src_step samples apart, into dst
 * (dst_step floats apart): channel c's codes through lut (3 a code, c's
 * column) or scaled by 1 / (codes − 1). */
static void convert(float *dst, int dst_step, const unsigned char *src, int src_step,
                    uint32_t n, const layout *l, int c, const float *lut)
{
    int col = c < 3 ? c : 2;
    if (l->fmt == SAMPLEFORMAT_UINT && l->bits == 8) {
        for (uint32_t i = 0; i < n; i++, src += src_step, dst += dst_step)
            *dst = lut ? lut[3 * (unsigned)*src + (unsigned)col] : (float)*src * (1.0f / 255.0f);
    } else if (l->fmt == SAMPLEFORMAT_UINT) {
        const uint16_t *s = (const uint16_t *)(const void *)src;
        for (uint32_t i = 0; i < n; i++, s += src_step, dst += dst_step)
            *dst = lut ? lut[3 * (unsigned)*s + (unsigned)col] : (float)*s * (1.0f / 65535.0f);
    } else if (l->bits == 16) {
        const uint16_t *s = (const uint16_t *)(const void *)src;
        for (uint32_t i = 0; i < n; i++, s += src_step, dst += dst_step)
            *dst = half_to_float(*s);
    } else {
        const float *s = (const float *)(const void *)src;
        for (uint32_t i = 0; i < n; i++, s += src_step, dst += dst_step)
            *dst = *s;
    }
}

/* The layout of tif's current image, or false when the module reads it. */
static bool layout_of(TIFF *tif, layout *l)
{
    uint16_t spp = 1, bits = 1, fmt = SAMPLEFORMAT_UINT, photo = 0, planar = PLANARCONFIG_CONTIG;
    uint16_t nextra = 0, *extra = NULL;
    memset(l, 0, sizeof *l);
    if (!TIFFGetField(tif, TIFFTAG_IMAGEWIDTH, &l->w) ||
        !TIFFGetField(tif, TIFFTAG_IMAGELENGTH, &l->h) ||
        !TIFFGetField(tif, TIFFTAG_PHOTOMETRIC, &photo))
        return false;
    TIFFGetFieldDefaulted(tif, TIFFTAG_SAMPLESPERPIXEL, &spp);
    TIFFGetFieldDefaulted(tif, TIFFTAG_BITSPERSAMPLE, &bits);
    TIFFGetFieldDefaulted(tif, TIFFTAG_SAMPLEFORMAT, &fmt);
    TIFFGetFieldDefaulted(tif, TIFFTAG_PLANARCONFIG, &planar);
    TIFFGetFieldDefaulted(tif, TIFFTAG_EXTRASAMPLES, &nextra, &extra);
    int colour = photo == PHOTOMETRIC_RGB ? 3 : photo == PHOTOMETRIC_MINISBLACK ? 1 : 0;
    if (!colour || spp < colour || spp > colour + 1 || nextra != spp - colour)
        return false;
    /* libtiff's floating-point predictor on big-endian files did not give
     * back the samples written (tests/test_tiff.c): the module's reading. */
    uint16_t pred = PREDICTOR_NONE;
    TIFFGetFieldDefaulted(tif, TIFFTAG_PREDICTOR, &pred);
    if (pred == PREDICTOR_FLOATINGPOINT && TIFFIsBigEndian(tif))
        return false;
    if (!(fmt == SAMPLEFORMAT_UINT && (bits == 8 || bits == 16)) &&
        !(fmt == SAMPLEFORMAT_IEEEFP && (bits == 16 || bits == 32)))
        return false;
    l->alpha = -1;
    if (nextra == 1) {
        if (extra[0] != EXTRASAMPLE_ASSOCALPHA && extra[0] != EXTRASAMPLE_UNASSALPHA)
            return false;
        l->alpha = colour;
        l->unassoc = extra[0] == EXTRASAMPLE_UNASSALPHA;
        if (l->unassoc && bits != 32)
            return false; /* associated in the file's type by the module */
    }
    l->spp = spp;
    l->bits = bits;
    l->fmt = fmt;
    l->planes = planar == PLANARCONFIG_SEPARATE && spp > 1;
    l->sample = bits / 8;
    l->tiled = TIFFIsTiled(tif) != 0;
    if (l->tiled) {
        if (!TIFFGetField(tif, TIFFTAG_TILEWIDTH, &l->cw) ||
            !TIFFGetField(tif, TIFFTAG_TILELENGTH, &l->ch))
            return false;
    } else {
        l->cw = l->w;
        TIFFGetFieldDefaulted(tif, TIFFTAG_ROWSPERSTRIP, &l->ch);
        if (l->ch > l->h)
            l->ch = l->h;
    }
    return true;
}

/* Reads every chunk of tif into img. */
static bool read_chunks(TIFF *tif, const layout *l, wp_image *img, const float *lut,
                        unsigned char *buf, size_t chunk_bytes)
{
    const int C = img->channels, per = l->planes ? 1 : C;
    const int nplanes = l->planes ? C : 1;
    const uint32_t across = (l->w + l->cw - 1) / l->cw, down = (l->h + l->ch - 1) / l->ch;
    const size_t row = (size_t)l->cw * (size_t)per * l->sample;
    for (int p = 0; p < nplanes; p++)
        for (uint32_t ty = 0; ty < down; ty++)
            for (uint32_t tx = 0; tx < across; tx++) {
                uint32_t x0 = tx * l->cw, y0 = ty * l->ch;
                uint32_t nw = l->w - x0 < l->cw ? l->w - x0 : l->cw;
                uint32_t nh = l->h - y0 < l->ch ? l->h - y0 : l->ch;
                uint32_t k = (uint32_t)p * across * down + ty * across + tx;
                tmsize_t want = l->tiled ? (tmsize_t)chunk_bytes : (tmsize_t)(row * nh);
                tmsize_t got = l->tiled ? TIFFReadEncodedTile(tif, k, buf, want)
                                        : TIFFReadEncodedStrip(tif, k, buf, want);
                if (got < 0 || (size_t)got < row * (nh - 1) + (size_t)nw * per * l->sample)
                    return false;
                for (uint32_t y = 0; y < nh; y++) {
                    float *d = wp_image_pixel(img, (int)x0, (int)(y0 + y));
                    const unsigned char *s = buf + row * y;
                    for (int c = 0; c < per; c++)
                        convert(d + p + c, C, s + (size_t)c * l->sample, per, nw, l, p + c,
                                lut);
                }
            }
    return true;
}

static wp_status read_with_module(wp_image **out, const unsigned char *data, size_t size,
                                  const wp_read_options *opt, const char *name, wp_error *err)
{
    const wp__oiio_api *oiio = wp__oiio(name, err);
    if (!oiio)
        return WP_ERR_CONFIG;
    return wp__oiio_read_child(out, oiio, data, size, "tiff", opt, name, err);
}

wp_status wp__tiff_read(wp_image **out, const unsigned char *data, size_t size,
                        const wp_read_options *opt, const char *name, wp_error *err)
{
    *out = NULL;
    memfile m = {data, size, 0, {0}};
    TIFFOpenOptions *o = TIFFOpenOptionsAlloc();
    if (!o)
        return wp_error_set(err, WP_ERR_INTERNAL, "%s: out of memory", name);
    /* No allocation beyond the image's float size (or 64 MiB): libtiff
     * sizes its strip tables and buffers from the header. */
    double cap = (double)size * MAX_PIXELS_PER_BYTE * 16;
    TIFFOpenOptionsSetMaxSingleMemAlloc(o, (tmsize_t)(cap < (double)(64 << 20) ? 64 << 20
                                                     : cap > 1e15           ? 1e15
                                                                            : cap));
    TIFFOpenOptionsSetErrorHandlerExtR(o, on_error, &m);
    TIFFOpenOptionsSetWarningHandlerExtR(o, on_warning, &m);
    TIFF *tif = TIFFClientOpenExt(name, "r", &m, mem_read, mem_write, mem_seek, mem_close,
                                  mem_size, mem_map, mem_unmap, o);
    TIFFOpenOptionsFree(o);
    if (!tif)
        return wp_error_set(err, WP_ERR_DATA, "%s: damaged TIFF header: %s", name,
                            m.msg[0] ? m.msg : "cannot be read");
    layout l;
    if (!layout_of(tif, &l)) {
        TIFFClose(tif);
        return read_with_module(out, data, size, opt, name, err);
    }
    wp_status s = wp__io_check_header(l.w > INT32_MAX ? 0 : (int)l.w,
                                      l.h > INT32_MAX ? 0 : (int)l.h, 1, l.spp,
                                      MAX_PIXELS_PER_BYTE, size, opt, name, err);
    /* A chunk no larger than the image in 16 × 16 blocks (a tile may pass
     * the image's edge; a strip's rows were clamped to its height). */
    const double pw = ceil(l.w / 16.0) * 16, ph = ceil(l.h / 16.0) * 16;
    if (s == WP_OK && (l.cw < 1 || l.ch < 1 || (double)l.cw > pw || (double)l.ch > ph))
        s = wp_error_set(err, WP_ERR_DATA, "%s: damaged TIFF header: %s of %u×%u in a %u×%u image",
                         name, l.tiled ? "tiles" : "strips", l.cw, l.ch, l.w, l.h);
    size_t chunk_bytes = (size_t)l.cw * l.ch * (size_t)(l.planes ? 1 : l.spp) * l.sample;
    wp_image *img = NULL;
    unsigned char *buf = NULL;
    if (s == WP_OK && (s = wp_image_create_padded(&img, (int)l.w, (int)l.h, l.spp, WP_IMAGE_PAD,
                                                  err)) != WP_OK)
        wp_error_prefix(err, name);
    if (s == WP_OK && !(buf = malloc(chunk_bytes ? chunk_bytes : 1)))
        s = wp_error_set(err, WP_ERR_INTERNAL, "%s: out of memory", name);
    if (s != WP_OK) {
        wp_image_destroy(img);
        TIFFClose(tif);
        return s;
    }
    img->type = l.fmt == SAMPLEFORMAT_IEEEFP ? (l.bits == 16 ? WP_TYPE_HALF : WP_TYPE_FLOAT)
                : l.bits == 16              ? WP_TYPE_UINT16
                                            : WP_TYPE_UINT8;
    img->alpha = l.alpha;
    static const char *const rgba[] = {"R", "G", "B", "A"}, *const ya[] = {"Y", "A"};
    for (int c = 0; c < l.spp; c++)
        snprintf(img->chname[c], sizeof img->chname[c], "%s",
                 l.spp - (l.alpha >= 0) == 1 ? ya[c] : rgba[c]);
    wp__colorspace_from_oiio(img->colorspace, sizeof img->colorspace, "", img->type);
    /* libtiff keeps an unknown ASCII tag as a string (4.5: no count
     * passed; with one, the string must end within it). */
    uint32_t tfn = 0;
    const char *tf = NULL;
    const TIFFField *fi = TIFFFindField(tif, TAG_TEXTUREFORMAT, TIFF_ANY);
    bool got = false;
    if (fi && TIFFFieldDataType(fi) == TIFF_ASCII) {
        if (TIFFFieldPassCount(fi))
            got = TIFFGetField(tif, TAG_TEXTUREFORMAT, &tfn, &tf) && tf && tfn > 0 &&
                  memchr(tf, 0, tfn);
        else
            got = TIFFGetField(tif, TAG_TEXTUREFORMAT, &tf) && tf;
    }
    if (got) {
        const char *env = strcasecmp(tf, "LatLong Environment") == 0   ? "latlong"
                          : strcasecmp(tf, "CubeFace Environment") == 0 ? "cube"
                                                                        : NULL;
        if (env && (s = wp_meta_set(&img->meta, "envmap", env, err)) != WP_OK)
            wp_error_prefix(err, name);
    }
    const float *lut = NULL;
    const char *space = NULL;
    if (s == WP_OK && l.fmt == SAMPLEFORMAT_UINT && l.alpha < 0 && opt->decode_table &&
        (lut = opt->decode_table(opt->decode_user, img, &space)) != NULL)
        snprintf(img->colorspace, sizeof img->colorspace, "%s", space);
    if (s == WP_OK && !read_chunks(tif, &l, img, lut, buf, chunk_bytes))
        s = wp_error_set(err, WP_ERR_DATA, "%s: damaged image data: %s", name,
                         m.msg[0] ? m.msg : "a strip or tile is short");
    free(buf);
    TIFFClose(tif);
    if (s == WP_OK && l.unassoc)
        for (uint32_t y = 0; y < l.h; y++) {
            float *p = wp_image_pixel(img, 0, (int)y);
            for (uint32_t x = 0; x < l.w; x++, p += l.spp)
                for (int c = 0; c < l.alpha; c++)
                    p[c] *= p[l.alpha];
        }
    /* TIFF's XMP packet (tag 700: GPano and worldproj's tags, xmp.c),
     * which libtiff leaves to us as OpenImageIO does. */
    const char *xml;
    size_t xl;
    if (s == WP_OK && wp__tiff_xmp(data, size, &xml, &xl) &&
        (s = wp__xmp_read(xml, xl, &img->meta, err)) != WP_OK)
        wp_error_prefix(err, name);
    if (s != WP_OK) {
        wp_image_destroy(img);
        return s;
    }
    *out = img;
    return WP_OK;
}
