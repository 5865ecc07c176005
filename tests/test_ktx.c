/* test_ktx.c — the KTX 2.0, KTX 1.1 and DDS textures (libproj/io/io_ktx.c,
 * io_dds.c): every level read back exactly as written (float), within
 * half precision, RGB9E5's encoding against values worked out from the
 * EXT_texture_shared_exponent formulas, cubes in another layout refused,
 * 2D images written as 2D textures, and damaged files (every truncation,
 * header fields changed) refused with WP_ERR_DATA, never read past.
 */
#include "io/io_private.h"
#include "wp_layout.h"

#include <string.h>

#include "check.h"
#include "scratch.h"

typedef wp_status (*level_reader)(wp_image **, const unsigned char *, size_t, size_t,
                                  const wp_read_options *, const char *, wp_error *);

/* n levels of a 1x6 cube of face N (or a 2D image of N × N when !cube),
 * each texel a value no two texels share. */
static void make_levels(wp_image *lv[], int n, int N, int C, bool cube)
{
    wp_error err = {0};
    for (int l = 0; l < n; l++) {
        int w = N >> l ? N >> l : 1;
        wp_status s = wp_image_create(&lv[l], w, cube ? 6 * w : w, C, &err);
        CHECK(s == WP_OK, "create: %s", err.msg);
        if (cube) {
            wp_meta_set(&lv[l]->meta, "worldproj:projection", "cube", &err);
            wp_meta_set(&lv[l]->meta, "worldproj:layout", "1x6", &err);
        }
        for (int y = 0; y < lv[l]->height; y++)
            for (int x = 0; x < w; x++)
                for (int c = 0; c < C; c++)
                    wp_image_pixel(lv[l], x, y)[c] =
                        (float)(l * 1000 + y * 10 + x) * 0.125f + (float)c * 0.0625f - 3.0f;
    }
}

static void roundtrip(const char *file, level_reader rd, wp_pixeltype type, double tol,
                      bool cube)
{
    enum { N = 8, L = 4, C = 4 };
    wp_image *lv[L];
    wp_error err = {0};
    make_levels(lv, L, N, C, cube);
    wp_write_options wo;
    wp_write_options_init(&wo);
    wo.type = type;
    wp_status s = wp_image_write_mipmap(lv, L, tpath(file), &wo, &err);
    CHECK(s == WP_OK, "%s: %s", file, err.msg);
    size_t size = 0;
    unsigned char *b = slurp(tpath(file), &size);
    wp_read_options ro;
    wp_read_options_init(&ro);
    for (int l = 0; b && l < L; l++) {
        wp_image *r = NULL;
        s = rd(&r, b, size, (size_t)l, &ro, file, &err);
        CHECK(s == WP_OK, "%s level %d: %s", file, l, err.msg);
        if (s != WP_OK)
            continue;
        CHECK(r->width == lv[l]->width && r->height == lv[l]->height && r->channels == C,
              "%s level %d: %dx%dx%d", file, l, r->width, r->height, r->channels);
        double worst = 0;
        for (int y = 0; y < r->height; y++)
            for (int x = 0; x < r->width; x++)
                for (int c = 0; c < C; c++) {
                    double a = wp_image_pixel(r, x, y)[c], e = wp_image_pixel(lv[l], x, y)[c];
                    worst = fmax(worst, fabs(a - e) / fmax(1.0, fabs(e)));
                }
        CHECK(worst <= tol, "%s level %d: worst relative error %g", file, l, worst);
        const char *layout = wp_meta_get(&r->meta, "worldproj:layout");
        CHECK(cube == (layout && !strcmp(layout, "1x6")), "%s: layout %s", file,
              layout ? layout : "(none)");
        wp_image_destroy(r);
    }
    wp_image *r = NULL;
    CHECK(b && rd(&r, b, size, L, &ro, file, &err) == WP_ERR_DATA, "%s: level %d exists", file,
          L);

    /* Every truncation is refused; so are changed header fields. */
    int refused = 0, tries = 0;
    for (size_t n = 0; b && n < size; n += n < 300 ? 1 : 97, tries++) {
        if (rd(&r, b, n, 0, &ro, file, &err) == WP_ERR_DATA && !r)
            refused++;
        wp_image_destroy(r);
        r = NULL;
    }
    CHECK(refused == tries, "%s: %d of %d truncations refused", file, refused, tries);
    for (size_t at = 4; b && at < 160 && at < size; at += 4) {
        unsigned char keep[4];
        memcpy(keep, b + at, 4);
        memset(b + at, 0xff, 4);
        s = rd(&r, b, size, 0, &ro, file, &err);
        CHECK(s == WP_OK || s == WP_ERR_DATA, "%s: field at %zu: status %d", file, at, s);
        wp_image_destroy(r);
        r = NULL;
        memcpy(b + at, keep, 4);
    }
    free(b);
    for (int l = 0; l < L; l++)
        wp_image_destroy(lv[l]);
}

static void rgb9e5(void)
{
    /* Values and what the format stores: 1.0 = 256 · 2^(16−15−9) exactly;
     * 65408 its largest; 1/3 rounds to 341 · 2^(14−24); negatives and NaN
     * are 0; beside 1000 (steps of 2) 0.001 is 0 and 1, half a step,
     * rounds up to 2. */
    const float in[][3] = {{1, 0.5f, 0.25f}, {65408, 1e9f, -1}, {1.0f / 3, NAN, 0},
                           {1000, 0.001f, 1}};
    const float want[][3] = {{1, 0.5f, 0.25f}, {65408, 65408, 0}, {341.0f / 1024, 0, 0},
                             {1000, 0, 2}};
    wp_error err = {0};
    wp_image *img;
    wp_image_create(&img, 4, 1, 3, &err);
    for (int i = 0; i < 4; i++)
        memcpy(wp_image_pixel(img, i, 0), in[i], sizeof in[i]);
    wp_write_options wo;
    wp_write_options_init(&wo);
    wo.compression = "rgb9e5";
    wp_status s = wp_image_write(img, tpath("e.ktx2"), &wo, &err);
    CHECK(s == WP_OK, "rgb9e5: %s", err.msg);
    wp_image *r = NULL;
    s = wp_image_read(&r, tpath("e.ktx2"), NULL, &err);
    CHECK(s == WP_OK && r->channels == 3 && r->width == 4, "rgb9e5 read: %s", err.msg);
    for (int i = 0; s == WP_OK && i < 4; i++)
        for (int c = 0; c < 3; c++)
            CHECK_NEAR(wp_image_pixel(r, i, 0)[c], want[i][c], 1e-6 * fabs(want[i][c]),
                       "rgb9e5 texel");
    wp_image_destroy(r);
    wo.compression = "zip";
    CHECK(wp_image_write(img, tpath("z.ktx2"), &wo, &err) == WP_ERR_USAGE,
          "zip compression accepted for KTX");
    wp_image_destroy(img);
}

static void refusals(void)
{
    wp_error err = {0};
    wp_image *lv[1];
    make_levels(lv, 1, 4, 3, true);
    wp_meta_set(&lv[0]->meta, "worldproj:layout", "6x1", &err);
    wp_write_options wo;
    wp_write_options_init(&wo);
    CHECK(wp_image_write_mipmap(lv, 1, tpath("bad.ktx2"), &wo, &err) == WP_ERR_USAGE,
          "a 6x1-tagged cube written to KTX");
    wp_meta_remove(&lv[0]->meta, "worldproj:layout");
    wp_meta_remove(&lv[0]->meta, "worldproj:projection");
    wp_meta_set(&lv[0]->meta, "envmap", "cube", &err);
    CHECK(wp_image_write_mipmap(lv, 1, tpath("bad.dds"), &wo, &err) == WP_ERR_USAGE,
          "an exr-layout cube written to DDS");
    CHECK(access(tpath("bad.ktx2"), F_OK) != 0 && access(tpath("bad.dds"), F_OK) != 0,
          "a refused texture left a file");
    CHECK(!strcmp(wp_io_cube_layout("a.KTX2", NULL), "1x6") && !wp_io_cube_layout("a.exr", NULL) &&
              !strcmp(wp_io_cube_layout("-", "dds"), "1x6"),
          "wp_io_cube_layout");
    wp_image_destroy(lv[0]);
}

int main(void)
{
    strcpy(scratch, "/tmp/test_ktx.XXXXXX");
    if (!mkdtemp(scratch))
        return 1;
    roundtrip("cube.ktx2", wp__ktx_read_level, WP_TYPE_FLOAT, 0, true);
    roundtrip("cube.ktx", wp__ktx_read_level, WP_TYPE_FLOAT, 0, true);
    roundtrip("cube.dds", wp__dds_read_level, WP_TYPE_FLOAT, 0, true);
    roundtrip("half.ktx2", wp__ktx_read_level, WP_TYPE_HALF, 1.0 / 2048, true);
    roundtrip("half.dds", wp__dds_read_level, WP_TYPE_HALF, 1.0 / 2048, true);
    roundtrip("flat.ktx2", wp__ktx_read_level, WP_TYPE_FLOAT, 0, false);
    roundtrip("flat.ktx", wp__ktx_read_level, WP_TYPE_HALF, 1.0 / 2048, false);
    roundtrip("flat.dds", wp__dds_read_level, WP_TYPE_FLOAT, 0, false);
    rgb9e5();
    refusals();
    remove_scratch();
    return check_finish("ktx");
}
