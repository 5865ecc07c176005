/* test_pyramid.c — the lazy mip pyramid (wp_source_plan_pyramid): EWA
 * through it gives the same image, bit for bit, as through the pyramid
 * built in full (wp_source_build_pyramid), on direction-encoded latlong
 * and cube inputs and on a real panorama, magnifying, 1:1, minifying and
 * rotated (seams and poles), on threads and one sample at a time; and it
 * builds only the levels read: none beyond level 1 for a magnification,
 * some but not all for a 4:1 reduction.
 */
#include "check.h"
#include "sampling/sampling.h"
#include "wp_io.h"
#include "wp_resample.h"

#include <math.h>
#include <string.h>

static void init(wp_proj *p, const wp_proj_class *c, int size)
{
    int w, h;
    wp_error err;
    c->default_size(size, &w, &h);
    wp_proj_init(p, c, w, h, &err);
}

/* Each texel holds its centre's direction, shifted to be positive, with
 * a high-frequency ripple so that every level differs from the next. */
static void encode(const wp_proj *p, wp_image *pl[])
{
    wp_error err;
    for (int i = 0; i < p->cls->planes; i++) {
        wp_image_create(&pl[i], p->width, p->height, 3, &err);
        for (int y = 0; y < p->height; y++)
            for (int x = 0; x < p->width; x++) {
                double d[3] = {0, 0, 0};
                wp_proj_to_dir(p, i, x + 0.5, y + 0.5, d, NULL);
                float *v = wp_image_pixel(pl[i], x, y);
                for (int c = 0; c < 3; c++)
                    v[c] = (float)(1.5 + d[c] + 0.25 * sin(7.0 * x + 3.0 * y + c));
            }
    }
}

static bool same(const wp_proj *p, wp_image *const a[], wp_image *const b[])
{
    for (int i = 0; i < p->cls->planes; i++)
        for (int y = 0; y < p->height; y++)
            if (memcmp(wp_image_pixel(a[i], 0, y), wp_image_pixel(b[i], 0, y),
                       sizeof(float) * 3 * (size_t)p->width))
                return false;
    return true;
}

/* in → out by EWA through a full and a lazy pyramid; the levels the lazy
 * one built, or −1 when the images differ. */
static int compare(const char *what, const wp_proj *in, wp_image *const img[],
                   const wp_proj *out, double yaw, int threads)
{
    wp_error err;
    wp_source *full = NULL, *lazy = NULL;
    CHECK(wp_source_create(&full, in, img, &err) == WP_OK, "%s", err.msg);
    CHECK(wp_source_create(&lazy, in, img, &err) == WP_OK, "%s", err.msg);
    CHECK(wp_source_build_pyramid(full, &err) == WP_OK, "%s", err.msg);
    CHECK(wp_source_plan_pyramid(lazy, &err) == WP_OK, "%s", err.msg);
    CHECK(wp__pyramid_built(full) == full->pyramid->levels &&
              lazy->pyramid->levels == full->pyramid->levels && wp__pyramid_built(lazy) == 1,
          "%s: planned, nothing built (%d of %d)", what, wp__pyramid_built(lazy),
          lazy->pyramid->levels);
    wp_image *a[6] = {0}, *b[6] = {0};
    for (int i = 0; i < out->cls->planes; i++) {
        wp_image_create(&a[i], out->width, out->height, 3, &err);
        wp_image_create(&b[i], out->width, out->height, 3, &err);
    }
    wp_resample_options o;
    wp_resample_options_init(&o);
    o.filter = WP_FILTER_EWA;
    o.threads = threads;
    wp_rotation_from_ypr(o.rotation, yaw, 0.3 * yaw, 0);
    CHECK(wp_resample(full, out, a, &o, &err) == WP_OK, "%s", err.msg);
    CHECK(wp_resample(lazy, out, b, &o, &err) == WP_OK, "%s", err.msg);
    bool ok = same(out, a, b);
    CHECK(ok, "%s: the lazy pyramid's image differs from the full pyramid's", what);
    int built = wp__pyramid_built(lazy);
    printf("%s: %d of %d levels built\n", what, built, lazy->pyramid->levels);
    /* Single samples complete the pyramid and read the same levels. */
    static const double J[2][2] = {{37.0, 5.0}, {-3.0, 11.0}};
    float fa[3], fb[3];
    wp_source_sample(full, WP_FILTER_EWA, 0, 17.3, 9.6, J, fa);
    wp_source_sample(lazy, WP_FILTER_EWA, 0, 17.3, 9.6, J, fb);
    CHECK(!memcmp(fa, fb, sizeof fa) && wp__pyramid_built(lazy) == lazy->pyramid->levels,
          "%s: a single EWA sample through the lazy pyramid", what);
    for (int i = 0; i < out->cls->planes; i++) {
        wp_image_destroy(a[i]);
        wp_image_destroy(b[i]);
    }
    wp_source_destroy(full);
    wp_source_destroy(lazy);
    return ok ? built : -1;
}

static void directions(void)
{
    wp_proj ll, cube, small, big, llo;
    init(&ll, &wp_proj_latlong, 256);  /* 512 × 256, 10 levels */
    init(&cube, &wp_proj_cube, 128);
    init(&small, &wp_proj_cube, 32);   /* 4:1 and more */
    init(&big, &wp_proj_cube, 160);    /* about 1:1 */
    init(&llo, &wp_proj_latlong, 64);
    wp_image *li[6] = {0}, *ci[6] = {0};
    encode(&ll, li);
    encode(&cube, ci);

    int n = compare("latlong → cube 160", &ll, li, &big, 0, 2);
    CHECK(n >= 1 && n < 5, "latlong → cube 160 (1:1) built %d levels of 10", n);
    n = compare("latlong → cube 32", &ll, li, &small, 0, 2);
    CHECK(n > 2 && n < 10, "latlong → cube 32 (4:1) built %d levels of 10", n);
    compare("latlong → cube 32, rotated", &ll, li, &small, 0.7, 3);
    compare("latlong → cube 160, rotated, one thread", &ll, li, &big, -1.9, 1);
    n = compare("cube 128 → latlong 128 × 64", &cube, ci, &llo, 0.4, 2);
    CHECK(n > 1 && n < 8, "cube 128 → latlong 128 built %d levels of 8", n);
    compare("cube 128 → cube 160", &cube, ci, &big, 1.1, 2);
    for (int i = 0; i < 6; i++) {
        wp_image_destroy(li[i]);
        wp_image_destroy(ci[i]);
    }
}

static void panorama(void)
{
    const char *dir = check_data_dir("real panorama through the lazy pyramid");
    if (!dir)
        return;
    char path[4096];
    snprintf(path, sizeof path, "%s/pannellum/examplepano.jpg", dir);
    wp_image *img = NULL;
    wp_error err;
    if (wp_image_read(&img, path, NULL, &err) != WP_OK) {
        check_skip("pannellum/examplepano.jpg is not there");
        return;
    }
    /* An unpadded copy: wp_source_create takes a padded image's planes
     * (wp_image_read gives one), and two sources are made from it. */
    wp_image *read = img;
    wp_image_create(&img, read->width, read->height, read->channels, &err);
    for (int y = 0; y < read->height; y++)
        memcpy(wp_image_pixel(img, 0, y), wp_image_pixel(read, 0, y),
               sizeof(float) * (size_t)read->width * (size_t)read->channels);
    wp_image_destroy(read);
    wp_proj in, cube, small;
    wp_proj_init(&in, &wp_proj_latlong, img->width, img->height, &err);
    init(&cube, &wp_proj_cube, 512);
    init(&small, &wp_proj_cube, 128);
    wp_image *pl[1] = {img};
    CHECK(compare("examplepano → cube 512", &in, pl, &cube, 0.2, 2) >= 1, "examplepano 512");
    CHECK(compare("examplepano → cube 128", &in, pl, &small, 0, 2) >= 1, "examplepano 128");
    wp_image_destroy(img);
}

int main(void)
{
    directions();
    panorama();
    return check_finish("test_pyramid");
}
