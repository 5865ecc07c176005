/* test_sky.c — the sky batches' outputs against analytic geometry.
 *
 * A direction-encoded sky frame (an equidistant 180° fisheye, turned by
 * north 30°, each pixel holding the direction it sees) is projected onto
 * the horizon band, the cloud plane and the keogram's meridian through
 * the one engine; every output pixel must hold the direction that the
 * output's definition gives its centre, computed here from the formulas
 * (not from the projections' code). Then the sizes and parameter rules,
 * the metadata, the keogram's column order and time labels, and the UTC
 * times.
 */
#include "check.h"
#include "wp_fisheye.h"
#include "wp_resample.h"

#include <math.h>
#include <string.h>

static void direction_fn(const void *user, const double d[3], float *out)
{
    (void)user;
    out[0] = (float)d[0], out[1] = (float)d[1], out[2] = (float)d[2];
}

/* The frame: 512 px, circle radius 256, north 30°. */
static wp_source *sky_frame(wp_proj *lens)
{
    wp_error err;
    wp_proj_init(lens, &wp_proj_equidistant, 512, 512, &err);
    wp_fisheye f = {.cx = 256, .cy = 256, .radius = 256, .fov = 180, .north = 30};
    CHECK(wp_fisheye_set(lens, &f, &err) == WP_OK, "lens: %s", err.msg);
    wp_source *fn;
    wp_source_create_fn(&fn, 3, direction_fn, NULL, &err);
    wp_image *img;
    wp_image_create(&img, 512, 512, 3, &err);
    wp_resample_options o;
    wp_resample_options_init(&o);
    o.filter = WP_FILTER_BILINEAR;
    CHECK(wp_resample(fn, lens, &img, &o, &err) == WP_OK, "frame: %s", err.msg);
    wp_source_destroy(fn);
    wp_source *src;
    CHECK(wp_source_create(&src, lens, &img, &err) == WP_OK, "source: %s", err.msg);
    wp_image_destroy(img);
    return src;
}

static double angle_deg(const float *v, const double d[3])
{
    double n = sqrt((double)v[0] * v[0] + (double)v[1] * v[1] + (double)v[2] * v[2]);
    double e[3] = {v[0] / n - d[0], v[1] / n - d[1], v[2] / n - d[2]};
    return 360 / M_PI * asin(fmin(1, 0.5 * sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2])));
}

typedef void (*expected_fn)(const wp_proj *p, double x, double y, double d[3]);

/* Worst angle over the output's pixels whose direction is above
 * `min_alt` degrees (the fisheye's rim pixels straddle the circle). */
static double judge(const wp_source *src, const wp_proj *out, expected_fn want, double min_alt,
                    int *count)
{
    wp_error err;
    wp_image *img;
    wp_image_create(&img, out->width, out->height, 3, &err);
    wp_resample_options o;
    wp_resample_options_init(&o);
    o.filter = WP_FILTER_BILINEAR;
    CHECK(wp_resample(src, out, &img, &o, &err) == WP_OK, "%s: %s", out->cls->name, err.msg);
    double worst = 0;
    *count = 0;
    for (int y = 0; y < out->height; y++)
        for (int x = 0; x < out->width; x++) {
            double d[3];
            want(out, x + 0.5, y + 0.5, d);
            if (d[1] < sin(min_alt * M_PI / 180))
                continue;
            worst = fmax(worst, angle_deg(wp_image_pixel(img, x, y), d));
            (*count)++;
        }
    wp_image_destroy(img);
    printf("%s %d×%d: worst %.4f° over %d px\n", out->cls->name, out->width, out->height, worst,
           *count);
    return worst;
}

/* Horizon: longitude π at the left edge to −π at the right (north, +Z, in
 * the middle, west +X a quarter in), altitude from param[1] down to
 * param[0]. */
static void horizon_dir(const wp_proj *p, double x, double y, double d[3])
{
    double lon = M_PI - 2 * M_PI * x / p->width;
    double alt = (p->param[1] - (p->param[1] - p->param[0]) * y / p->height) * M_PI / 180;
    d[0] = sin(lon) * cos(alt), d[1] = sin(alt), d[2] = cos(lon) * cos(alt);
}

/* Cloud plane seen from below: right is west (+X), up is north (+Z). */
static void cloud_dir(const wp_proj *p, double x, double y, double d[3])
{
    double X = (x - p->width / 2.0) * p->param[1], Z = (p->height / 2.0 - y) * p->param[1];
    double n = sqrt(X * X + p->param[0] * p->param[0] + Z * Z);
    d[0] = X / n, d[1] = p->param[0] / n, d[2] = Z / n;
}

/* Meridian: north horizon at the top, the zenith in the middle, south at
 * the bottom. */
static void meridian_dir(const wp_proj *p, double x, double y, double d[3])
{
    (void)x;
    double a = M_PI / 2 - M_PI * y / p->height;
    d[0] = 0, d[1] = cos(a), d[2] = sin(a);
}

static void geometry(void)
{
    wp_proj lens, out;
    wp_error err;
    wp_source *src = sky_frame(&lens);
    int n;
    /* One frame pixel is 0.35°; bilinear reads the smooth field to
     * 0.0003° (the chord's sag between texels): a position off by a
     * hundredth of a texel would show. */
    const double tol = 0.003;

    wp_sky_view v;
    wp_sky_view_init(&v, &wp_proj_horizon);
    v.altitudes[0] = 10, v.altitudes[1] = 40;
    CHECK(wp_sky_view_proj(&v, &lens, 0, 0, &out, &err) == WP_OK, "horizon: %s", err.msg);
    /* 30° at the lens's 90/256 degrees per pixel, 12 times as wide. */
    CHECK(out.height == 85 && out.width == 1020, "horizon size %d×%d", out.width, out.height);
    double w = judge(src, &out, horizon_dir, 0, &n);
    CHECK(w < tol && n == out.width * out.height, "horizon: worst %.4f° over %d px", w, n);
    wp_meta m = {0};
    CHECK(wp_sky_view_tag(&out, &m, &err) == WP_OK &&
              !strcmp(wp_meta_get(&m, "worldproj:altitudes"), "10,40"),
          "horizon altitudes tagged: %s", wp_meta_get(&m, "worldproj:altitudes"));
    /* Down to the horizon, judged from 1° up. */
    v.altitudes[0] = 0, v.altitudes[1] = 90;
    wp_sky_view_proj(&v, &lens, 64, 0, &out, &err);
    CHECK(out.height == 64 && out.width == 256, "horizon --size 64: %d×%d", out.width, out.height);
    w = judge(src, &out, horizon_dir, 1, &n);
    CHECK(w < tol && n > 0, "horizon to the zenith: worst %.4f° over %d px", w, n);

    wp_sky_view_init(&v, &wp_proj_cloudplane);
    v.cloud_height = 2000, v.extent = 20000;
    CHECK(wp_sky_view_proj(&v, &lens, 64, 0, &out, &err) == WP_OK, "cloud: %s", err.msg);
    CHECK(out.width == 64 && out.height == 64 && fabs(out.param[1] - 312.5) < 1e-12,
          "cloud plane %d×%d at %g m/px", out.width, out.height, out.param[1]);
    w = judge(src, &out, cloud_dir, 0, &n);
    CHECK(w < tol && n == 64 * 64, "cloud plane: worst %.4f° over %d px", w, n);
    memset(&m, 0, sizeof m);
    wp_sky_view_tag(&out, &m, &err);
    CHECK(!strcmp(wp_meta_get(&m, "worldproj:cloud-height"), "2000") &&
              !strcmp(wp_meta_get(&m, "worldproj:metres-per-pixel"), "312.5") &&
              !strcmp(wp_meta_get(&m, "worldproj:extent"), "20000,20000"),
          "cloud plane tags: %s %s %s", wp_meta_get(&m, "worldproj:cloud-height"),
          wp_meta_get(&m, "worldproj:metres-per-pixel"), wp_meta_get(&m, "worldproj:extent"));
    /* Extent and metres per pixel set the size; by default 10 heights
     * across the half cube's width. */
    v.metres_per_pixel = 100;
    wp_sky_view_proj(&v, &lens, 0, 0, &out, &err);
    CHECK(out.width == 200 && out.height == 200, "extent / m per px: %d", out.width);
    CHECK(wp_sky_view_proj(&v, &lens, 64, 0, &out, &err) == WP_ERR_USAGE &&
              strstr(err.msg, "--metres-per-pixel"),
          "size, extent and scale together are refused: %s", err.msg);
    wp_sky_view_init(&v, &wp_proj_cloudplane);
    wp_sky_view_proj(&v, &lens, 0, 0, &out, &err);
    CHECK(out.width == 512 && fabs(out.param[1] * out.width - 10000) < 1e-9,
          "cloud plane default: %d px, %g m/px", out.width, out.param[1]);
    w = judge(src, &out, cloud_dir, 0, &n);
    CHECK(w < tol, "cloud plane default: worst %.4f°", w);
    v.cloud_height = -5;
    CHECK(wp_sky_view_proj(&v, &lens, 0, 0, &out, &err) == WP_ERR_USAGE &&
              strstr(err.msg, "--cloud-height"), "negative height refused");

    wp_sky_view_init(&v, &wp_proj_meridian);
    wp_sky_view_proj(&v, &lens, 0, 0, &out, &err);
    CHECK(out.width == 1 && out.height == 512, "meridian %d×%d", out.width, out.height);
    w = judge(src, &out, meridian_dir, 1, &n);
    CHECK(w < tol && n > 500, "meridian: worst %.4f° over %d px", w, n);
    wp_sky_view_init(&v, &wp_proj_horizon);
    v.altitudes[0] = 50, v.altitudes[1] = 20;
    CHECK(wp_sky_view_proj(&v, &lens, 0, 0, &out, &err) == WP_ERR_USAGE &&
              strstr(err.msg, "--altitudes"), "reversed altitudes refused");
    wp_source_destroy(src);
}

static void keogram(void)
{
    wp_error err;
    enum { N = 4 };
    wp_image *col[N];
    /* Frames given out of time order; each column's value is its index. */
    const double t[N] = {1797607200 + 120, 1797607200, 1797607200 + 60.5, 1797607200 + 180};
    for (int i = 0; i < N; i++) {
        wp_image_create(&col[i], 1, 8, 1, &err);
        for (int y = 0; y < 8; y++)
            wp_image_pixel(col[i], 0, y)[0] = (float)i;
    }
    wp_image *k;
    int order[N];
    CHECK(wp_keogram_assemble(&k, col, t, N, order, &err) == WP_OK, "keogram: %s", err.msg);
    const int want[N] = {1, 2, 0, 3};
    for (int x = 0; x < N; x++) {
        CHECK(order[x] == want[x], "column %d is frame %d, not %d", x, order[x], want[x]);
        CHECK(wp_image_pixel(k, x, 5)[0] == want[x], "column %d holds frame %g", x,
              wp_image_pixel(k, x, 5)[0]);
    }
    CHECK(k->width == N && k->height == 8, "keogram %d×%d", k->width, k->height);
    const char *ticks = wp_meta_get(&k->meta, "worldproj:keogram-ticks");
    CHECK(ticks && !strcmp(ticks, "0.5=2026-12-18T15:20:00Z,1.5=2026-12-18T15:21:00.500Z,"
                                  "2.5=2026-12-18T15:22:00Z,3.5=2026-12-18T15:23:00Z"),
          "ticks: %s", ticks);
    CHECK(!strcmp(wp_meta_get(&k->meta, "worldproj:keogram-start"), "2026-12-18T15:20:00Z") &&
              !strcmp(wp_meta_get(&k->meta, "worldproj:keogram-end"), "2026-12-18T15:23:00Z"),
          "start and end");
    wp_image_destroy(k);
    double bad[N] = {0, NAN, 1, 2};
    CHECK(wp_keogram_assemble(&k, col, bad, N, NULL, &err) == WP_ERR_DATA, "a frame without time");
    for (int i = 0; i < N; i++)
        wp_image_destroy(col[i]);
}

static void times(void)
{
    wp_sun_time t = {2026, 12, 18, 15, 20, 0, 0, 0, 69};
    CHECK(wp_sun_time_unix(&t) == 1797607200, "2026-12-18 15:20 UTC: %.0f", wp_sun_time_unix(&t));
    t = (wp_sun_time){2024, 3, 1, 1, 29, 59, 1.5, 0, 69}; /* +01:30 */
    CHECK(wp_sun_time_unix(&t) == 1709251199, "a zone east of UTC: %.0f", wp_sun_time_unix(&t));
    t = (wp_sun_time){1969, 12, 31, 0, 0, 0, 0, 0, 69};
    CHECK(wp_sun_time_unix(&t) == -86400, "before 1970");
    char iso[40];
    wp_time_iso(1709251199, iso, sizeof iso);
    CHECK(!strcmp(iso, "2024-02-29T23:59:59Z"), "leap day: %s", iso);
    wp_time_iso(-0.25, iso, sizeof iso);
    CHECK(!strcmp(iso, "1969-12-31T23:59:59.750Z"), "before 1970: %s", iso);
}

/* Times in names (--time-pattern), and the batch's median circle. */
static void names_and_circles(void)
{
    wp_sun_time t;
    CHECK(wp_time_from_name("dir_20990101/image_20250706152130.jpg", "image_%Y%m%d%H%M%S", &t) &&
              t.year == 2025 && t.month == 7 && t.day == 6 && t.hour == 15 && t.minute == 21 &&
              t.second == 30,
          "a skycam name: %d-%d-%d %d:%d:%g", t.year, t.month, t.day, t.hour, t.minute, t.second);
    CHECK(wp_time_from_name("sky_x_2026_0621.png", "%Y_%m%d", &t) && t.year == 2026 &&
              t.month == 6 && t.day == 21 && t.hour == 0,
          "matched where it fits, later in the name");
    CHECK(!wp_time_from_name("sky.png", "sky_%Y", &t), "no match");
    CHECK(!wp_time_from_name("sky_2026.png", "sky_%j", &t), "an unknown field");
    wp_circle c[5] = {{100, 50, 80, 0, 1, 1}, {101, 51, 81, 0, 1, 1}, {99, 80, 60, 0, 1, 1},
                      {100.5, 50.5, 80.5, 0, 1, 1}, {300, 49, 79, 0, 1, 1}};
    wp_circle m;
    wp_circle_median(c, 5, &m);
    CHECK(m.cx == 100.5 && m.cy == 50.5 && m.radius == 80,
          "median of five: (%g, %g) %g", m.cx, m.cy, m.radius);
    wp_circle_median(c, 4, &m);
    CHECK(m.cx == 100.25 && m.cy == 50.75 && m.radius == 80.25, "median of four");
    CHECK(wp_circle_distance(&c[2], &m) > wp_circle_tolerance(&m) &&
              wp_circle_distance(&c[3], &m) <= wp_circle_tolerance(&m),
          "the misled frame is off the batch's circle, the others on it");
}

int main(void)
{
    names_and_circles();
    geometry();
    keogram();
    times();
    return check_finish("sky");
}
