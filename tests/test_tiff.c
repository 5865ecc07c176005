/* test_tiff.c — the direct TIFF reader (libproj/io/io_tiff.c) against
 * the values written and against the OpenImageIO module it replaces.
 *
 * TIFFs are written here with libtiff itself: 8- and 16-bit integers,
 * half and float; grey, grey + alpha, RGB, RGBA (associated, and
 * unassociated on 32-bit floats); strips of several heights and tiles (with
 * partial edge tiles), contiguous and planar; no compression, LZW,
 * deflate with the horizontal and floating-point predictors; big- and
 * little-endian; and a cube with the "textureformat" tag that the module's
 * writer gives it. Each
 * must read as the values written (associated with alpha where it is
 * unassociated) and, where the module loads, as the module reads it:
 * size, channels, names, alpha, type, colour space, metadata and every
 * float bit for bit. Kinds the direct reader hands to the module (a
 * palette, 32-bit integers, min-is-white, unassociated alpha on
 * integers and halves, the floating-point predictor big-endian) must read as
 * the module reads them. Damaged files (truncated at many lengths, a
 * strip offset past the end, tiles larger than the image) must be
 * refused with WP_ERR_DATA or read, never crash or hang.
 */
#define _GNU_SOURCE

#include "io/io_private.h"

#include <math.h>
#include <stdint.h>
#include <string.h>
#include <sys/stat.h>

#include <tiffio.h>

#include "check.h"
#include "scratch.h"

static const wp__oiio_api *oiio;

typedef struct kind {
    int spp, bits, fmt;      /* samples a pixel, bits a sample, SAMPLEFORMAT_* */
    int extra;               /* 0, EXTRASAMPLE_ASSOCALPHA or EXTRASAMPLE_UNASSALPHA */
    int tile;                /* 0: strips */
    int rows;                /* rows a strip */
    int planar, comp, pred;  /* PLANARCONFIG_*, COMPRESSION_*, PREDICTOR_* */
    bool big;                /* big-endian */
    int photo;               /* 0: from spp (min-is-black or RGB) */
} kind;

enum { W = 45, H = 37 };

/* Sample c of (x, y), as a code (integers) or a value (floats), exact in
 * half; alpha in (0, 1]. */
static double sample(const kind *k, int c, int x, int y)
{
    bool alpha = k->extra && c == k->spp - 1;
    if (k->fmt == SAMPLEFORMAT_UINT) {
        double max = k->bits == 8 ? 255 : 65535;
        return alpha ? floor(max * (0.25 + 0.75 * ((x + 2 * y) % 7) / 6.0))
                     : fmod(x * 37.0 + y * 101.0 + c * 53.0, max + 1);
    }
    if (alpha)
        return 0.25 + 0.125 * ((x + y) % 7);
    return (double)((x * 3 + y * 5 + c * 7) % 64) * 0.25 - 3.0;
}

static uint16_t to_half(float f)
{
    /* Exact for the values above: small multiples of 1/8. */
    if (f == 0)
        return 0;
    uint32_t b;
    memcpy(&b, &f, 4);
    uint32_t s = b >> 31, e = (b >> 23 & 255) - 127 + 15, m = (b >> 13) & 1023;
    return (uint16_t)(s << 15 | e << 10 | m);
}

/* Writes kind k to path; false when libtiff refuses. */
static bool write_tiff(const char *path, const kind *k)
{
    TIFF *t = TIFFOpen(path, k->big ? "wb" : "wl");
    if (!t)
        return false;
    int colour = k->spp - (k->extra ? 1 : 0);
    TIFFSetField(t, TIFFTAG_IMAGEWIDTH, (uint32_t)W);
    TIFFSetField(t, TIFFTAG_IMAGELENGTH, (uint32_t)H);
    TIFFSetField(t, TIFFTAG_SAMPLESPERPIXEL, (uint16_t)k->spp);
    TIFFSetField(t, TIFFTAG_BITSPERSAMPLE, (uint16_t)k->bits);
    TIFFSetField(t, TIFFTAG_SAMPLEFORMAT, (uint16_t)k->fmt);
    TIFFSetField(t, TIFFTAG_PHOTOMETRIC,
                 (uint16_t)(k->photo ? k->photo
                            : colour >= 3 ? PHOTOMETRIC_RGB
                                          : PHOTOMETRIC_MINISBLACK));
    TIFFSetField(t, TIFFTAG_PLANARCONFIG, (uint16_t)k->planar);
    TIFFSetField(t, TIFFTAG_COMPRESSION, (uint16_t)k->comp);
    if (k->pred)
        TIFFSetField(t, TIFFTAG_PREDICTOR, (uint16_t)k->pred);
    if (k->extra) {
        uint16_t e = (uint16_t)k->extra;
        TIFFSetField(t, TIFFTAG_EXTRASAMPLES, (uint16_t)1, &e);
    }
    if (k->photo == PHOTOMETRIC_PALETTE) {
        static uint16_t map[3][256];
        for (int i = 0; i < 256; i++)
            map[0][i] = (uint16_t)(i * 257), map[1][i] = (uint16_t)((255 - i) * 257),
            map[2][i] = (uint16_t)((i * 7 % 256) * 257);
        TIFFSetField(t, TIFFTAG_COLORMAP, map[0], map[1], map[2]);
    }
    if (k->tile) {
        TIFFSetField(t, TIFFTAG_TILEWIDTH, (uint32_t)k->tile);
        TIFFSetField(t, TIFFTAG_TILELENGTH, (uint32_t)k->tile);
    } else
        TIFFSetField(t, TIFFTAG_ROWSPERSTRIP, (uint32_t)k->rows);
    const int planes = k->planar == PLANARCONFIG_SEPARATE ? k->spp : 1;
    const int per = k->spp / planes, bytes = k->bits / 8;
    bool ok = true;
    if (k->tile) {
        size_t n = (size_t)k->tile * k->tile * per * bytes;
        unsigned char *buf = calloc(n, 1);
        for (int p = 0; p < planes && ok; p++)
            for (int ty = 0; ty < H && ok; ty += k->tile)
                for (int tx = 0; tx < W && ok; tx += k->tile) {
                    memset(buf, 0, n);
                    for (int y = 0; y < k->tile; y++)
                        for (int x = 0; x < k->tile; x++)
                            for (int c = 0; c < per; c++) {
                                int X = tx + x, Y = ty + y, C = p + c;
                                double v = X < W && Y < H ? sample(k, C, X, Y) : 0;
                                size_t i = ((size_t)y * k->tile + x) * per + c;
                                if (k->fmt == SAMPLEFORMAT_UINT && bytes == 1)
                                    buf[i] = (unsigned char)v;
                                else if (k->fmt == SAMPLEFORMAT_UINT || bytes == 2)
                                    ((uint16_t *)buf)[i] = k->fmt == SAMPLEFORMAT_UINT
                                                               ? (uint16_t)v
                                                               : to_half((float)v);
                                else if (bytes == 4 && k->fmt == SAMPLEFORMAT_IEEEFP)
                                    ((float *)buf)[i] = (float)v;
                                else
                                    ((uint32_t *)buf)[i] = (uint32_t)v;
                            }
                    ok = TIFFWriteTile(t, buf, (uint32_t)tx, (uint32_t)ty, 0, (uint16_t)p) >= 0;
                }
        free(buf);
    } else {
        size_t n = (size_t)W * per * bytes;
        unsigned char *buf = calloc(n, 1);
        for (int p = 0; p < planes && ok; p++)
            for (int y = 0; y < H && ok; y++) {
                for (int x = 0; x < W; x++)
                    for (int c = 0; c < per; c++) {
                        double v = sample(k, p + c, x, y);
                        size_t i = (size_t)x * per + c;
                        if (k->fmt == SAMPLEFORMAT_UINT && bytes == 1)
                            buf[i] = (unsigned char)v;
                        else if (bytes == 2)
                            ((uint16_t *)buf)[i] = k->fmt == SAMPLEFORMAT_UINT
                                                       ? (uint16_t)v
                                                       : to_half((float)v);
                        else if (k->fmt == SAMPLEFORMAT_IEEEFP)
                            ((float *)buf)[i] = (float)v;
                        else
                            ((uint32_t *)buf)[i] = (uint32_t)v;
                    }
                ok = TIFFWriteScanline(t, buf, (uint32_t)y, (uint16_t)p) >= 0;
            }
        free(buf);
    }
    TIFFClose(t);
    return ok;
}

static bool same(const wp_image *a, const wp_image *b, const char *what)
{
    bool ok = true;
#define SAME(cond, ...)        \
    do {                       \
        CHECK(cond, __VA_ARGS__); \
        ok = ok && (cond);     \
    } while (0)
    SAME(a->width == b->width && a->height == b->height && a->channels == b->channels,
         "%s: %d×%d×%d vs %d×%d×%d", what, a->width, a->height, a->channels, b->width,
         b->height, b->channels);
    if (!ok)
        return false;
    SAME(a->alpha == b->alpha, "%s: alpha %d vs %d", what, a->alpha, b->alpha);
    SAME(a->type == b->type, "%s: type %s vs %s", what, wp_pixeltype_name(a->type),
         wp_pixeltype_name(b->type));
    SAME(strcmp(a->colorspace, b->colorspace) == 0, "%s: colour space %s vs %s", what,
         a->colorspace, b->colorspace);
    for (int c = 0; c < a->channels; c++)
        SAME(strcmp(a->chname[c], b->chname[c]) == 0, "%s: channel %d %s vs %s", what, c,
             a->chname[c], b->chname[c]);
    SAME(a->meta.count == b->meta.count, "%s: %d vs %d attributes", what, a->meta.count,
         b->meta.count);
    for (int i = 0; i < a->meta.count && i < b->meta.count; i++)
        SAME(strcmp(a->meta.attr[i].name, b->meta.attr[i].name) == 0 &&
                 strcmp(a->meta.attr[i].value, b->meta.attr[i].value) == 0,
             "%s: attribute %s=%s vs %s=%s", what, a->meta.attr[i].name,
             a->meta.attr[i].value, b->meta.attr[i].name, b->meta.attr[i].value);
    long bad = 0;
    for (int y = 0; y < a->height; y++)
        bad += memcmp(wp_image_pixel(a, 0, y), wp_image_pixel(b, 0, y),
                      sizeof(float) * (size_t)a->width * (size_t)a->channels) != 0;
    SAME(bad == 0, "%s: %ld rows differ", what, bad);
#undef SAME
    return ok;
}

static wp_status read_direct(wp_image **img, const unsigned char *b, size_t n, wp_error *err)
{
    wp_read_options opt;
    wp_read_options_init(&opt);
    return wp__tiff_read(img, b, n, &opt, "direct", err);
}

static wp_status read_module(wp_image **img, const unsigned char *b, size_t n, wp_error *err)
{
    wp_read_options opt;
    wp_read_options_init(&opt);
    return oiio->read(img, b, n, "tiff", &opt, NULL, NULL, "module", err);
}

/* The values written, as float, alpha associated where it was not. */
static long wrong_values(const wp_image *img, const kind *k)
{
    long bad = 0;
    double max = k->fmt == SAMPLEFORMAT_UINT ? (k->bits == 8 ? 255 : 65535) : 1;
    for (int y = 0; y < H; y++)
        for (int x = 0; x < W; x++)
            for (int c = 0; c < k->spp; c++) {
                double v = sample(k, c, x, y) / max;
                if (k->extra == EXTRASAMPLE_UNASSALPHA && c < k->spp - 1)
                    v *= sample(k, k->spp - 1, x, y) / max;
                bad += fabs(wp_image_pixel(img, x, y)[c] - v) > 1e-6 * fmax(1, fabs(v));
            }
    return bad;
}

static void check_kind(const kind *k, bool direct, const char *what)
{
    const char *path = tpath("k.tif");
    CHECK(write_tiff(path, k), "%s: libtiff could not write it", what);
    size_t n = 0;
    unsigned char *b = slurp(path, &n);
    if (!b)
        return;
    wp_image *d = NULL, *m = NULL;
    wp_error err;
    wp_status s = wp_image_read_memory(&d, b, n, "lib", NULL, &err);
    CHECK(s == WP_OK, "%s: %s", what, err.msg);
    if (s == WP_OK && direct)
        CHECK(wrong_values(d, k) == 0, "%s: %ld samples not the values written", what,
              wrong_values(d, k));
    if (direct) {
        /* Read here, not handed to the module: the module's message names
         * "module"; a direct read fails without it only if it is not. */
        wp_image *x = NULL;
        CHECK(read_direct(&x, b, n, &err) == WP_OK, "%s: direct: %s", what, err.msg);
        wp_image_destroy(x);
    }
    if (oiio && s == WP_OK) {
        wp_status s2 = read_module(&m, b, n, &err);
        CHECK(s2 == WP_OK, "%s: module: %s", what, err.msg);
        if (s2 == WP_OK)
            same(d, m, what);
    }
    wp_image_destroy(d);
    wp_image_destroy(m);
    free(b);
}

static void test_kinds(void)
{
    const int U = SAMPLEFORMAT_UINT, F = SAMPLEFORMAT_IEEEFP, A = EXTRASAMPLE_ASSOCALPHA,
              UA = EXTRASAMPLE_UNASSALPHA, C = PLANARCONFIG_CONTIG,
              S = PLANARCONFIG_SEPARATE, N = COMPRESSION_NONE, L = COMPRESSION_LZW,
              Z = COMPRESSION_ADOBE_DEFLATE;
    const kind kinds[] = {
        {3, 8, U, 0, 0, 1, C, N, 0, false, 0},
        {3, 8, U, 0, 0, 8, C, L, PREDICTOR_HORIZONTAL, false, 0},
        {1, 8, U, 0, 16, 0, C, Z, 0, true, 0},
        {2, 16, U, A, 0, 5, C, N, 0, true, 0},
        {4, 16, U, A, 32, 0, S, Z, PREDICTOR_HORIZONTAL, false, 0},
        {3, 16, U, 0, 0, 37, S, L, 0, true, 0},
        {3, 16, F, 0, 0, 3, C, N, 0, false, 0},
        {4, 16, F, A, 16, 0, C, Z, PREDICTOR_FLOATINGPOINT, false, 0},
        {3, 32, F, 0, 0, 1, C, N, 0, false, 0},
        {3, 32, F, 0, 0, 7, C, Z, PREDICTOR_FLOATINGPOINT, false, 0},
        {4, 32, F, UA, 0, 4, C, L, 0, false, 0},
        {4, 32, F, A, 48, 0, S, N, 0, true, 0},
        {1, 32, F, 0, 0, 100, C, Z, 0, false, 0},
        {2, 32, F, UA, 0, 2, S, N, 0, false, 0},
    };
    char what[128];
    for (size_t i = 0; i < sizeof kinds / sizeof *kinds; i++) {
        const kind *k = &kinds[i];
        snprintf(what, sizeof what, "%d×%d-bit %s%s, %s %d, %s, compression %d%s", k->spp,
                 k->bits, k->fmt == U ? "uint" : "float",
                 k->extra == A ? " assoc" : k->extra == UA ? " unassoc" : "",
                 k->tile ? "tiles" : "strips of", k->tile ? k->tile : k->rows,
                 k->planar == S ? "planar" : "contiguous", k->comp, k->big ? ", MM" : "");
        check_kind(k, true, what);
    }
    /* Handed to the module. */
    const kind others[] = {
        {1, 8, U, 0, 0, 8, C, N, 0, false, PHOTOMETRIC_PALETTE},
        {3, 32, U, 0, 0, 8, C, N, 0, false, 0},
        {4, 8, U, UA, 0, 8, C, N, 0, false, 0},
        {1, 8, U, 0, 0, 8, C, N, 0, false, PHOTOMETRIC_MINISWHITE},
        {4, 16, F, UA, 16, 0, C, Z, PREDICTOR_FLOATINGPOINT, false, 0},
        /* libtiff's floating-point predictor, big-endian */
        {4, 16, F, UA, 16, 0, C, Z, PREDICTOR_FLOATINGPOINT, true, 0},
        {3, 32, F, 0, 0, 7, C, Z, PREDICTOR_FLOATINGPOINT, true, 0},
    };
    for (size_t i = 0; i < sizeof others / sizeof *others; i++) {
        snprintf(what, sizeof what, "module's kind %zu", i);
        if (oiio)
            check_kind(&others[i], false, what);
    }
}

/* OpenImageIO's TIFF writer's "textureformat" tag becomes the envmap. */
static void test_envmap(void)
{
    if (!oiio) {
        check_skip("OpenImageIO module not loaded: no textureformat TIFF written");
        return;
    }
    wp_image *img = NULL, *d = NULL, *m = NULL;
    wp_error err;
    if (wp_image_create(&img, 24, 144, 3, &err) != WP_OK)
        return;
    for (int y = 0; y < 144; y++)
        for (int x = 0; x < 24; x++)
            for (int c = 0; c < 3; c++)
                wp_image_pixel(img, x, y)[c] = (float)((x + y + c) % 9) * 0.125f;
    wp_meta_set(&img->meta, "envmap", "cube", &err);
    const char *path = tpath("cube.tif");
    CHECK(wp_image_write(img, path, NULL, &err) == WP_OK, "%s", err.msg);
    size_t n = 0;
    unsigned char *b = slurp(path, &n);
    if (b && read_direct(&d, b, n, &err) == WP_OK && read_module(&m, b, n, &err) == WP_OK) {
        const char *e = wp_meta_get(&d->meta, "envmap");
        CHECK(e && strcmp(e, "cube") == 0, "textureformat: envmap %s", e ? e : "(none)");
        same(d, m, "cube written by the module");
        long bad = 0;
        for (int y = 0; y < 144; y++)
            bad += memcmp(wp_image_pixel(d, 0, y), wp_image_pixel(img, 0, y), 24 * 3 * 4) != 0;
        CHECK(bad == 0, "cube written by the module: %ld rows differ", bad);
    } else
        CHECK(false, "cube.tif: %s", err.msg);
    free(b);
    wp_image_destroy(img);
    wp_image_destroy(d);
    wp_image_destroy(m);
}

/* Damaged files: WP_ERR_DATA or an image, never a crash or a hang. */
static void test_damaged(void)
{
    const kind k = {3, 16, SAMPLEFORMAT_UINT, 0, 16, 0, PLANARCONFIG_CONTIG,
                    COMPRESSION_ADOBE_DEFLATE, 0, false, 0};
    const char *path = tpath("d.tif");
    if (!write_tiff(path, &k))
        return;
    size_t n = 0;
    unsigned char *b = slurp(path, &n);
    if (!b)
        return;
    int odd = 0;
    for (size_t cut = 0; cut < n; cut += cut < 300 ? 1 : 97) {
        wp_image *img = NULL;
        wp_error err;
        wp_status s = read_direct(&img, b, cut, &err);
        odd += s != WP_OK && s != WP_ERR_DATA && s != WP_ERR_CONFIG;
        wp_image_destroy(img);
    }
    CHECK(odd == 0, "truncated: %d reads neither an image nor bad data", odd);
    /* Every 4-byte field of the header and directory set to huge values. */
    odd = 0;
    for (size_t at = 4; at + 4 <= n && at < 400; at += 2) {
        unsigned char *c = malloc(n);
        memcpy(c, b, n);
        memset(c + at, 0x7f, 4);
        wp_image *img = NULL;
        wp_error err;
        wp_status s = read_direct(&img, c, n, &err);
        odd += s != WP_OK && s != WP_ERR_DATA && s != WP_ERR_CONFIG;
        wp_image_destroy(img);
        free(c);
    }
    CHECK(odd == 0, "damaged header: %d reads neither an image nor bad data", odd);
    free(b);
}

int main(void)
{
    wp_error err;
    snprintf(scratch, sizeof scratch, "%s", "test_tiff.XXXXXX");
    if (!mkdtemp(scratch)) {
        perror("mkdtemp");
        return 1;
    }
    oiio = wp__oiio("test_tiff", &err);
    if (!oiio)
        check_skip("OpenImageIO module not loaded: no comparisons with it");
    TIFFSetWarningHandler(NULL);
    test_kinds();
    test_envmap();
    test_damaged();
    remove_scratch();
    return check_finish("test_tiff");
}
