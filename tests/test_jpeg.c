/* test_jpeg.c — the direct JPEG codec (libproj/io/io_jpeg.c) against the
 * OpenImageIO module it replaces, which stays the reference.
 *
 * JPEGs of every kind the reader handles are made here with libjpeg (gray,
 * 4:4:4, 4:2:2, 4:2:0, progressive, restart markers, optimised and
 * arithmetic coding, Adobe RGB without colour transform) plus CMYK, which
 * the module reads instead; each is read directly and through the module
 * (wp__oiio()->read), from a file and from memory, and the two images must
 * be equal in every field and bit for bit in every sample. Writing: the
 * bytes written directly must equal the module's for gray, RGB and RGBA
 * images, samples on the rounding boundaries, out of range and NaN, sRGB
 * and other colour spaces, and a pipe's bytes equal a file's; each reads
 * back within the JPEG error. Damaged files (truncated at many points,
 * bytes changed, huge claimed sizes, garbage after SOI) get the module's
 * status, nothing on standard error, and the same pixels when both read
 * them. The shared data's JPEGs are compared when WORLDPROJ_DATA names
 * their directory. First of all: none of this loads the module.
 */
#define _XOPEN_SOURCE 700

#include "io/io_private.h"
#include "wp_color.h"
#include "wp_io.h"

#include <fcntl.h>
#include <setjmp.h>
#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include <jpeglib.h>

#include "check.h"
#include "decode_table.h"
#include "scratch.h"

/* True when the module's shared object is mapped into this process. */
static int module_loaded(void)
{
    size_t n;
    unsigned char *maps = slurp("/proc/self/maps", &n);
    static const char lib[] = "worldproj-oiio";
    int found = 0;
    for (size_t i = 0; maps && !found && i + sizeof lib - 1 <= n; i++)
        found = memcmp(maps + i, lib, sizeof lib - 1) == 0;
    free(maps);
    return found;
}

/* ---- making JPEGs with libjpeg ----------------------------------------- */

typedef struct kind {
    const char *name;
    int components;           /* 1, 3 or 4 (CMYK) */
    J_COLOR_SPACE jpeg_space; /* as stored */
    int h0, v0;               /* the first component's sampling factors */
    int progressive, restart, optimize, arith, quality;
} kind;

static const kind kinds[] = {
    {"gray", 1, JCS_GRAYSCALE, 1, 1, 0, 0, 0, 0, 90},
    {"gray_prog", 1, JCS_GRAYSCALE, 1, 1, 1, 0, 0, 0, 75},
    {"444", 3, JCS_YCbCr, 1, 1, 0, 0, 0, 0, 95},
    {"422", 3, JCS_YCbCr, 2, 1, 0, 0, 0, 0, 85},
    {"420", 3, JCS_YCbCr, 2, 2, 0, 0, 0, 0, 80},
    {"440", 3, JCS_YCbCr, 1, 2, 0, 0, 0, 0, 80},
    {"420_prog", 3, JCS_YCbCr, 2, 2, 1, 0, 0, 0, 90},
    {"444_prog", 3, JCS_YCbCr, 1, 1, 1, 0, 0, 0, 70},
    {"420_restart", 3, JCS_YCbCr, 2, 2, 0, 3, 0, 0, 90},
    {"prog_restart", 3, JCS_YCbCr, 2, 2, 1, 1, 0, 0, 90},
    {"420_optimized", 3, JCS_YCbCr, 2, 2, 0, 0, 1, 0, 98},
    {"420_arith", 3, JCS_YCbCr, 2, 2, 0, 0, 0, 1, 90},
    {"rgb", 3, JCS_RGB, 1, 1, 0, 0, 0, 0, 90},
    {"cmyk", 4, JCS_CMYK, 1, 1, 0, 0, 0, 0, 90},
};

typedef struct maker_err {
    struct jpeg_error_mgr mgr;
    jmp_buf jump;
} maker_err;

static void maker_error(j_common_ptr c)
{
    longjmp(((maker_err *)c->err)->jump, 1);
}

/* Sample c of pixel (x, y): smooth gradients, an edge and noise, so that
 * every 8-bit value and sharp chroma occur. */
static unsigned char sample(int x, int y, int c, int w)
{
    unsigned v = w > 1 ? (unsigned)(x * 255 / (w - 1)) : 128u;
    if (c == 1)
        v = (unsigned)((y * 7 + x * 3) & 255);
    if (c == 2)
        v = ((x / 5 + y / 3) & 1) ? 230u : 20u;
    if (c == 3)
        v = (unsigned)((x * y) & 255);
    unsigned noise = (unsigned)(x * 2654435761u ^ y * 40503u) >> 27;
    return (unsigned char)(v > 240 ? v - noise : v + noise);
}

/* An XMP packet make_jpeg puts in an APP1 segment when set. */
static const char *make_xmp;

/* A w × h JPEG of kind k in memory (free() it), or NULL. */
static unsigned char *make_jpeg(const kind *k, int w, int h, unsigned long *size)
{
    struct jpeg_compress_struct ci;
    maker_err e;
    unsigned char *volatile out = NULL;
    unsigned char *volatile row = malloc((size_t)w * (size_t)k->components);
    ci.err = jpeg_std_error(&e.mgr);
    e.mgr.error_exit = maker_error;
    if (!row || setjmp(e.jump)) {
        jpeg_destroy_compress(&ci);
        free(row);
        free(out);
        return NULL;
    }
    jpeg_create_compress(&ci);
    unsigned char *o = NULL;
    *size = 0;
    jpeg_mem_dest(&ci, &o, size);
    ci.image_width = (JDIMENSION)w;
    ci.image_height = (JDIMENSION)h;
    ci.input_components = k->components;
    ci.in_color_space = k->components == 1   ? JCS_GRAYSCALE
                        : k->components == 4 ? JCS_CMYK
                                             : JCS_RGB;
    jpeg_set_defaults(&ci);
    jpeg_set_colorspace(&ci, k->jpeg_space);
    jpeg_set_quality(&ci, k->quality, TRUE);
    ci.comp_info[0].h_samp_factor = k->h0;
    ci.comp_info[0].v_samp_factor = k->v0;
    ci.restart_in_rows = k->restart;
    ci.optimize_coding = (boolean)k->optimize;
    ci.arith_code = (boolean)k->arith;
    if (k->progressive)
        jpeg_simple_progression(&ci);
    jpeg_start_compress(&ci, TRUE);
    if (make_xmp) {
        static char seg[4096];
        size_t hl = sizeof WP__XMP_JPEG_HEADER, xl = strlen(make_xmp);
        memcpy(seg, WP__XMP_JPEG_HEADER, hl);
        memcpy(seg + hl, make_xmp, xl < sizeof seg - hl ? xl : sizeof seg - hl);
        jpeg_write_marker(&ci, JPEG_APP0 + 1, (const JOCTET *)seg, (unsigned)(hl + xl));
    }
    while (ci.next_scanline < ci.image_height) {
        int y = (int)ci.next_scanline;
        for (int x = 0; x < w; x++)
            for (int c = 0; c < k->components; c++)
                row[x * k->components + c] = sample(x, y, c, w);
        JSAMPROW r = row;
        jpeg_write_scanlines(&ci, &r, 1);
    }
    jpeg_finish_compress(&ci);
    jpeg_destroy_compress(&ci);
    free(row);
    out = o;
    return out;
}

/* ---- comparing with the module ----------------------------------------- */

static const wp__oiio_api *module(void)
{
    wp_error err;
    const wp__oiio_api *m = wp__oiio("test_jpeg", &err);
    CHECK(m != NULL, "%s", err.msg);
    return m;
}

/* Equal in every field the readers fill, and bit for bit. */
static void check_same(const wp_image *a, const wp_image *b, const char *what)
{
    CHECK(a->width == b->width && a->height == b->height && a->channels == b->channels,
          "%s: %d×%d×%d directly, %d×%d×%d by the module", what, a->width, a->height, a->channels,
          b->width, b->height, b->channels);
    if (a->width != b->width || a->height != b->height || a->channels != b->channels)
        return;
    CHECK(a->type == b->type && a->alpha == b->alpha && strcmp(a->colorspace, b->colorspace) == 0,
          "%s: type %s/%s, alpha %d/%d, colour space %s/%s", what, wp_pixeltype_name(a->type),
          wp_pixeltype_name(b->type), a->alpha, b->alpha, a->colorspace, b->colorspace);
    for (int c = 0; c < a->channels; c++)
        CHECK(strcmp(a->chname[c], b->chname[c]) == 0, "%s: channel %d named %s/%s", what, c,
              a->chname[c], b->chname[c]);
    CHECK(a->meta.count == b->meta.count, "%s: %d/%d metadata attributes", what, a->meta.count,
          b->meta.count);
    CHECK(a->border == b->border, "%s: border %d/%d", what, a->border, b->border);
    long bad = 0;
    int bx = -1, by = -1, bc = -1;
    size_t row = (size_t)a->width * (size_t)a->channels;
    for (int y = 0; y < a->height; y++)
        if (memcmp(wp_image_pixel(a, 0, y), wp_image_pixel(b, 0, y), row * sizeof(float))) {
            for (int x = 0; x < a->width; x++)
                for (int c = 0; c < a->channels; c++)
                    if (memcmp(&wp_image_pixel(a, x, y)[c], &wp_image_pixel(b, x, y)[c],
                               sizeof(float)) != 0 &&
                        bad++ == 0) {
                        bx = x;
                        by = y;
                        bc = c;
                    }
        }
    CHECK(bad == 0, "%s: %ld samples differ, the first at (%d, %d) channel %d: %.9g vs %.9g", what,
          bad, bx, by, bc, bad ? wp_image_pixel(a, bx, by)[bc] : 0.0,
          bad ? wp_image_pixel(b, bx, by)[bc] : 0.0);
}

/* Reads path (or its bytes) both ways; the statuses must agree and, when
 * both read it, the images. Returns the status. */
static wp_status compare_read(const char *path, const char *what)
{
    const wp__oiio_api *m = module();
    if (!m)
        return WP_ERR_CONFIG;
    wp_read_options ro;
    wp_read_options_init(&ro);
    size_t n;
    unsigned char *data = slurp(path, &n);
    wp_image *a = NULL, *b = NULL;
    wp_error ea, eb;
    wp_status sa = wp_image_read(&a, path, NULL, &ea);
    wp_status sb = m->read(&b, data, data ? n : 0, "jpeg", &ro, NULL, NULL, path, &eb);
    CHECK(sa == sb, "%s: status %d directly (%s), %d by the module (%s)", what, sa,
          sa ? ea.msg : "", sb, sb ? eb.msg : "");
    CHECK((a == NULL) == (sa != WP_OK), "%s: status %d with image %p", what, sa, (void *)a);
    if (sa == WP_OK && sb == WP_OK)
        check_same(a, b, what);
    wp_image_destroy(b);
    /* The same bytes in memory (standard input's path) read directly give
     * the file's status and image (the module is not asked again: each of
     * its reads allocates and fills tens of megabytes under meson's
     * MALLOC_PERTURB_, which made this test take minutes). */
    if (data && n > 0) {
        char mwhat[300];
        snprintf(mwhat, sizeof mwhat, "%s in memory", what);
        wp_image *c = NULL;
        wp_status sc = wp_image_read_memory(&c, data, n, "mem", NULL, &eb);
        CHECK(sc == sa, "%s: status %d (%s), from the file %d", mwhat, sc, sc ? eb.msg : "", sa);
        if (sc == WP_OK && sa == WP_OK)
            check_same(c, a, mwhat);
        wp_image_destroy(c);
    }
    wp_image_destroy(a);
    free(data);
    return sa;
}

/* ---- colour converted while decoding ----------------------------------- */

/* Reading with a decode table (read_one's path) gives what reading and
 * then converting gives, bit for bit: gray and colour, baseline and
 * progressive; a small image is left to wp_color_convert, a CMYK file
 * (the module's) is not offered the table, and a damaged file fails the
 * same way with it as without, leaving no image. */
static void test_decode_table(void)
{
    static decode_ctx d; /* 768 KiB: not on the stack */
    wp_error err;
    if (wp_color_create(&d.col, NULL, &err) != WP_OK) {
        CHECK(0, "no colour configuration: %s", err.msg);
        return;
    }
    static const char *const names[] = {"gray", "gray_prog", "420", "420_prog", "rgb", "cmyk"};
    for (size_t i = 0; i < sizeof kinds / sizeof kinds[0]; i++) {
        bool chosen = false;
        for (size_t j = 0; j < sizeof names / sizeof names[0]; j++)
            chosen = chosen || strcmp(kinds[i].name, names[j]) == 0;
        if (!chosen)
            continue;
        for (int small = 0; small < 2; small++) {
            int w = small ? 20 : 97, h = small ? 20 : 61;
            unsigned long n = 0;
            unsigned char *data = make_jpeg(&kinds[i], w, h, &n);
            char what[96];
            snprintf(what, sizeof what, "decode table, %s %d×%d", kinds[i].name, w, h);
            CHECK(data != NULL, "%s: not made", what);
            if (!data)
                continue;
            wp_read_options ro;
            wp_read_options_init(&ro);
            wp_image *plain = NULL, *fused = NULL;
            CHECK(wp__jpeg_read(&plain, data, n, &ro, "plain", &err) == WP_OK, "%s: %s", what,
                  err.msg);
            ro.decode_table = to_linear;
            ro.decode_user = &d;
            d.calls = 0;
            CHECK(wp__jpeg_read(&fused, data, n, &ro, "fused", &err) == WP_OK, "%s: %s", what,
                  err.msg);
            bool cmyk = kinds[i].components == 4;
            CHECK(d.calls == (cmyk ? 0 : 1), "%s: %d calls", what, d.calls);
            if (plain && fused) {
                bool used = strcmp(fused->colorspace, "linear") == 0;
                CHECK(used == (!cmyk && !small), "%s: table %s", what, used ? "used" : "not used");
                CHECK(wp_color_convert(d.col, plain, "linear", &err) == WP_OK, "%s", err.msg);
                CHECK(wp_color_convert(d.col, fused, "linear", &err) == WP_OK, "%s", err.msg);
                check_same(plain, fused, what);
            }
            wp_image_destroy(plain);
            wp_image_destroy(fused);
            if (!small && !cmyk)
                for (unsigned long cut = n / 3; cut < n; cut += n / 3) {
                    wp_image *a = NULL, *b = NULL;
                    wp_error ea, eb;
                    ro.decode_table = NULL;
                    wp_status sa = wp__jpeg_read(&a, data, cut, &ro, "cut", &ea);
                    ro.decode_table = to_linear;
                    wp_status sb = wp__jpeg_read(&b, data, cut, &ro, "cut", &eb);
                    CHECK(sa != WP_OK && sa == sb && !a && !b &&
                              strcmp(ea.msg, eb.msg) == 0,
                          "%s cut at %lu: %d (%s) without the table, %d (%s) with", what, cut,
                          sa, ea.msg, sb, eb.msg);
                    wp_image_destroy(a);
                    wp_image_destroy(b);
                }
            free(data);
        }
    }
    wp_color_destroy(d.col);
}

/* ---- the module stays unloaded ----------------------------------------- */

static void test_no_module(void)
{
    wp_error err;
    CHECK(!module_loaded(), "the module is loaded before any I/O");
    CHECK(wp_io_output_type("x.jpg", NULL, WP_TYPE_FLOAT) == WP_TYPE_UINT8, "JPEG output type");
    CHECK(wp_io_output_type("-", "jpeg", WP_TYPE_HALF) == WP_TYPE_UINT8, "JPEG pipe output type");
    CHECK(wp_io_can_write("x.JPG") && wp_io_can_write("a/b.jpeg"), "JPEG can be written");
    unsigned long n = 0;
    unsigned char *j = make_jpeg(&kinds[4], 40, 24, &n);
    CHECK(j && spit(tpath("first.jpg"), j, n) == 0, "made first.jpg");
    free(j);
    wp_image *img = NULL;
    CHECK(wp_image_read(&img, tpath("first.jpg"), NULL, &err) == WP_OK, "%s", err.msg);
    CHECK(img && wp_image_write(img, tpath("first_out.jpg"), NULL, &err) == WP_OK, "%s", err.msg);
    wp_image_destroy(img);
    CHECK(!module_loaded(), "reading and writing a JPEG loaded the module");
    /* The check can fail: loading the module is seen. */
    wp__oiio("test_jpeg", NULL);
    CHECK(module_loaded(), "the module is loaded but not seen in /proc/self/maps");
}

/* ---- reading ----------------------------------------------------------- */

/* The XMP packet of a JPEG that only the module decodes (CMYK): its GPano
 * fields and worldproj's tags read as from any other JPEG. */
static void test_module_xmp(void)
{
    make_xmp = "<x:xmpmeta xmlns:x=\"adobe:ns:meta/\"><rdf:RDF "
               "xmlns:rdf=\"http://www.w3.org/1999/02/22-rdf-syntax-ns#\">"
               "<rdf:Description rdf:about=\"\" "
               "xmlns:GPano=\"http://ns.google.com/photos/1.0/panorama/\" "
               "xmlns:worldproj=\"" WP__XMP_NS "\" "
               "GPano:ProjectionType=\"equirectangular\" GPano:PoseHeadingDegrees=\"40\" "
               "worldproj:scene=\"cmyk\"/></rdf:RDF></x:xmpmeta>";
    for (int k = 12; k <= 13; k++) { /* rgb directly, cmyk by the module */
        unsigned long n = 0;
        unsigned char *j = make_jpeg(&kinds[k], 32, 16, &n);
        char name[32];
        snprintf(name, sizeof name, "xmp_%s.jpg", kinds[k].name);
        CHECK(j && spit(tpath(name), j, n) == 0, "made %s", name);
        free(j);
        wp_image *img = NULL;
        wp_error err;
        CHECK(wp_image_read(&img, tpath(name), NULL, &err) == WP_OK, "%s: %s", name, err.msg);
        const char *pt = img ? wp_meta_get(&img->meta, "GPano:ProjectionType") : NULL;
        const char *ph = img ? wp_meta_get(&img->meta, "GPano:PoseHeadingDegrees") : NULL;
        const char *sc = img ? wp_meta_get(&img->meta, "worldproj:scene") : NULL;
        CHECK(pt && !strcmp(pt, "equirectangular") && ph && !strcmp(ph, "40") && sc &&
                  !strcmp(sc, "cmyk"),
              "%s: XMP read as %s, %s, %s", name, pt ? pt : "-", ph ? ph : "-", sc ? sc : "-");
        wp_image_destroy(img);
    }
    make_xmp = NULL;
}

static void test_kinds(void)
{
    /* Odd sizes: partial MCUs at the right and bottom edges. */
    static const int sizes[][2] = {{64, 48}, {37, 21}, {1, 1}, {300, 17}};
    for (size_t i = 0; i < sizeof kinds / sizeof kinds[0]; i++)
        for (size_t s = 0; s < sizeof sizes / sizeof sizes[0]; s++) {
            const kind *k = &kinds[i];
            unsigned long n = 0;
            unsigned char *j = make_jpeg(k, sizes[s][0], sizes[s][1], &n);
            char name[64], what[96];
            snprintf(name, sizeof name, "%s_%dx%d.jpg", k->name, sizes[s][0], sizes[s][1]);
            snprintf(what, sizeof what, "%s %d×%d", k->name, sizes[s][0], sizes[s][1]);
            CHECK(j && spit(tpath(name), j, n) == 0, "making %s", name);
            free(j);
            wp_status st = compare_read(tpath(name), what);
            CHECK(st == WP_OK, "%s: status %d", what, st);
        }
    /* What kind of image the reader gives. */
    wp_image *img = NULL;
    wp_error err;
    if (wp_image_read(&img, tpath("gray_64x48.jpg"), NULL, &err) == WP_OK)
        CHECK(img->channels == 1 && strcmp(img->chname[0], "Y") == 0 &&
                  img->type == WP_TYPE_UINT8 && strcmp(img->colorspace, "sRGB") == 0 &&
                  img->border == WP_IMAGE_PAD,
              "gray: %d channels named %s, type %s, colour space %s, border %d", img->channels,
              img->chname[0], wp_pixeltype_name(img->type), img->colorspace, img->border);
    else
        CHECK(0, "%s", err.msg);
    wp_image_destroy(img);
}

/* ---- writing ----------------------------------------------------------- */

/* Writes img directly and through the module with a compression option
 * (NULL for none); the bytes must be equal. Returns the direct file's
 * name. */
static const char *compare_write_with(const wp_image *img, const char *base,
                                      const char *compression)
{
    const wp__oiio_api *m = module();
    static char direct[300];
    char modname[300], what[96];
    snprintf(direct, sizeof direct, "%s", tpath(base));
    snprintf(modname, sizeof modname, "%s.module.jpg", tpath(base));
    wp_write_options wo;
    wp_write_options_init(&wo);
    wo.compression = compression;
    wp_error err;
    CHECK(wp_image_write(img, direct, &wo, &err) == WP_OK, "%s: %s", base, err.msg);
    if (!m)
        return direct;
    int fd = open(modname, O_WRONLY | O_CREAT | O_TRUNC, 0644);
    CHECK(fd >= 0 && m->encode(img, modname, &wo, false, fd, modname, modname, &err) == WP_OK,
          "%s by the module: %s", base, err.msg);
    if (fd >= 0)
        close(fd);
    size_t na, nb;
    unsigned char *a = slurp(direct, &na), *b = slurp(modname, &nb);
    snprintf(what, sizeof what, "%s: bytes written", base);
    CHECK(a && b && na == nb && memcmp(a, b, na) == 0,
          "%s: %zu bytes directly, %zu by the module%s", what, na, nb,
          a && b && na == nb ? ", different" : "");
    /* A pipe gets the same bytes. */
    fd = open(tpath("pipe.jpg"), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    CHECK(fd >= 0 && wp__jpeg_write(img, &wo, true, fd, "pipe", &err) == WP_OK, "pipe: %s",
          err.msg);
    if (fd >= 0)
        close(fd);
    size_t np;
    unsigned char *p = slurp(tpath("pipe.jpg"), &np);
    CHECK(a && p && np == na && memcmp(a, p, na) == 0, "%s: a pipe's %zu bytes differ", base, np);
    free(a);
    free(b);
    free(p);
    return direct;
}

static const char *compare_write(const wp_image *img, const char *base)
{
    return compare_write_with(img, base, NULL);
}

/* make_image or (smooth) make_smooth as an 8-bit sRGB image. */
static wp_image *pattern(int w, int h, int ch, int smooth)
{
    wp_image *img = smooth ? make_smooth(w, h, ch) : make_image(w, h, ch, 0);
    if (img) {
        snprintf(img->colorspace, sizeof img->colorspace, "sRGB");
        img->type = WP_TYPE_UINT8;
    }
    return img;
}

/* Largest difference between an image and what the module reads back. */
static double readback_error(const wp_image *img, const char *path)
{
    const wp__oiio_api *m = module();
    wp_read_options ro;
    wp_read_options_init(&ro);
    wp_image *b = NULL;
    wp_error err;
    size_t n;
    unsigned char *data = slurp(path, &n);
    wp_status s = m && data ? m->read(&b, data, n, "jpeg", &ro, NULL, NULL, path, &err)
                            : WP_ERR_NOINPUT;
    free(data);
    if (s != WP_OK) {
        CHECK(0, "%s: the module cannot read it back", path);
        return 1e9;
    }
    int keep = img->channels == 4 ? 3 : img->channels;
    double worst = b->channels == keep ? 0 : 1e9;
    for (int y = 0; y < img->height && worst < 1e9; y++)
        for (int x = 0; x < img->width; x++)
            for (int c = 0; c < keep; c++) {
                double d = fabs(wp_image_pixel(img, x, y)[c] - wp_image_pixel(b, x, y)[c]);
                worst = d > worst ? d : worst;
            }
    wp_image_destroy(b);
    return worst;
}

static void test_write(void)
{
    static const int chans[] = {1, 3, 4};
    for (int i = 0; i < 3; i++) {
        wp_image *img = pattern(67, 45, chans[i], 0);
        if (!img)
            continue;
        if (chans[i] == 4)
            for (int y = 0; y < img->height; y++)
                for (int x = 0; x < img->width; x++)
                    wp_image_pixel(img, x, y)[3] = (float)((x + y) % 5) / 4.0f;
        char name[64];
        snprintf(name, sizeof name, "w%d.jpg", chans[i]);
        compare_write(img, name);
        snprintf(img->colorspace, sizeof img->colorspace, "linear");
        snprintf(name, sizeof name, "w%d_linear.jpg", chans[i]);
        compare_write(img, name);
        wp_image_destroy(img);
        /* Quality 98 of a smooth image, 4:2:0 chroma included: measured
         * 0.0045 for gray, 0.0085 and 0.0099 for colour. */
        img = pattern(67, 45, chans[i], 1);
        snprintf(name, sizeof name, "smooth%d.jpg", chans[i]);
        double e = img ? readback_error(img, compare_write(img, name)) : 1;
        CHECK(e < (chans[i] == 1 ? 0.006 : 0.013), "%s: read back %.4f from the image", name, e);
        wp_image_destroy(img);
    }
    /* Samples where rounding matters: k/255 ± an ulp, (k + ½)/255 and its
     * neighbours, out of range, infinite and NaN. */
    wp_image *img = pattern(256, 24, 3, 0);
    if (img) {
        for (int y = 0; y < img->height; y++)
            for (int x = 0; x < 256; x++)
                for (int c = 0; c < 3; c++) {
                    float k = (float)x, v;
                    switch ((y + c) % 8) {
                    case 0: v = (k + 0.5f) / 255.0f; break;
                    case 1: v = nextafterf((k + 0.5f) / 255.0f, 0.0f); break;
                    case 2: v = nextafterf((k + 0.5f) / 255.0f, 1.0f); break;
                    case 3: v = k / 255.0f; break;
                    case 4: v = (k - 300.0f) / 255.0f; break;
                    case 5: v = (k + 255.0f) / 255.0f; break;
                    case 6: v = x % 3 == 0 ? NAN : x % 3 == 1 ? INFINITY : -INFINITY; break;
                    default: v = (k + 0.4999f) / 255.0f; break;
                    }
                    wp_image_pixel(img, x, y)[c] = v;
                }
        compare_write(img, "rounding.jpg");
        wp_image_destroy(img);
    }
    /* Gray rows through every value, at the rounding boundaries. */
    img = pattern(510, 16, 1, 0);
    if (img) {
        for (int y = 0; y < img->height; y++)
            for (int x = 0; x < 510; x++)
                wp_image_pixel(img, x, y)[0] =
                    y % 2 ? (float)x / 510.0f : nextafterf((float)x / 510.0f, 1.0f);
        compare_write(img, "rounding_gray.jpg");
        wp_image_destroy(img);
    }
    /* Quality from the compression option as OpenImageIO takes it: N of
     * "jpeg:N", clamped (none is 1); other names ignored. */
    static const char *const comps[] = {"jpeg:50",  "JPEG:10", "jpeg:0",  "jpeg:150",
                                        "jpeg:",    "jpeg:x",  "jpeg",    "zip",
                                        "jpeg:75x", "jpeg:-5", "jpeg: 60"};
    img = pattern(67, 45, 3, 0);
    for (size_t i = 0; img && i < sizeof comps / sizeof comps[0]; i++) {
        char name[64];
        snprintf(name, sizeof name, "compression%zu.jpg", i);
        compare_write_with(img, name, comps[i]);
    }
    wp_image_destroy(img);
    /* What JPEG cannot hold is refused before anything is written. */
    wp_error err;
    img = pattern(8, 8, 2, 0);
    CHECK(img && wp_image_write(img, tpath("two.jpg"), NULL, &err) == WP_ERR_CANTCREATE,
          "2 channels into JPEG");
    CHECK(access(tpath("two.jpg"), F_OK) != 0, "a refused JPEG left a file");
    wp_image_destroy(img);
}

/* ---- damaged and hostile files ------------------------------------------ */

/* Runs the comparison with standard error sent to a file, which must stay
 * empty: libjpeg's warnings and errors are not printed. */
static wp_status quiet_compare(const char *path, const char *what)
{
    fflush(stderr);
    int saved = dup(2);
    int f = open(tpath("stderr.txt"), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (saved < 0 || f < 0)
        return compare_read(path, what);
    /* Only the direct read runs with standard error redirected, so that
     * the comparison's failures are seen. */
    dup2(f, 2);
    close(f);
    wp_image *img = NULL;
    wp_error err;
    wp_status s = wp_image_read(&img, path, NULL, &err);
    wp_image_destroy(img);
    fflush(stderr);
    dup2(saved, 2);
    close(saved);
    struct stat st;
    CHECK(stat(tpath("stderr.txt"), &st) == 0 && st.st_size == 0,
          "%s: %lld bytes on standard error", what, (long long)st.st_size);
    wp_status c = compare_read(path, what);
    CHECK(c == s, "%s: status %d, then %d", what, s, c);
    return s;
}

static void test_damaged(void)
{
    unsigned long n = 0;
    unsigned char *j = make_jpeg(&kinds[4], 96, 64, &n);
    unsigned long np = 0;
    unsigned char *jp = make_jpeg(&kinds[6], 96, 64, &np);
    if (!j || !jp) {
        CHECK(0, "making the JPEGs to damage");
        free(j);
        free(jp);
        return;
    }
    int refused = 0, cases = 0;
    for (int prog = 0; prog < 2; prog++) {
        const unsigned char *src = prog ? jp : j;
        unsigned long len = prog ? np : n;
        /* Truncated anywhere: in the header, the data, the end marker. */
        unsigned long cuts[] = {1,   2,       3,       4,           20,      100,     200,
                                400, len / 3, len / 2, len * 4 / 5, len - 3, len - 2, len - 1};
        for (size_t c = 0; c < sizeof cuts / sizeof cuts[0]; c++) {
            if (cuts[c] >= len)
                continue;
            char name[64], what[96];
            snprintf(name, sizeof name, "cut%d_%lu.jpg", prog, cuts[c]);
            snprintf(what, sizeof what, "%s cut at %lu of %lu", prog ? "progressive" : "baseline",
                     cuts[c], len);
            spit(tpath(name), src, cuts[c]);
            refused += quiet_compare(tpath(name), what) != WP_OK;
            cases++;
        }
        /* Bytes changed in the header and in the data; bytes added before
         * the end marker. */
        unsigned char *b = malloc(len + 300);
        for (int k = 0; b && k < 40; k++) {
            memcpy(b, src, len);
            unsigned long at =
                k < 20 ? (unsigned long)(k * 37 % 600) % len : (unsigned long)(k * 7919) % len;
            b[at] = (unsigned char)(b[at] ^ (0x5a + k));
            if (k % 3 == 0 && at + 1 < len)
                b[at + 1] = 0xff;
            char name[64], what[96];
            snprintf(name, sizeof name, "flip%d_%d.jpg", prog, k);
            snprintf(what, sizeof what, "%s, byte %lu changed", prog ? "progressive" : "baseline",
                     at);
            spit(tpath(name), b, len);
            refused += quiet_compare(tpath(name), what) != WP_OK;
            cases++;
        }
        if (b) {
            memcpy(b, src, len - 2);
            memset(b + len - 2, 0x33, 200);
            memcpy(b + len + 198, "\xff\xd9", 2);
            spit(tpath("tail.jpg"), b, len + 200);
            quiet_compare(tpath("tail.jpg"), "200 bytes before the end marker");
            memcpy(b, src, len);
            memset(b + len, 0x33, 200);
            spit(tpath("after.jpg"), b, len + 200);
            CHECK(quiet_compare(tpath("after.jpg"), "200 bytes after the end marker") == WP_OK,
                  "bytes after the end marker refused");
            /* Garbage straight after SOI. */
            memcpy(b, "\xff\xd8\xff", 3);
            for (int i = 3; i < 300; i++)
                b[i] = (unsigned char)(i * 73);
            spit(tpath("garbage.jpg"), b, 300);
            CHECK(quiet_compare(tpath("garbage.jpg"), "garbage after SOI") == WP_ERR_DATA,
                  "garbage after SOI read");
        }
        free(b);
    }
    CHECK(refused > 10, "only %d of %d damaged files refused", refused, cases);
    free(j);
    free(jp);
}

/* A frame header claiming w × h over a few hundred bytes (progressive when
 * sof is 0xc2): refused as damaged before allocating. Not compared with
 * the module, which checks the header only after libjpeg has allocated a
 * progressive file's coefficients (3.6 GB for 60000 × 30000: harmless
 * while untouched, minutes under MALLOC_PERTURB_). */
static void test_forged(void)
{
    static const int sizes[][2] = {{60000, 30000}, {65535, 65535}, {40000, 20000}, {5000, 5000}};
    for (int p = 0; p < 2; p++)
        for (size_t i = 0; i < sizeof sizes / sizeof sizes[0]; i++) {
            unsigned char b[2400] = {0xff, 0xd8};
            size_t n = 2;
            unsigned char dqt[] = {0xff, 0xdb, 0, 67, 0};
            memcpy(b + n, dqt, sizeof dqt);
            n += sizeof dqt;
            memset(b + n, 1, 64);
            n += 64;
            int w = sizes[i][0], h = sizes[i][1];
            unsigned char sof[] = {0xff,
                                   (unsigned char)(p ? 0xc2 : 0xc0),
                                   0,
                                   11,
                                   8,
                                   (unsigned char)(h >> 8),
                                   (unsigned char)h,
                                   (unsigned char)(w >> 8),
                                   (unsigned char)w,
                                   1,
                                   1,
                                   0x11,
                                   0};
            memcpy(b + n, sof, sizeof sof);
            n += sizeof sof;
            unsigned char sos[] = {0xff, 0xda, 0, 8, 1, 1, 0, 0, 0x3f, 0};
            memcpy(b + n, sos, sizeof sos);
            n += sizeof sos;
            n += 2048;
            b[n++] = 0xff;
            b[n++] = 0xd9;
            char name[64], what[96];
            snprintf(name, sizeof name, "forged%d_%zu.jpg", p, i);
            snprintf(what, sizeof what, "%s header claiming %d×%d", p ? "progressive" : "baseline",
                     w, h);
            spit(tpath(name), b, n);
            wp_image *img = NULL;
            wp_error err;
            wp_status s = wp_image_read(&img, tpath(name), NULL, &err);
            CHECK(s == WP_ERR_DATA && !img, "%s: status %d (%s)", what, s, err.msg);
            CHECK(s != WP_ERR_DATA || strstr(err.msg, "header claims") ||
                      strstr(err.msg, "Maximum supported image dimension"),
                  "%s: refused for something else: %s", what, err.msg);
            wp_image_destroy(img);
        }
}

/* ---- shared data -------------------------------------------------------- */

static void test_data(void)
{
    const char *dir = check_data_dir("shared JPEG checks");
    if (!dir)
        return;
    static const char *const files[] = {
        "pannellum/examplepano.jpg",    "openexr/StageEnvLatLong.jpg",
        "openexr/StageEnvCube.jpg",     "skycam/image_20250706152130.jpg",
        "domemaster3d/fulldome_2K.jpg", "humus_bridge2/posx.jpg",
    };
    for (size_t i = 0; i < sizeof files / sizeof files[0]; i++) {
        char path[1024];
        struct stat st;
        snprintf(path, sizeof path, "%s/%s", dir, files[i]);
        if (stat(path, &st) != 0) {
            printf("SKIP: %s is not in WORLDPROJ_DATA\n", files[i]);
            continue;
        }
        CHECK(compare_read(path, files[i]) == WP_OK, "%s not read", files[i]);
    }
}

int main(void)
{
    snprintf(scratch, sizeof scratch, "test_jpeg.XXXXXX");
    if (!mkdtemp(scratch)) {
        perror("mkdtemp");
        return 1;
    }
    test_no_module();
    test_kinds();
    test_module_xmp();
    test_decode_table();
    test_write();
    test_damaged();
    test_forged();
    test_data();
    if (!check_failures)
        remove_scratch();
    else
        fprintf(stderr, "files kept in %s\n", scratch);
    return check_finish("test_jpeg");
}
