/* test_color.c — unit tests of the colour module with real OpenColorIO.
 *
 * The built-in configuration is checked against the transfer functions'
 * published values (sRGB's IEC 61966-2-1 curve, BT.709's OETF, a 2.2
 * power), round trips through every space, alpha and extra channels left
 * alone, associated alpha honoured, names resolved the way OpenImageIO
 * reports them, and configuration errors: an unknown space, a missing or
 * broken $OCIO, and a user configuration's scene_linear role.
 */
#include "wp_color.h"

#include <stdbool.h>
#include <string.h>
#include <unistd.h>

#include "check.h"

/* sRGB decoding, from the standard's formula. */
static double srgb_to_linear(double v)
{
    return v <= 0.04045 ? v / 12.92 : pow((v + 0.055) / 1.055, 2.4);
}

/* BT.709 OETF inverted. */
static double rec709_to_linear(double v)
{
    return v < 0.081 ? v / 4.5 : pow((v + 0.099) / 1.099, 1 / 0.45);
}

static wp_image *ramp(int w, int ch, const char *space)
{
    wp_image *img = NULL;
    wp_error err;
    if (wp_image_create(&img, w, 1, ch, &err) != WP_OK)
        return NULL;
    for (int x = 0; x < w; x++)
        for (int c = 0; c < ch; c++)
            wp_image_pixel(img, x, 0)[c] =
                (float)fmod((double)x / (w - 1) + 0.13 * c, 1.0000001);
    snprintf(img->colorspace, sizeof img->colorspace, "%s", space);
    return img;
}

static void test_known_values(wp_color *col)
{
    wp_error err;
    static const float in[] = {0.0f, 0.04045f, 0.5f, 1.0f, 0.25f, 0.75f};
    static const double srgb_expect[] = {0.0, 0.0031308, 0.214041, 1.0};
    wp_image *img = NULL;
    wp_image_create(&img, 6, 1, 3, &err);
    for (int x = 0; x < 6; x++)
        for (int c = 0; c < 3; c++)
            wp_image_pixel(img, x, 0)[c] = in[x];
    snprintf(img->colorspace, sizeof img->colorspace, "sRGB");
    CHECK(wp_color_convert(col, img, "linear", &err) == WP_OK, "%s", err.msg);
    CHECK(strcmp(img->colorspace, "linear") == 0, "colour space now %s",
          img->colorspace);
    for (int x = 0; x < 6; x++)
        for (int c = 0; c < 3; c++) {
            double want = x < 4 ? srgb_expect[x] : srgb_to_linear(in[x]);
            char what[64];
            snprintf(what, sizeof what, "sRGB %g channel %d", in[x], c);
            CHECK_NEAR(wp_image_pixel(img, x, 0)[c], want, 2e-6, what);
        }
    wp_image_destroy(img);

    /* rec709 and gamma22 against their formulas, on a ramp. */
    static const char *const spaces[2] = {"rec709", "gamma22"};
    for (int s = 0; s < 2; s++) {
        wp_image *r = ramp(101, 1, spaces[s]);
        wp_image *orig = NULL;
        wp_image_clone(&orig, r, &err);
        CHECK(wp_color_convert(col, r, "linear", &err) == WP_OK, "%s",
              err.msg);
        for (int x = 0; x < 101; x++) {
            double v = wp_image_pixel(orig, x, 0)[0];
            double want = s == 0 ? rec709_to_linear(v) : pow(v, 2.2);
            char what[64];
            snprintf(what, sizeof what, "%s %g", spaces[s], v);
            /* OpenColorIO joins BT.709's curve to its linear part where
             * both meet smoothly (slope 4.514 rather than the standard's
             * rounded 4.5): under 6e-5 apart, at the foot only. */
            CHECK_NEAR(wp_image_pixel(r, x, 0)[0], want,
                       s == 0 && v < 0.09 ? 6e-5 : 2e-5, what);
        }
        wp_image_destroy(r);
        wp_image_destroy(orig);
    }
}

static void test_round_trips(wp_color *col)
{
    wp_error err;
    static const char *const spaces[] = {"sRGB", "rec709", "gamma22"};
    for (int s = 0; s < 3; s++) {
        wp_image *img = ramp(257, 3, spaces[s]);
        wp_image *orig = NULL;
        wp_image_clone(&orig, img, &err);
        CHECK(wp_color_convert(col, img, "linear", &err) == WP_OK, "%s",
              err.msg);
        double moved = 0;
        for (int x = 0; x < 257; x++)
            moved = fmax(moved, fabs(wp_image_pixel(img, x, 0)[1] -
                                     wp_image_pixel(orig, x, 0)[1]));
        CHECK(moved > 0.05, "%s to linear changed nothing", spaces[s]);
        CHECK(wp_color_convert(col, img, spaces[s], &err) == WP_OK, "%s",
              err.msg);
        CHECK(strcmp(img->colorspace, spaces[s]) == 0, "space %s",
              img->colorspace);
        double d = 0;
        for (int x = 0; x < 257; x++)
            for (int c = 0; c < 3; c++)
                d = fmax(d, fabs(wp_image_pixel(img, x, 0)[c] -
                                 wp_image_pixel(orig, x, 0)[c]));
        CHECK(d <= 1e-5, "%s → linear → %s: max error %g", spaces[s],
              spaces[s], d);
        wp_image_destroy(img);
        wp_image_destroy(orig);
    }
    /* sRGB → gamma22 directly equals going through linear. */
    wp_image *a = ramp(64, 3, "sRGB"), *b = NULL;
    wp_image_clone(&b, a, &err);
    wp_color_convert(col, a, "gamma22", &err);
    wp_color_convert(col, b, "linear", &err);
    wp_color_convert(col, b, "gamma22", &err);
    double d = 0;
    for (int x = 0; x < 64; x++)
        d = fmax(d, fabs(wp_image_pixel(a, x, 0)[0] - wp_image_pixel(b, x, 0)[0]));
    CHECK(d <= 1e-5, "sRGB → gamma22 directly vs via linear: %g", d);
    wp_image_destroy(a);
    wp_image_destroy(b);
}

static void test_channels(wp_color *col)
{
    wp_error err;
    /* RGBA: alpha untouched; colour associated with alpha. */
    wp_image *img = NULL;
    wp_image_create(&img, 3, 1, 4, &err);
    static const float alpha[3] = {1.0f, 0.5f, 0.0f};
    for (int x = 0; x < 3; x++) {
        float *p = wp_image_pixel(img, x, 0);
        p[3] = alpha[x];
        for (int c = 0; c < 3; c++)
            p[c] = 0.5f * alpha[x];
    }
    snprintf(img->colorspace, sizeof img->colorspace, "sRGB");
    CHECK(wp_color_convert(col, img, "linear", &err) == WP_OK, "%s", err.msg);
    for (int x = 0; x < 3; x++) {
        float *p = wp_image_pixel(img, x, 0);
        CHECK(p[3] == alpha[x], "alpha %g became %g", alpha[x], p[3]);
        CHECK_NEAR(p[0], 0.214041 * alpha[x], 2e-6, "associated colour");
    }
    wp_image_destroy(img);

    /* One channel (grey), and seven channels: first three converted, the
     * alpha and the rest untouched. */
    img = ramp(16, 1, "sRGB");
    wp_image *orig = NULL;
    wp_image_clone(&orig, img, &err);
    CHECK(wp_color_convert(col, img, "linear", &err) == WP_OK, "%s", err.msg);
    for (int x = 0; x < 16; x++)
        CHECK_NEAR(wp_image_pixel(img, x, 0)[0],
                   srgb_to_linear(wp_image_pixel(orig, x, 0)[0]), 2e-6,
                   "grey");
    wp_image_destroy(img);
    wp_image_destroy(orig);

    img = ramp(16, 7, "sRGB");
    img->alpha = 1;
    wp_image_clone(&orig, img, &err);
    CHECK(wp_color_convert(col, img, "linear", &err) == WP_OK, "%s", err.msg);
    static const int rgb[3] = {0, 2, 3};
    for (int x = 0; x < 16; x++) {
        const float *p = wp_image_pixel(img, x, 0);
        const float *q = wp_image_pixel(orig, x, 0);
        float a = q[1];
        for (int i = 0; i < 3; i++) {
            double want = a > 0 ? srgb_to_linear(q[rgb[i]] / a) * a
                                : srgb_to_linear(q[rgb[i]]);
            CHECK_NEAR(p[rgb[i]], want, 1e-5, "7 channels, colour");
        }
        CHECK(p[1] == q[1] && p[4] == q[4] && p[5] == q[5] && p[6] == q[6],
              "7 channels: alpha or extra channels changed at %d", x);
    }
    wp_image_destroy(img);
    wp_image_destroy(orig);
}

static void test_names(wp_color *col)
{
    wp_error err;
    CHECK(strcmp(wp_color_linear_name(col), "linear") == 0,
          "built-in linear name %s", wp_color_linear_name(col));
    static const char *const ok[] = {"linear", "Linear", "scene_linear",
                                     "sRGB", "srgb", "SRGB", "rec709",
                                     "gamma22", "raw", "RAW"};
    for (size_t i = 0; i < sizeof ok / sizeof ok[0]; i++)
        CHECK(wp_color_check(col, ok[i], &err) == WP_OK, "'%s': %s", ok[i],
              err.msg);
    wp_status s = wp_color_check(col, "no-such-space", &err);
    CHECK(s == WP_ERR_CONFIG && strstr(err.msg, "unknown colour space "
                                                "'no-such-space'"),
          "unknown space: %d %s", s, err.msg);

    /* OpenImageIO's "Linear" converts like "linear", in any case. */
    wp_image *a = ramp(8, 3, "Linear"), *b = ramp(8, 3, "linear");
    CHECK(wp_color_convert(col, a, "srgb", &err) == WP_OK, "%s", err.msg);
    CHECK(wp_color_convert(col, b, "sRGB", &err) == WP_OK, "%s", err.msg);
    CHECK(memcmp(a->data, b->data, 8 * 3 * sizeof(float)) == 0,
          "'Linear' and 'linear' convert differently");
    /* Same space: nothing changes. */
    wp_image *c = ramp(8, 3, "sRGB"), *d = ramp(8, 3, "sRGB");
    CHECK(wp_color_convert(col, c, "SRGB", &err) == WP_OK, "%s", err.msg);
    CHECK(memcmp(c->data, d->data, 8 * 3 * sizeof(float)) == 0,
          "sRGB to SRGB changed pixels");
    /* Raw is never converted. */
    wp_image *r = ramp(8, 3, "raw");
    CHECK(wp_color_convert(col, r, "sRGB", &err) == WP_OK, "%s", err.msg);
    CHECK(memcmp(r->data, d->data, 8 * 3 * sizeof(float)) == 0 &&
              strcmp(r->colorspace, "raw") == 0,
          "raw data converted (now %s)", r->colorspace);
    CHECK(wp_color_convert(col, c, "raw", &err) == WP_OK, "%s", err.msg);
    CHECK(memcmp(c->data, d->data, 8 * 3 * sizeof(float)) == 0 &&
              strcmp(c->colorspace, "raw") == 0,
          "sRGB to raw converted pixels");
    /* An unknown source space. */
    wp_image *u = ramp(8, 3, "mystery");
    s = wp_color_convert(col, u, "linear", &err);
    CHECK(s == WP_ERR_CONFIG && strstr(err.msg, "mystery"),
          "unknown source: %d %s", s, err.msg);
    wp_image_destroy(a);
    wp_image_destroy(b);
    wp_image_destroy(c);
    wp_image_destroy(d);
    wp_image_destroy(r);
    wp_image_destroy(u);
}

static int write_text(const char *path, const char *text)
{
    FILE *f = fopen(path, "w");
    if (!f)
        return -1;
    fputs(text, f);
    return fclose(f);
}

static void test_configs(void)
{
    wp_error err;
    wp_color *col = NULL;
    char dir[] = "test_color.XXXXXX";
    if (!mkdtemp(dir)) {
        CHECK(0, "mkdtemp");
        return;
    }
    char bad[64], missing[64], user[64];
    snprintf(bad, sizeof bad, "%s/bad.ocio", dir);
    snprintf(missing, sizeof missing, "%s/missing.ocio", dir);
    snprintf(user, sizeof user, "%s/user.ocio", dir);
    write_text(bad, "ocio_profile_version: 2\nroles: [this is: not a config\n");
    write_text(user,
               "ocio_profile_version: 2\n"
               "roles:\n"
               "  default: lin_ap1\n"
               "  reference: lin_ap1\n"
               "  scene_linear: lin_ap1\n"
               "file_rules:\n"
               "  - !<Rule> {name: Default, colorspace: default}\n"
               "displays:\n"
               "  d:\n"
               "    - !<View> {name: v, colorspace: lin_ap1}\n"
               "colorspaces:\n"
               "  - !<ColorSpace>\n"
               "    name: lin_ap1\n"
               "    isdata: false\n"
               "  - !<ColorSpace>\n"
               "    name: twice\n"
               "    isdata: false\n"
               "    to_scene_reference: !<MatrixTransform> "
               "{matrix: [2, 0, 0, 0, 0, 2, 0, 0, 0, 0, 2, 0, 0, 0, 0, 1]}\n");

    /* $OCIO naming a broken file, a missing file, a good one. */
    setenv("OCIO", bad, 1);
    wp_status s = wp_color_create(&col, NULL, &err);
    CHECK(s == WP_ERR_CONFIG && strstr(err.msg, bad),
          "broken $OCIO: %d %s", s, err.msg);
    CHECK(col == NULL, "broken config gave a handle");
    setenv("OCIO", missing, 1);
    s = wp_color_create(&col, NULL, &err);
    CHECK(s == WP_ERR_CONFIG && strstr(err.msg, missing),
          "missing $OCIO: %d %s", s, err.msg);
    setenv("OCIO", user, 1);
    s = wp_color_create(&col, NULL, &err);
    CHECK(s == WP_OK, "user $OCIO: %s", err.msg);
    if (s == WP_OK) {
        CHECK(strcmp(wp_color_linear_name(col), "lin_ap1") == 0,
              "user linear name %s", wp_color_linear_name(col));
        CHECK(wp_color_check(col, "sRGB", &err) == WP_ERR_CONFIG,
              "sRGB in a config without it");
        /* "Linear" from OpenImageIO means the user's scene_linear. */
        wp_image *img = ramp(4, 3, "twice");
        float v = img->data[5];
        CHECK(wp_color_convert(col, img, "Linear", &err) == WP_OK, "%s",
              err.msg);
        CHECK_NEAR(img->data[5], 2 * v, 1e-6, "user matrix to Linear");
        wp_image_destroy(img);
    }
    wp_color_destroy(col);
    col = NULL;

    /* An empty $OCIO means the built-in config; an explicit path wins. */
    setenv("OCIO", "", 1);
    s = wp_color_create(&col, NULL, &err);
    CHECK(s == WP_OK && strcmp(wp_color_linear_name(col), "linear") == 0,
          "empty $OCIO: %s", err.msg);
    wp_color_destroy(col);
    col = NULL;
    setenv("OCIO", user, 1);
    s = wp_color_create(&col, bad, &err);
    CHECK(s == WP_ERR_CONFIG && strstr(err.msg, bad),
          "explicit broken path: %d %s", s, err.msg);
    wp_color_destroy(col);
    unsetenv("OCIO");

    unlink(bad);
    unlink(user);
    rmdir(dir);
}

/* 8- and 16-bit inputs are converted through a table of code values
 * (color.cpp): every code, in every channel and in a grey image, must
 * decode as the formula says, and a value between codes (as premultiplied
 * alpha makes them) too. */
static void test_code_table(wp_color *col)
{
    wp_error err;
    static const wp_pixeltype types[2] = {WP_TYPE_UINT8, WP_TYPE_UINT16};
    for (int t = 0; t < 2; t++) {
        int codes = t ? 65536 : 256;
        for (int ch = 1; ch <= 3; ch += 2) {
            wp_image *img = NULL;
            wp_image_create(&img, codes, 5, ch, &err);
            img->type = types[t];
            for (int y = 0; y < 5; y++)
                for (int x = 0; x < codes; x++)
                    for (int c = 0; c < ch; c++)
                        wp_image_pixel(img, x, y)[c] =
                            y == 4 && x == 7 ? 0.3f / (float)(codes - 1) /* between codes */
                                             : (float)((x + 17 * c) % codes) / (float)(codes - 1);
            snprintf(img->colorspace, sizeof img->colorspace, "sRGB");
            CHECK(wp_color_convert(col, img, "linear", &err) == WP_OK, "%s", err.msg);
            double worst = 0;
            for (int y = 0; y < 5; y++)
                for (int x = 0; x < codes; x++)
                    for (int c = 0; c < ch; c++) {
                        double v = y == 4 && x == 7 ? 0.3 / (codes - 1)
                                                    : (double)((x + 17 * c) % codes) / (codes - 1);
                        double d = fabs(wp_image_pixel(img, x, y)[c] - srgb_to_linear(v));
                        worst = d > worst ? d : worst;
                    }
            CHECK(worst <= 2e-6, "%d codes, %d channels: worst error %g", codes, ch, worst);
            wp_image_destroy(img);
        }
    }
}

/* Rendered values (not code values) of a large image go through the
 * curve table: over its whole range, with zeros, and with a row holding a
 * negative value (which the processor takes instead), the result is the
 * processor's own (each row converted alone, too small an image for the
 * table) to 1e-6. */
static void test_curve_table(wp_color *col)
{
    wp_error err;
    for (int ch = 1; ch <= 3; ch += 2) {
        int w = 1024, h = 160;
        wp_image *img = NULL, *row = NULL;
        wp_image_create(&img, w, h, ch, &err);
        wp_image_create(&row, w, 1, ch, &err);
        unsigned seed = 5;
        for (int y = 0; y < h; y++)
            for (int x = 0; x < w; x++)
                for (int c = 0; c < ch; c++) {
                    seed = seed * 1103515245u + 12345u;
                    double u = ((seed >> 8) & 0xffffff) / 16777216.0;
                    float v = (float)exp2(-24 + 36 * u);
                    if ((x + c) % 97 == 0)
                        v = 0;
                    if (y == 3 && x == 5)
                        v = -0.25f;
                    wp_image_pixel(img, x, y)[c] = v;
                }
        wp_image *orig = NULL;
        wp_image_clone(&orig, img, &err);
        CHECK(wp_color_convert(col, img, "sRGB", &err) == WP_OK, "%s", err.msg);
        double worst = 0;
        for (int y = 0; y < h; y++) {
            memcpy(wp_image_pixel(row, 0, 0), wp_image_pixel(orig, 0, y),
                   sizeof(float) * (size_t)(w * ch));
            snprintf(row->colorspace, sizeof row->colorspace, "linear");
            wp_color_convert(col, row, "sRGB", &err);
            for (int x = 0; x < w * ch; x++) {
                double want = wp_image_pixel(row, 0, 0)[x];
                double d = fabs(wp_image_pixel(img, 0, y)[x] - want) / fmax(1, fabs(want));
                worst = d > worst ? d : worst;
            }
        }
        CHECK(worst <= 1e-6, "linear → sRGB, %d channels: worst error %g", ch, worst);
        wp_image_destroy(img);
        wp_image_destroy(row);
        wp_image_destroy(orig);
    }
}

/* A test image: codes (uint8/uint16 values) or rendered values, RGB(A)
 * or grey, with a row of values between codes. */
static wp_image *test_image(int w, int h, int ch, wp_pixeltype type, const char *space)
{
    wp_image *img = NULL;
    wp_error err;
    if (wp_image_create(&img, w, h, ch, &err) != WP_OK)
        return NULL;
    img->type = type;
    float max = type == WP_TYPE_UINT16 ? 65535.0f : 255.0f;
    unsigned seed = 11;
    for (int y = 0; y < h; y++)
        for (int x = 0; x < w; x++)
            for (int c = 0; c < ch; c++) {
                seed = seed * 1103515245u + 12345u;
                float v = (float)((seed >> 8) % (unsigned)(max + 1)) / max;
                if (type == WP_TYPE_FLOAT)
                    v = (float)((seed >> 8) & 0xffff) / 16384.0f - 0.5f;
                if (c == img->alpha)
                    v = (float)((x + y) % 5) / 4.0f;
                wp_image_pixel(img, x, y)[c] = y == 3 ? v * 0.999f : v;
            }
    snprintf(img->colorspace, sizeof img->colorspace, "%s", space);
    return img;
}

static bool same_pixels(const wp_image *a, const wp_image *b)
{
    for (int y = 0; y < a->height; y++)
        if (memcmp(wp_image_pixel(a, 0, y), wp_image_pixel(b, 0, y),
                   sizeof(float) * (size_t)a->width * (size_t)a->channels) != 0)
            return false;
    return true;
}

/* Bands of rows on threads: 1, 2, 3 and 7 threads (and 0, one per core)
 * give the same image, bit for bit, decoding codes (the code table),
 * encoding rendered values (the curve table, a row of negatives going
 * through the processor), with and without alpha, grey and RGB. */
static void test_threads(wp_color *col)
{
    wp_error err;
    static const struct {
        int ch;
        wp_pixeltype type;
        const char *from, *to;
    } cases[] = {
        {3, WP_TYPE_UINT8, "sRGB", "linear"},  {1, WP_TYPE_UINT16, "rec709", "linear"},
        {4, WP_TYPE_UINT8, "sRGB", "linear"},  {3, WP_TYPE_FLOAT, "linear", "sRGB"},
        {2, WP_TYPE_FLOAT, "linear", "gamma22"},
    };
    static const int counts[] = {0, 2, 3, 7};
    for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++) {
        wp_image *one = test_image(1000, 301, cases[k].ch, cases[k].type, cases[k].from);
        CHECK(wp_color_convert_threads(col, one, cases[k].to, 1, &err) == WP_OK, "%s", err.msg);
        for (size_t t = 0; t < sizeof counts / sizeof counts[0]; t++) {
            wp_image *img = test_image(1000, 301, cases[k].ch, cases[k].type, cases[k].from);
            CHECK(wp_color_convert_threads(col, img, cases[k].to, counts[t], &err) == WP_OK,
                  "%s", err.msg);
            CHECK(same_pixels(one, img), "case %zu: %d threads differ from one", k, counts[t]);
            CHECK(strcmp(img->colorspace, cases[k].to) == 0, "now %s", img->colorspace);
            wp_image_destroy(img);
        }
        wp_image_destroy(one);
    }
}

/* wp_color_code_table, as a decoder uses it (every sample a code, no
 * alpha): each code converted through the table equals wp_color_convert's
 * result bit for bit, for 8 and 16 bits, grey and RGB, every built-in
 * space; and it declines what wp_color_convert would not do from a table. */
static void test_decode_table(wp_color *col)
{
    wp_error err;
    static const char *const spaces[] = {"sRGB", "rec709", "gamma22"};
    static float table[3 * 65536];
    for (int t = 0; t < 2; t++) {
        wp_pixeltype type = t ? WP_TYPE_UINT16 : WP_TYPE_UINT8;
        int codes = t ? 65536 : 256;
        for (int ch = 1; ch <= 3; ch += 2)
            for (size_t sp = 0; sp < 3; sp++) {
                /* every code in every channel, rows shifted so that each
                 * channel sees each code; at least 4 × codes pixels */
                int w = codes, h = 4;
                wp_image *img = NULL;
                wp_image_create(&img, w, h, ch, &err);
                img->type = type;
                for (int y = 0; y < h; y++)
                    for (int x = 0; x < w; x++)
                        for (int c = 0; c < ch; c++)
                            wp_image_pixel(img, x, y)[c] =
                                (float)((x + 101 * c + 7 * y) % codes) *
                                (t ? 1.0f / 65535.0f : 1.0f / 255.0f); /* as decoders do */
                snprintf(img->colorspace, sizeof img->colorspace, "%s", spaces[sp]);
                CHECK(wp_color_code_table(col, img, spaces[sp], "linear", table),
                      "%s, %d codes, %d channels: no table", spaces[sp], codes, ch);
                CHECK(wp_color_convert(col, img, "linear", &err) == WP_OK, "%s", err.msg);
                long bad = 0;
                for (int y = 0; y < h; y++)
                    for (int x = 0; x < w; x++)
                        for (int c = 0; c < ch; c++) {
                            int code = (x + 101 * c + 7 * y) % codes;
                            float want = wp_image_pixel(img, x, y)[c];
                            bad += memcmp(&table[3 * code + (ch == 1 ? 0 : c)], &want,
                                          sizeof want) != 0;
                        }
                CHECK(bad == 0, "%s, %d codes, %d channels: %ld samples differ", spaces[sp],
                      codes, ch, bad);
                wp_image_destroy(img);
            }
    }
    /* What stays with wp_color_convert. */
    wp_image *img = NULL;
    wp_image_create(&img, 1024, 1, 3, &err);
    img->type = WP_TYPE_UINT8;
    float probe = 12345.0f;
    table[0] = probe;
    CHECK(wp_color_code_table(col, img, "sRGB", "linear", table), "1024 pixels: a table");
    CHECK(!wp_color_code_table(col, img, "linear", "linear", table), "identity");
    CHECK(!wp_color_code_table(col, img, "sRGB", "sRGB", table), "identity by name");
    CHECK(!wp_color_code_table(col, img, "raw", "linear", table), "data");
    CHECK(!wp_color_code_table(col, img, "sRGB", "raw", table), "to data");
    CHECK(!wp_color_code_table(col, img, "nonesuch", "linear", table), "unknown name");
    img->type = WP_TYPE_FLOAT;
    CHECK(!wp_color_code_table(col, img, "sRGB", "linear", table), "float samples");
    wp_image_destroy(img);
    wp_image_create(&img, 1023, 1, 3, &err);
    img->type = WP_TYPE_UINT8;
    CHECK(!wp_color_code_table(col, img, "sRGB", "linear", table), "under 4 × 256 pixels");
    wp_image_destroy(img);
    wp_image_create(&img, 4096, 1, 4, &err);
    img->type = WP_TYPE_UINT8;
    table[0] = probe;
    CHECK(!wp_color_code_table(col, img, "sRGB", "linear", table), "alpha");
    CHECK(table[0] == probe, "a declined table is left alone");
    wp_image_destroy(img);
}

int main(void)
{
    unsetenv("OCIO");
    wp_color *col = NULL;
    wp_error err;
    wp_status s = wp_color_create(&col, NULL, &err);
    CHECK(s == WP_OK, "built-in config: %s", err.msg);
    if (s == WP_OK) {
        test_known_values(col);
        test_round_trips(col);
        test_channels(col);
        test_names(col);
        test_code_table(col);
        test_curve_table(col);
        test_threads(col);
        test_decode_table(col);
    }
    wp_color_destroy(col);
    test_configs();
    return check_finish("test_color");
}
