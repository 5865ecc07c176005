/* test_png.c — the direct PNG reader and writer (libproj/io/io_png.c)
 * against the OpenImageIO module, which they replace for PNG.
 *
 * PNGs of every colour type, depth, interlacing, tRNS, gAMA/sRGB and text
 * chunk are made here with libpng itself; each is read through both paths
 * and the images must be identical: size, channels, names, alpha, type,
 * colour space, metadata and every float bit for bit. Float images with
 * samples on rounding boundaries, out of range, NaN and infinite, with and
 * without alpha, in every colour space are written through both paths and
 * the files decoded raw by libpng must hold the same integers and text;
 * the parallel encoder must give the same pixels for 1, 2 and 3 threads.
 * Damaged files (truncated at every length, bad CRCs, lying headers, a
 * decompression bomb in a text chunk) must get the module's status.
 * Without the module (not built, not found) the comparisons are skipped,
 * saying so, and the self-consistency checks still run.
 */
#define _GNU_SOURCE

#include "io/io_private.h"
#include "wp_color.h"

#include <stdint.h>
#include <string.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <png.h>
#include <zlib.h>

#include "check.h"
#include "decode_table.h"

static const wp__oiio_api *oiio;

/* ---- PNGs made by libpng --------------------------------------------- */

typedef struct buf {
    unsigned char *data;
    size_t size, cap;
} buf;

static void buf_append(buf *b, const void *d, size_t n)
{
    if (b->size + n > b->cap) {
        b->cap = (b->size + n) * 2;
        b->data = realloc(b->data, b->cap);
    }
    memcpy(b->data + b->size, d, n);
    b->size += n;
}

static void buf_write(png_structp png, png_bytep d, size_t n)
{
    buf_append(png_get_io_ptr(png), d, n);
}

static void buf_flush(png_structp png)
{
    (void)png;
}

static uint32_t rng = 12345;
static uint32_t next(void)
{
    rng = rng * 1664525u + 1013904223u;
    return rng >> 8;
}

typedef struct spec {
    int w, h, ctype, depth;
    bool interlace, trns, srgb;
    double gama;        /* file gamma (gAMA), 0: none */
    const char *text[6]; /* key, value pairs */
} spec;

/* A PNG of spec s with pseudo-random samples; a transparent colour (tRNS)
 * that occurs in the image. */
static buf make_png(const spec *s)
{
    buf b = {NULL, 0, 0};
    png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, NULL, NULL, NULL);
    png_infop info = png_create_info_struct(png);
    if (setjmp(png_jmpbuf(png))) {
        png_destroy_write_struct(&png, &info);
        free(b.data);
        b.data = NULL;
        return b;
    }
    png_set_write_fn(png, &b, buf_write, buf_flush);
    png_set_IHDR(png, info, (png_uint_32)s->w, (png_uint_32)s->h, s->depth, s->ctype,
                 s->interlace ? PNG_INTERLACE_ADAM7 : PNG_INTERLACE_NONE,
                 PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    int ch = s->ctype == 0 || s->ctype == 3 ? 1 : s->ctype == 4 ? 2 : s->ctype == 2 ? 3 : 4;
    int maxv = (1 << s->depth) - 1;
    int npal = s->ctype == 3 ? (1 << s->depth) - (s->depth > 1) : 0;
    if (s->ctype == 3) {
        png_color pal[256];
        for (int i = 0; i < npal; i++)
            pal[i] = (png_color){(png_byte)next(), (png_byte)next(), (png_byte)(i * 7)};
        png_set_PLTE(png, info, pal, npal);
        maxv = npal - 1;
    }
    if (s->trns) {
        if (s->ctype == 3) {
            png_byte a[256];
            for (int i = 0; i < npal; i++)
                a[i] = (png_byte)(i % 3 == 0 ? 0 : next());
            png_set_tRNS(png, info, a, npal, NULL);
        } else {
            png_color_16 c = {0, 1, 1 % (maxv + 1), 0, 1};
            c.gray = 1;
            png_set_tRNS(png, info, NULL, 0, &c);
        }
    }
    if (s->srgb)
        png_set_sRGB_gAMA_and_cHRM(png, info, PNG_sRGB_INTENT_PERCEPTUAL);
    else if (s->gama > 0)
        png_set_gAMA(png, info, s->gama);
    png_text t[3];
    int nt = 0;
    for (int i = 0; i < 6 && s->text[i]; i += 2, nt++)
        t[nt] = (png_text){nt == 1 ? PNG_TEXT_COMPRESSION_zTXt : PNG_TEXT_COMPRESSION_NONE,
                           (char *)s->text[i], (char *)s->text[i + 1], 0, 0, NULL, NULL};
    if (nt)
        png_set_text(png, info, t, nt);
    png_write_info(png, info);
    int bits = ch * s->depth;
    size_t rowbytes = ((size_t)s->w * (size_t)bits + 7) / 8;
    png_bytep img = calloc((size_t)s->h, rowbytes);
    png_bytep *rows = malloc((size_t)s->h * sizeof *rows);
    for (int y = 0; y < s->h; y++) {
        rows[y] = img + rowbytes * (size_t)y;
        for (int i = 0; i < s->w * ch; i++) {
            unsigned v = next() % (unsigned)(maxv + 1);
            if (i % 5 == 0)
                v = 1 % (maxv + 1); /* the transparent colour, often */
            if (s->depth == 16) {
                rows[y][2 * i] = (png_byte)(v >> 8);
                rows[y][2 * i + 1] = (png_byte)v;
            } else if (s->depth == 8) {
                rows[y][i] = (png_byte)v;
            } else {
                int per = 8 / s->depth, shift = 8 - s->depth * (1 + i % per);
                rows[y][i / per] |= (png_byte)(v << shift);
            }
        }
    }
    png_write_image(png, rows);
    png_write_end(png, info);
    png_destroy_write_struct(&png, &info);
    free(rows);
    free(img);
    return b;
}

/* ---- comparing -------------------------------------------------------- */

static bool same_image(const wp_image *a, const wp_image *b, const char *what)
{
    bool ok = true;
#define SAME(cond, ...)                                                                    \
    do {                                                                                   \
        CHECK(cond, __VA_ARGS__);                                                          \
        ok = ok && (cond);                                                                 \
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
    size_t row = (size_t)a->width * (size_t)a->channels;
    int bad = -1;
    for (int y = 0; y < a->height && bad < 0; y++)
        if (memcmp(wp_image_pixel(a, 0, y), wp_image_pixel(b, 0, y), row * sizeof(float)))
            bad = y;
    if (bad >= 0) {
        size_t i = 0;
        const float *p = wp_image_pixel(a, 0, bad), *q = wp_image_pixel(b, 0, bad);
        while (i < row && memcmp(p + i, q + i, sizeof *p) == 0)
            i++;
        SAME(bad < 0, "%s: row %d sample %zu: %.9g vs %.9g", what, bad, i, (double)p[i],
             (double)q[i]);
    }
#undef SAME
    return ok;
}

static wp_status read_direct(wp_image **out, const buf *b, wp_error *err)
{
    wp_read_options opt;
    wp_read_options_init(&opt);
    return wp__png_read(out, b->data, b->size, &opt, "direct", err);
}

static wp_status read_module(wp_image **out, const buf *b, wp_error *err)
{
    wp_read_options opt;
    wp_read_options_init(&opt);
    return oiio->read(out, b->data, b->size, "png", &opt, NULL, NULL, "module", err);
}

/* ---- reading ---------------------------------------------------------- */

static void test_read_kinds(void)
{
    static const int depths[5][5] = {{1, 2, 4, 8, 16}, {0}, {8, 16}, {1, 2, 4, 8}, {8, 16}};
    static const double gammas[] = {0, 1.0, 1 / 2.2, 1 / 1.8};
    int cases = 0;
    for (int ct = 0; ct <= 6; ct++) {
        if (ct == 1 || ct == 5)
            continue;
        const int *ds = ct == 6 ? depths[2] : depths[ct < 5 ? ct : 0];
        for (int di = 0; di < 5 && ds[di]; di++)
            for (int variant = 0; variant < 8; variant++) {
                spec s = {7 + variant, 5 + variant % 3, ct, ds[di], variant & 1,
                          (variant & 2) && (ct == 0 || ct == 2 || ct == 3), variant == 4,
                          gammas[variant % 4], {NULL}};
                if (variant == 5) {
                    s.text[0] = "textureformat", s.text[1] = "CubeFace Environment";
                    s.text[2] = "worldproj:layout", s.text[3] = "6x1";
                    s.text[4] = "Comment", s.text[5] = "ignored";
                }
                if (variant == 6) {
                    s.text[0] = "oiio:ColorSpace", s.text[1] = "ACEScg";
                    s.text[2] = "worldproj:projection", s.text[3] = "fisheye";
                }
                if (variant == 7) /* big enough for rows to matter */
                    s.w = 300, s.h = 40;
                buf b = make_png(&s);
                char what[128];
                snprintf(what, sizeof what, "colour type %d, depth %d, variant %d", ct, s.depth,
                         variant);
                CHECK(b.data != NULL, "%s: libpng did not write it", what);
                if (!b.data)
                    continue;
                wp_error e1, e2;
                wp_image *a = NULL, *m = NULL;
                wp_status s1 = read_direct(&a, &b, &e1);
                CHECK(s1 == WP_OK, "%s: %s", what, e1.msg);
                if (oiio) {
                    wp_status s2 = read_module(&m, &b, &e2);
                    CHECK(s2 == WP_OK, "%s: module: %s", what, e2.msg);
                    if (s1 == WP_OK && s2 == WP_OK)
                        same_image(a, m, what);
                }
                cases++;
                wp_image_destroy(a);
                wp_image_destroy(m);
                free(b.data);
            }
    }
    CHECK(cases >= 100, "only %d kinds of PNG read", cases);
}

/* ---- writing ---------------------------------------------------------- */

/* The raw decoded rows (no transforms), gamma and sRGB and the text
 * chunks of a PNG, as one comparable byte string. */
static buf decode_raw(const unsigned char *data, size_t size)
{
    buf out = {NULL, 0, 0};
    png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, NULL, NULL, NULL);
    png_infop info = png_create_info_struct(png);
    png_bytep row = NULL;
    FILE *f = fmemopen((void *)data, size, "rb");
    if (setjmp(png_jmpbuf(png))) {
        png_destroy_read_struct(&png, &info, NULL);
        free(row);
        free(out.data);
        fclose(f);
        out.data = NULL;
        return out;
    }
    png_init_io(png, f);
    png_read_info(png, info);
    char head[512];
    double g = 0;
    int intent = -1;
    png_get_gAMA(png, info, &g);
    png_get_sRGB(png, info, &intent);
    int n = snprintf(head, sizeof head, "%ux%u depth %d type %d gAMA %.5f sRGB %d|",
                     png_get_image_width(png, info), png_get_image_height(png, info),
                     png_get_bit_depth(png, info), png_get_color_type(png, info), g, intent);
    png_textp t;
    int nt = png_get_text(png, info, &t, NULL);
    for (int i = 0; i < nt && n < (int)sizeof head - 1; i++)
        if (strcmp(t[i].key, "XML:com.adobe.xmp") != 0) /* ours alone: check_gpano */
            n += snprintf(head + n, sizeof head - (size_t)n, "%s=%s|", t[i].key, t[i].text);
    buf_append(&out, head, strlen(head));
    size_t rb = png_get_rowbytes(png, info);
    row = malloc(rb);
    for (png_uint_32 y = 0; y < png_get_image_height(png, info); y++) {
        png_read_row(png, row, NULL);
        buf_append(&out, row, rb);
    }
    png_read_end(png, NULL);
    png_destroy_read_struct(&png, &info, NULL);
    free(row);
    fclose(f);
    return out;
}

static buf slurp_fd(int fd)
{
    buf b = {NULL, 0, 0};
    struct stat st;
    if (fstat(fd, &st) != 0)
        return b;
    b.size = b.cap = (size_t)st.st_size;
    b.data = malloc(b.size + 1);
    if (pread(fd, b.data, b.size, 0) != (ssize_t)b.size) {
        free(b.data);
        b.data = NULL;
    }
    return b;
}

static buf write_direct(const wp_image *img, wp_pixeltype type, int threads, wp_status *s,
                        wp_error *err)
{
    char name[] = "test_png.XXXXXX";
    int fd = mkstemp(name);
    unlink(name);
    wp_write_options opt;
    wp_write_options_init(&opt);
    opt.type = type;
    *s = wp__png_write(img, &opt, fd, threads, "direct", err);
    buf b = slurp_fd(fd);
    close(fd);
    return b;
}

static buf write_module(const wp_image *img, wp_pixeltype type, wp_status *s, wp_error *err)
{
    char name[] = "test_png.XXXXXX.png";
    int fd = mkstemps(name, 4);
    wp_write_options opt;
    wp_write_options_init(&opt);
    opt.type = type;
    *s = oiio->encode(img, "png", &opt, false, fd, name, "module", err);
    unlink(name);
    buf b = slurp_fd(fd);
    close(fd);
    return b;
}

/* Samples in [−0.2, 1.2], every eighth on a rounding boundary (k + ½
 * exactly after scaling), a few NaN and infinite; alpha premultiplied. */
static wp_image *make_float(int w, int h, int ch, int alpha, bool sixteen)
{
    wp_image *img = NULL;
    wp_error err;
    if (wp_image_create(&img, w, h, ch, &err) != WP_OK)
        return NULL;
    img->alpha = alpha;
    float scale = sixteen ? 65535.0f : 255.0f;
    for (int y = 0; y < h; y++)
        for (int x = 0; x < w; x++) {
            float *p = wp_image_pixel(img, x, y);
            for (int c = 0; c < ch; c++) {
                uint32_t r = next();
                float v = (float)(r % 100000) / 100000.0f * 1.4f - 0.2f;
                if (r % 8 == 0) {
                    float k = (float)(r % (unsigned)scale) + 0.5f;
                    if ((k / scale) * scale == k)
                        v = k / scale;
                }
                if (r % 97 == 0)
                    v = r % 3 == 0 ? NAN : r % 3 == 1 ? INFINITY : -INFINITY;
                p[c] = v;
            }
            if (alpha >= 0) {
                float a = p[alpha] < 0 ? 0 : p[alpha] > 1 ? 1 : p[alpha];
                p[alpha] = a;
                for (int c = 0; c < ch; c++)
                    if (c != alpha && !isnan(p[c]))
                        p[c] *= a;
            }
        }
    return img;
}

/* Removes the GPano attributes (which only the direct codec keeps). */
static void strip_gpano(wp_image *img)
{
    for (int i = img->meta.count - 1; i >= 0; i--)
        if (strncmp(img->meta.attr[i].name, "GPano:", 6) == 0) {
            char name[WP_META_NAME_SIZE];
            memcpy(name, img->meta.attr[i].name, sizeof name);
            wp_meta_remove(&img->meta, name);
        }
}

static void test_write_kinds(void)
{
    static const char *const spaces[] = {"sRGB", "linear", "gamma22", "ACEScg", "Gamma1.8"};
    if (!oiio) {
        check_skip("OpenImageIO module not loaded: direct PNG writes not compared with it");
        return;
    }
    for (int ch = 1; ch <= 4; ch++)
        for (int sixteen = 0; sixteen < 2; sixteen++)
            for (int cs = 0; cs < 5; cs++) {
                int alpha = ch == 2 ? 1 : ch == 4 ? 3 : -1;
                if (cs == 3 && ch == 4)
                    alpha = -1; /* four channels, none of them alpha */
                wp_image *img = make_float(61, 9 + cs, ch, alpha, sixteen);
                snprintf(img->colorspace, sizeof img->colorspace, "%s", spaces[cs]);
                wp_error e;
                wp_meta_set(&img->meta, "envmap", cs % 2 ? "cube" : "latlong", &e);
                wp_meta_set(&img->meta, "worldproj:layout", "6x1", &e);
                wp_meta_set(&img->meta, "worldproj:fov", "180", &e);
                wp_meta_set(&img->meta, "other", "not written", &e);
                wp_pixeltype t = sixteen ? WP_TYPE_HALF : WP_TYPE_UINT8;
                char what[96];
                snprintf(what, sizeof what, "write %d channels, %s, %s", ch,
                         sixteen ? "16 bits" : "8 bits", spaces[cs]);
                wp_status s1, s2;
                wp_error e1, e2;
                buf d = write_direct(img, t, 1, &s1, &e1);
                buf m = write_module(img, t, &s2, &e2);
                CHECK(s1 == WP_OK && s2 == WP_OK, "%s: %s / %s", what, e1.msg, e2.msg);
                buf rd = decode_raw(d.data, d.size), rm = decode_raw(m.data, m.size);
                CHECK(rd.data && rm.data, "%s: libpng cannot decode", what);
                if (rd.data && rm.data) {
                    size_t i = 0;
                    while (i < rd.size && i < rm.size && rd.data[i] == rm.data[i])
                        i++;
                    CHECK(rd.size == rm.size && i == rd.size,
                          "%s: decoded bytes differ at %zu of %zu/%zu (%.60s / %.60s)", what,
                          i, rd.size, rm.size, (char *)rd.data, (char *)rm.data);
                }
                /* Read back, each file through each path: all four equal. */
                wp_image *dd = NULL, *dm = NULL, *md = NULL, *mm = NULL;
                if (read_direct(&dd, &d, &e1) == WP_OK && read_module(&dm, &d, &e1) == WP_OK &&
                    read_direct(&md, &m, &e1) == WP_OK && read_module(&mm, &m, &e1) == WP_OK) {
                    /* The GPano XMP of a panorama: written and read by the
                     * direct codec alone (the module's writer writes none,
                     * its reader reads none). */
                    bool pano = cs % 2 == 0;
                    const char *pt = wp_meta_get(&dd->meta, "GPano:ProjectionType");
                    const char *fw = wp_meta_get(&dd->meta, "GPano:FullPanoWidthPixels");
                    CHECK(pano ? pt && !strcmp(pt, "equirectangular") && fw && !strcmp(fw, "61")
                               : !pt,
                          "%s: GPano %s, width %s", what, pt ? pt : "(none)", fw ? fw : "(none)");
                    strip_gpano(dd);
                    same_image(dd, dm, what);
                    same_image(dd, md, what);
                    same_image(dd, mm, what);
                } else
                    CHECK(0, "%s: reading back: %s", what, e1.msg);
                wp_image_destroy(dd);
                wp_image_destroy(dm);
                wp_image_destroy(md);
                wp_image_destroy(mm);
                free(rd.data);
                free(rm.data);
                free(d.data);
                free(m.data);
                wp_image_destroy(img);
            }
    wp_image *five = make_float(4, 4, 5, -1, false);
    wp_status s;
    wp_error e;
    buf b = write_direct(five, WP_TYPE_UINT8, 1, &s, &e);
    CHECK(s == WP_ERR_CANTCREATE && strstr(e.msg, "1-4 channels"), "5 channels: %d %s", s,
          e.msg);
    free(b.data);
    wp_image_destroy(five);
}

/* A file written with t threads: t strips and the adler32 as IDAT
 * chunks, decodable, and (t > 1) the pixels of *ref, the one-thread
 * file's, which t = 1 sets. Frees b. */
static void check_strips(buf b, int t, buf *ref)
{
    int idat = 0;
    for (size_t p = 8; p + 8 <= b.size;) {
        uint32_t n = (uint32_t)b.data[p] << 24 | (uint32_t)b.data[p + 1] << 16 |
                     (uint32_t)b.data[p + 2] << 8 | b.data[p + 3];
        idat += memcmp(b.data + p + 4, "IDAT", 4) == 0;
        p += 12 + (size_t)n;
    }
    CHECK(idat == t + 1, "%d threads: %d IDAT chunks (one a strip and the adler32)", t, idat);
    buf r = decode_raw(b.data, b.size);
    CHECK(r.data != NULL, "%d threads: libpng cannot decode it", t);
    if (t == 1)
        *ref = r;
    else {
        CHECK(r.data && r.size == ref->size && memcmp(r.data, ref->data, r.size) == 0,
              "%d threads: pixels differ from one thread's", t);
        free(r.data);
    }
    free(b.data);
}

/* The parallel encoder: one valid zlib stream (libpng checks the CRCs and
 * adler32) and the same pixels whatever the number of threads. */
static void test_threads(void)
{
    wp_image *img = make_float(700, 997, 4, 3, true);
    snprintf(img->colorspace, sizeof img->colorspace, "linear");
    buf ref = {NULL, 0, 0};
    for (int t = 1; t <= 3; t++) {
        wp_status s;
        wp_error e;
        buf b = write_direct(img, WP_TYPE_UINT16, t, &s, &e);
        CHECK(s == WP_OK, "%d threads: %s", t, e.msg);
        check_strips(b, t, &ref);
    }
    free(ref.data);
    wp_image_destroy(img);
}

/* ---- colour converted while decoding ---------------------------------- */

/* Reading with a decode table (read_one's path) gives what reading and
 * then wp_color_convert gives, bit for bit, for 8 and 16 bits, grey, RGB
 * and palette, sRGB and gamma files, interlaced or not; files with alpha
 * (an alpha channel or tRNS) and linear ones are left to wp_color_convert,
 * as are images too small for a table. */
static void test_decode_table(void)
{
    decode_ctx *d = calloc(1, sizeof *d);
    wp_error err;
    if (!d || wp_color_create(&d->col, NULL, &err) != WP_OK) {
        CHECK(0, "no colour configuration");
        free(d);
        return;
    }
    static const struct {
        int ctype, depth, w, h;
        bool interlace, trns;
        double gama;
        bool table; /* expected to be used */
    } cases[] = {
        {2, 8, 300, 20, false, false, 0, true},      {0, 8, 64, 17, true, false, 0, true},
        {3, 8, 100, 11, false, false, 0, true},      {2, 16, 520, 510, false, false, 0, true},
        {0, 16, 513, 512, true, false, 0, true},      {2, 8, 64, 16, false, false, 0, true},
        {2, 8, 64, 16, false, false, 1 / 1.8, true},
        {2, 8, 64, 16, false, false, 1.0, false},    {6, 8, 64, 16, false, false, 0, false},
        {4, 16, 64, 16, false, false, 0, false},     {2, 8, 64, 16, false, true, 0, false},
        {2, 8, 31, 33, false, false, 0, false},
    };
    for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++) {
        spec sp = {cases[k].w, cases[k].h, cases[k].ctype, cases[k].depth, cases[k].interlace,
                   cases[k].trns, false, cases[k].gama, {NULL}};
        if (k == 4) /* OpenImageIO's names for the other built-in spaces */
            sp.text[0] = "oiio:ColorSpace", sp.text[1] = "GammaCorrected2.2";
        if (k == 5)
            sp.text[0] = "oiio:ColorSpace", sp.text[1] = "rec709";
        buf b = make_png(&sp);
        char what[96];
        snprintf(what, sizeof what, "decode table, case %zu", k);
        wp_image *plain = NULL, *fused = NULL;
        wp_read_options opt;
        wp_read_options_init(&opt);
        CHECK(wp__png_read(&plain, b.data, b.size, &opt, "plain", &err) == WP_OK, "%s", err.msg);
        opt.decode_table = to_linear;
        opt.decode_user = d;
        d->calls = 0;
        CHECK(wp__png_read(&fused, b.data, b.size, &opt, "fused", &err) == WP_OK, "%s", err.msg);
        if (plain && fused) {
            bool alpha = plain->alpha >= 0;
            CHECK(d->calls == (alpha ? 0 : 1), "%s: %d calls", what, d->calls);
            bool used = strcmp(fused->colorspace, "linear") == 0 &&
                        strcmp(plain->colorspace, "linear") != 0;
            CHECK(used == cases[k].table, "%s: table %s", what, used ? "used" : "not used");
            /* Gamma1.8, not in the built-in configuration, is v^1.8. */
            wp_status s1 = wp_color_convert(d->col, plain, "linear", &err);
            wp_status s2 = wp_color_convert(d->col, fused, "linear", &err);
            CHECK(s1 == WP_OK && s2 == WP_OK, "%s: %s", what, err.msg);
            same_image(plain, fused, what);
        }
        wp_image_destroy(plain);
        wp_image_destroy(fused);
        free(b.data);
    }
    wp_color_destroy(d->col);
    free(d);
}

/* wp_write_options.threads reaches the encoder: one strip a thread. */
static void test_write_threads(void)
{
    wp_image *img = make_float(1000, 1200, 3, -1, false);
    snprintf(img->colorspace, sizeof img->colorspace, "sRGB");
    const char *name = "test_png_threads.png";
    buf ref = {NULL, 0, 0};
    for (int t = 1; t <= 3; t++) {
        wp_write_options opt;
        wp_write_options_init(&opt);
        opt.type = WP_TYPE_UINT8;
        opt.threads = t;
        wp_error e;
        CHECK(wp_image_write(img, name, &opt, &e) == WP_OK, "%d threads: %s", t, e.msg);
        int fd = open(name, O_RDONLY);
        buf b = fd >= 0 ? slurp_fd(fd) : (buf){NULL, 0, 0};
        if (fd >= 0)
            close(fd);
        check_strips(b, t, &ref);
    }
    unlink(name);
    free(ref.data);
    wp_image_destroy(img);
}

/* ---- damaged files ---------------------------------------------------- */

static void put32(unsigned char *p, uint32_t v)
{
    p[0] = (unsigned char)(v >> 24), p[1] = (unsigned char)(v >> 16);
    p[2] = (unsigned char)(v >> 8), p[3] = (unsigned char)v;
}

/* Both paths give the same status (and the direct one a one-line
 * message naming the file). */
static void same_status(const buf *b, const char *what, int expect)
{
    wp_error e1, e2;
    wp_image *a = NULL, *m = NULL;
    wp_status s1 = read_direct(&a, b, &e1);
    if (expect >= 0)
        CHECK((int)s1 == expect, "%s: status %d (%s), expected %d", what, s1, e1.msg, expect);
    if (s1 != WP_OK)
        CHECK(strncmp(e1.msg, "direct: ", 8) == 0 && !strchr(e1.msg, '\n'),
              "%s: message '%s'", what, e1.msg);
    if (oiio) {
        wp_status s2 = read_module(&m, b, &e2);
        CHECK(s1 == s2, "%s: status %d (%s), the module's %d (%s)", what, s1,
              s1 ? e1.msg : "", s2, s2 ? e2.msg : "");
        if (s1 == WP_OK && s2 == WP_OK)
            same_image(a, m, what);
    }
    wp_image_destroy(a);
    wp_image_destroy(m);
}

static void test_damaged(void)
{
    spec s = {40, 30, 2, 8, false, false, true, 0, {"worldproj:x", "y", NULL}};
    buf good = make_png(&s);
    char what[64];
    for (size_t n = 0; n < good.size; n += n < 120 ? 1 : 7) {
        buf cut = {good.data, n, n};
        snprintf(what, sizeof what, "truncated to %zu of %zu bytes", n, good.size);
        same_status(&cut, what, n < good.size - 12 ? WP_ERR_DATA : -1);
    }
    /* A changed byte in the image data: a CRC error. */
    buf bad = {malloc(good.size), good.size, good.size};
    memcpy(bad.data, good.data, good.size);
    unsigned char *idat = memmem(bad.data, bad.size, "IDAT", 4);
    idat[10] ^= 0x55;
    same_status(&bad, "bad IDAT CRC", WP_ERR_DATA);
    /* A changed byte in a text chunk: dropped, the image read. */
    memcpy(bad.data, good.data, good.size);
    unsigned char *text = memmem(bad.data, bad.size, "tEXt", 4);
    text[6] ^= 0x55;
    same_status(&bad, "bad tEXt CRC", WP_OK);
    /* A header claiming 60000 × 30000 pixels (valid CRC). */
    memcpy(bad.data, good.data, good.size);
    put32(bad.data + 16, 60000);
    put32(bad.data + 20, 30000);
    put32(bad.data + 29, (uint32_t)crc32(0, bad.data + 12, 17));
    same_status(&bad, "lying header", WP_ERR_DATA);
    wp_error e;
    wp_image *img = NULL;
    read_direct(&img, &bad, &e);
    CHECK(strstr(e.msg, "header claims 60000×30000 pixels"), "lying header: %s", e.msg);
    free(bad.data);
    /* A zTXt of 16 MB of zeros in 16 KB: past libpng's 8 MB limit, dropped. */
    size_t big = (size_t)16 << 20;
    unsigned char *zeros = calloc(1, big);
    uLongf zn = compressBound((uLong)big);
    unsigned char *z = malloc(zn + 16);
    memcpy(z, "worldproj:bomb\0\0", 16);
    compress2(z + 16, &zn, zeros, (uLong)big, 9);
    size_t at = 33; /* after the signature and IHDR */
    buf bomb = {malloc(good.size + zn + 28), 0, 0};
    memcpy(bomb.data, good.data, at);
    put32(bomb.data + at, (uint32_t)(zn + 16));
    memcpy(bomb.data + at + 4, "zTXt", 4);
    memcpy(bomb.data + at + 8, z, zn + 16);
    put32(bomb.data + at + 24 + zn, (uint32_t)crc32(0, bomb.data + at + 4, (uInt)(zn + 20)));
    memcpy(bomb.data + at + 28 + zn, good.data + at, good.size - at);
    bomb.size = good.size + zn + 28;
    same_status(&bomb, "zTXt bomb", WP_OK);
    free(bomb.data);
    free(z);
    free(zeros);
    free(good.data);
}

/* Real photographs from the shared data (JPEG there), made PNG by
 * oiiotool in 8 and 16 bits and read through both paths, and written
 * through both from the module's float image. */
static void test_data(void)
{
    const char *dir = check_data_dir("real photographs compared");
    if (!dir)
        return;
    if (!oiio) {
        check_skip("OpenImageIO module not loaded: no real photographs compared");
        return;
    }
    static const char *const photos[] = {"humus_bridge2/posx.jpg", "openexr/StageEnvCube.jpg"};
    int n = 0;
    for (size_t i = 0; i < sizeof photos / sizeof photos[0]; i++)
        for (int sixteen = 0; sixteen < 2; sixteen++) {
            char src[1024], cmd[2400], out[] = "test_png.XXXXXX.png";
            snprintf(src, sizeof src, "%s/%s", dir, photos[i]);
            if (access(src, R_OK) != 0)
                continue;
            int fd = mkstemps(out, 4);
            snprintf(cmd, sizeof cmd, "oiiotool '%s' %s -o '%s' >/dev/null 2>&1", src,
                     sixteen ? "-d uint16" : "", out);
            close(fd);
            int rc = system(cmd); /* it renames its own file over out */
            fd = open(out, O_RDONLY);
            buf b = slurp_fd(fd);
            close(fd);
            unlink(out);
            if (rc != 0 || !b.data || b.size < 8) {
                check_skip("oiiotool cannot make PNG files from the shared data");
                free(b.data);
                return;
            }
            same_status(&b, src, WP_OK);
            wp_image *img = NULL;
            wp_error e;
            if (read_module(&img, &b, &e) == WP_OK) {
                wp_status s1, s2;
                wp_error e1, e2;
                wp_pixeltype t = sixteen ? WP_TYPE_UINT16 : WP_TYPE_UINT8;
                buf d = write_direct(img, t, 2, &s1, &e1), m = write_module(img, t, &s2, &e2);
                buf rd = decode_raw(d.data, d.size), rm = decode_raw(m.data, m.size);
                CHECK(s1 == WP_OK && s2 == WP_OK && rd.data && rm.data && rd.size == rm.size &&
                          memcmp(rd.data, rm.data, rd.size) == 0,
                      "%s: written through both paths, the files differ", src);
                printf("%s, %d bits: %zu bytes direct (2 threads), %zu through the module\n",
                       photos[i], sixteen ? 16 : 8, d.size, m.size);
                free(rd.data), free(rm.data), free(d.data), free(m.data);
            }
            wp_image_destroy(img);
            free(b.data);
            n++;
        }
    if (!n)
        check_skip("no photographs in WORLDPROJ_DATA");
}

int main(void)
{
    wp_error err;
    oiio = wp__oiio("test_png", &err);
    if (!oiio)
        check_skip("OpenImageIO module not loaded: no comparisons with it");
    test_read_kinds();
    test_write_kinds();
    test_threads();
    test_decode_table();
    test_write_threads();
    test_damaged();
    test_data();
    return check_finish("test_png");
}
