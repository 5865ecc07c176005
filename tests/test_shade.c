/* test_shade.c — Greene's spheres (libproj/lighting/shade.c) against analytic
 * truth: a constant environment gives a constant sphere (dc + sc)·L; a
 * direction-encoded environment on the mirror sphere gives each pixel's
 * reflected direction, and through refraction Snell's refracted one; the
 * mirror sphere against a reference that traces 16 × 16 reflected rays per
 * pixel; the diffuse sphere against the SH irradiance at each normal; the
 * cheap chrome against its colour table; coverage, background, gloss,
 * rotation, threads. */
#include "check.h"
#include "mirror_reference.h"
#include "worldproj.h"

#include <string.h>

/* A cube of face `face` rendered from a function source, supersampled. */
static wp_source *cube_of(wp_direction_fn fn, const void *user, int face)
{
    wp_error err = {0};
    wp_source *f = NULL, *src = NULL;
    wp_proj p;
    wp_image *faces[6];
    wp_proj_init(&p, &wp_proj_cube, face, face, &err);
    for (int i = 0; i < 6; i++)
        wp_image_create(&faces[i], face, face, 3, &err);
    wp_source_create_fn(&f, 3, fn, user, &err);
    wp_resample_options ro;
    wp_resample_options_init(&ro);
    ro.filter = WP_FILTER_SUPERSAMPLE;
    CHECK(wp_resample(f, &p, faces, &ro, &err) == WP_OK, "%s", err.msg);
    CHECK(wp_source_create(&src, &p, faces, &err) == WP_OK, "%s", err.msg);
    CHECK(wp_source_build_pyramid(src, &err) == WP_OK, "%s", err.msg);
    for (int i = 0; i < 6; i++)
        wp_image_destroy(faces[i]);
    wp_source_destroy(f);
    return src;
}

static void constant_fn(const void *u, const double d[3], float *out)
{
    (void)u, (void)d;
    out[0] = 0.5f, out[1] = 0.25f, out[2] = 2.0f;
}

static void direction_fn(const void *u, const double d[3], float *out)
{
    (void)u;
    double l = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    for (int i = 0; i < 3; i++)
        out[i] = (float)(d[i] / l);
}

static wp_image *render(const wp_source *D, const wp_source *S, const wp_shade_sphere *sp,
                        int n, const wp_shade_options *o)
{
    wp_error err = {0};
    wp_image *img = NULL;
    CHECK(wp_shade_render(D, S, sp, n, 3, o, &img, &err) == WP_OK, "%s", err.msg);
    return img;
}

/* The disc position of pixel (x, y) of cell 0, and its distance from the
 * centre in radii. */
static double disc(const wp_shade_options *o, int x, int y, double *sx, double *sy)
{
    double rho = o->radius_fraction * o->size / 2;
    *sx = (x + 0.5 - o->size / 2.0) / rho;
    *sy = (o->size / 2.0 - (y + 0.5)) / rho;
    return hypot(*sx, *sy);
}

static void test_constant(void)
{
    wp_source *S = cube_of(constant_fn, NULL, 16);
    wp_shade_options o;
    wp_shade_options_init(&o);
    o.size = 48;
    wp_shade_sphere sp[4] = {{1, 0, 0}, {0.3, 0.5, 0}, {0, 1, 0}, {0.2, 0.7, 20}};
    wp_image *img = render(S, S, sp, 4, &o);
    double worst = 0, area = 0;
    for (int k = 0; k < 4; k++)
        for (int y = 0; y < o.size; y++)
            for (int x = 0; x < o.size; x++) {
                const float *p = wp_image_pixel(img, k * o.size + x, y);
                double a = p[3];
                area += a;
                const float L[3] = {0.5f, 0.25f, 2.0f};
                for (int c = 0; c < 3; c++)
                    worst = fmax(worst, fabs(p[c] - a * (sp[k].dc + sp[k].sc) * L[c]));
            }
    CHECK(worst < 1e-5, "constant environment: (dc + sc) L times coverage, worst %g", worst);
    double rho = o.radius_fraction * o.size / 2;
    CHECK_NEAR(area / 4, M_PI * rho * rho, 2e-3 * M_PI * rho * rho, "coverage sums to the disc's area");
    CHECK(img->channels == 4 && img->alpha == 3 && !strcmp(img->chname[3], "A"), "RGBA");
    CHECK(wp_image_pixel(img, 0, 0)[3] == 0 && wp_image_pixel(img, 0, 0)[0] == 0,
          "transparent outside");
    wp_image_destroy(img);
    o.background = true;
    o.background_rgb[0] = 0.1f, o.background_rgb[1] = 0.2f, o.background_rgb[2] = 0.3f;
    img = render(S, S, sp, 1, &o);
    CHECK(img->channels == 3 && img->alpha == -1, "a background gives RGB");
    const float *c = wp_image_pixel(img, 0, 0), *m = wp_image_pixel(img, 24, 24);
    CHECK(c[0] == 0.1f && c[1] == 0.2f && c[2] == 0.3f, "background colour outside");
    CHECK(fabs(m[2] - 2.0) < 1e-5, "sphere inside: %g", m[2]);
    wp_image_destroy(img);
    wp_source_destroy(S);
}

/* Mirror sphere on a direction-encoded cube: every pixel's colour is the
 * direction it reflects. Refraction likewise, against Snell's law written
 * with angles. */
static void test_directions(void)
{
    wp_source *S = cube_of(direction_fn, NULL, 64);
    wp_shade_options o;
    wp_shade_options_init(&o);
    o.size = 64;
    wp_shade_sphere mirror = {0, 1, 0};
    for (int mode = 0; mode < 4; mode++) {
        /* 0 reflection, 1 reflection with the camera turned, 2 ior 1.5,
         * 3 ior 1 (straight through) */
        wp_rotation_identity(o.rotation);
        o.ior = mode == 2 ? 1.5 : (mode == 3 ? 1.0 : 0);
        if (mode == 1)
            wp_rotation_from_ypr(o.rotation, 180, 0, 0);
        wp_image *img = render(S, S, &mirror, 1, &o);
        double worst = 0, worst_rim = 0;
        for (int y = 0; y < o.size; y++)
            for (int x = 0; x < o.size; x++) {
                double sx, sy, r = disc(&o, x, y, &sx, &sy);
                if (r > 0.97)
                    continue;
                double n[3], d[3], want[3];
                wp_shade_normal(&o, sx, sy, n, d);
                if (mode == 2) { /* Snell: sin t = sin i / 1.5, in the plane of d and n */
                    double ci = -(d[0] * n[0] + d[1] * n[1] + d[2] * n[2]);
                    double si = sqrt(fmax(0, 1 - ci * ci)), st = si / 1.5, ct = sqrt(1 - st * st);
                    double tan_[3], tl = 0; /* d's part along the surface */
                    for (int i = 0; i < 3; i++)
                        tan_[i] = d[i] + ci * n[i], tl += tan_[i] * tan_[i];
                    tl = sqrt(tl);
                    for (int i = 0; i < 3; i++)
                        want[i] = -ct * n[i] + (tl > 0 ? st * tan_[i] / tl : 0);
                } else if (mode == 3) {
                    memcpy(want, d, sizeof want);
                } else {
                    double dn = d[0] * n[0] + d[1] * n[1] + d[2] * n[2];
                    for (int i = 0; i < 3; i++)
                        want[i] = d[i] - 2 * dn * n[i];
                }
                const float *p = wp_image_pixel(img, x, y);
                double e = 0;
                for (int i = 0; i < 3; i++)
                    e = fmax(e, fabs(p[i] - want[i]));
                if (r < 0.85)
                    worst = fmax(worst, e);
                else
                    worst_rim = fmax(worst_rim, e);
            }
        static const char *what[] = {"mirror", "mirror, camera turned 180", "refraction 1.5",
                                     "refraction 1"};
        CHECK(worst < 0.02, "%s: colour = direction within 0.02 inside 0.85 radii, worst %g",
              what[mode], worst);
        CHECK(worst_rim < 0.35, "%s: within 0.35 out to 0.97 radii (wide cones), worst %g",
              what[mode], worst_rim);
        if (mode == 1) {
            const float *c = wp_image_pixel(img, 32, 32);
            CHECK(c[2] > 0.99, "turned camera: the centre shows +Z (%g %g %g)", c[0], c[1], c[2]);
        }
        if (mode == 0) {
            const float *c = wp_image_pixel(img, 32, 32), *l = wp_image_pixel(img, 52, 32);
            CHECK(c[2] < -0.99, "the centre shows -Z, behind the camera (%g)", c[2]);
            CHECK(l[0] < -0.5, "the right of the sphere shows the right, -X (%g)", l[0]);
        }
        wp_image_destroy(img);
    }
    wp_source_destroy(S);
}

/* The mirror sphere against a reference tracing 32 × 32 reflected rays
 * per pixel into the same cube (bilinear), weighted as the engine's pixel
 * prefilter is (a Gaussian of σ = ½ pixel, cut off at 1 pixel: EWA's
 * documented footprint), and against plain box supersampling (16 × 16
 * rays over the pixel). EWA over the reflection cone must be close to the
 * first and much closer to both than one ray per pixel (aliasing). */
static void test_mirror_supersampled(void)
{
    static wp_scene grid;
    wp_scene_init(&grid, WP_SCENE_GRID);
    wp_source *S = cube_of(wp_scene_eval, &grid, 256);
    wp_shade_options o;
    wp_shade_options_init(&o);
    o.size = 96;
    o.radius_fraction = 1;
    wp_shade_sphere mirror = {0, 1, 0};
    double err[2][3] = {{0}}, sum[2] = {0, 0};
    wp_filter filters[3] = {WP_FILTER_EWA, WP_FILTER_BILINEAR, WP_FILTER_NEAREST};
    wp_image *img[3];
    for (int f = 0; f < 3; f++) {
        o.filter = filters[f];
        img[f] = render(S, S, &mirror, 1, &o);
    }
    double rho = o.size / 2.0;
    for (int y = 0; y < o.size; y++)
        for (int x = 0; x < o.size; x++) {
            double sx, sy;
            if (disc(&o, x, y, &sx, &sy) > 0.95)
                continue;
            for (int kind = 0; kind < 2; kind++) { /* 0 Gaussian, 1 box */
                double ref[3];
                mirror_reference(S, &o, sx, sy, rho, kind ? 16 : 32, !kind, ref);
                for (int c = 0; c < 3; c++) {
                    sum[kind] += ref[c];
                    for (int f = 0; f < 3; f++)
                        err[kind][f] += fabs(wp_image_pixel(img[f], x, y)[c] - ref[c]);
                }
            }
        }
    for (int kind = 0; kind < 2; kind++) {
        for (int f = 0; f < 3; f++)
            err[kind][f] /= sum[kind];
        printf("mirror sphere vs %s: mean |error| / mean: ewa %.4f, bilinear %.4f, "
               "nearest %.4f\n", kind ? "16x16 rays, box" : "32x32 rays, Gaussian pixel",
               err[kind][0], err[kind][1], err[kind][2]);
        CHECK(err[kind][0] < 0.6 * err[kind][1],
              "EWA closer than one bilinear ray per pixel: %.4f vs %.4f", err[kind][0],
              err[kind][1]);
    }
    CHECK(err[0][0] < 0.04, "EWA mirror sphere within 4%% of the Gaussian-weighted rays: %.4f",
          err[0][0]);
    CHECK(err[1][0] < 0.08, "and within 8%% of box-supersampled rays: %.4f", err[1][0]);
    for (int f = 0; f < 3; f++)
        wp_image_destroy(img[f]);
    wp_source_destroy(S);
}

/* The diffuse sphere from a 64 × 32 table of the SH diffuse map (what
 * diffusemap writes) against the SH value itself at each normal. */
static void test_diffuse(void)
{
    static wp_scene sky;
    wp_scene_init(&sky, WP_SCENE_SKY);
    sky.sun_radius = 4;
    sky.sun_radiance = 50;
    wp_source *S = cube_of(wp_scene_eval, &sky, 64);
    wp_error err = {0};
    wp_texels *t = NULL;
    static wp_sh sh;
    wp_source *D = NULL;
    CHECK(wp_texels_create(&t, S, &err) == WP_OK && wp_sh_project(t, 2, &sh, &err) == WP_OK,
          "%s", err.msg);
    CHECK(wp_shade_diffuse_table(&D, &sh, 32, &err) == WP_OK, "%s", err.msg);
    wp_shade_options o;
    wp_shade_options_init(&o);
    o.size = 64;
    wp_shade_sphere diffuse = {1, 0, 0};
    wp_image *img = render(D, S, &diffuse, 1, &o);
    double worst = 0, mean = 0;
    int cnt = 0;
    for (int y = 0; y < o.size; y++)
        for (int x = 0; x < o.size; x++) {
            double sx, sy;
            if (disc(&o, x, y, &sx, &sy) > 0.95)
                continue;
            double n[3], d[3];
            float want[3];
            wp_shade_normal(&o, sx, sy, n, d);
            wp_sh_diffuse(&sh, n, want);
            const float *p = wp_image_pixel(img, x, y);
            for (int c = 0; c < 3; c++) {
                double e = fabs(p[c] - want[c]) / want[c];
                worst = fmax(worst, e);
                mean += e;
                cnt++;
            }
        }
    mean /= cnt;
    printf("diffuse sphere vs SH at the normal: mean %.4f%%, worst %.4f%%\n", 100 * mean,
           100 * worst);
    CHECK(worst < 0.01, "diffuse sphere within 1%% of D(n): worst %.4f", worst);
    /* The same table with more threads: the same image. */
    o.threads = 1;
    wp_image *one = render(D, S, &diffuse, 1, &o);
    o.threads = 3;
    wp_image *three = render(D, S, &diffuse, 1, &o);
    CHECK(!memcmp(one->data, three->data, sizeof(float) * one->stride * (size_t)one->height),
          "thread count does not change the image");
    wp_image_destroy(one);
    wp_image_destroy(three);
    wp_image_destroy(img);
    wp_source_destroy(D);
    wp_texels_destroy(t);
    wp_source_destroy(S);
}

/* Cheap chrome: the colour table by the reflection's elevation; gloss
 * blurs. */
static void test_chrome_and_gloss(void)
{
    static wp_scene g;
    wp_scene_init(&g, WP_SCENE_GRADIENT);
    wp_error err = {0};
    wp_source *T = NULL;
    wp_source_create_fn(&T, 3, wp_scene_eval, &g, &err);
    wp_shade_options o;
    wp_shade_options_init(&o);
    o.size = 32;
    wp_shade_sphere mirror = {0, 1, 0};
    wp_image *img = render(T, T, &mirror, 1, &o);
    double worst = 0;
    for (int y = 0; y < o.size; y++)
        for (int x = 0; x < o.size; x++) {
            double sx, sy;
            if (disc(&o, x, y, &sx, &sy) > 0.9)
                continue;
            double n[3], d[3], r[3];
            float want[3];
            wp_shade_normal(&o, sx, sy, n, d);
            wp_shade_bounce(0, d, n, r);
            wp_gradient_eval(&g, asin(fmax(-1, fmin(1, r[1]))) * 180 / M_PI, want);
            for (int c = 0; c < 3; c++)
                worst = fmax(worst, fabs(wp_image_pixel(img, x, y)[c] - want[c]));
        }
    CHECK(worst < 1e-5, "chrome: the table at the reflection's elevation, worst %g", worst);
    wp_image_destroy(img);
    wp_source_destroy(T);

    static wp_scene grid;
    wp_scene_init(&grid, WP_SCENE_GRID);
    wp_source *S = cube_of(wp_scene_eval, &grid, 64);
    o.size = 64;
    double var[2];
    for (int k = 0; k < 2; k++) {
        wp_shade_sphere sp = {0, 1, k ? 15 : 0};
        img = render(S, S, &sp, 1, &o);
        double s = 0; /* energy of the differences between neighbours */
        for (int y = 16; y < 48; y++)
            for (int x = 16; x < 48; x++) {
                double v = wp_image_pixel(img, x + 1, y)[1] - wp_image_pixel(img, x, y)[1];
                s += v * v;
            }
        var[k] = s;
        wp_image_destroy(img);
    }
    CHECK(var[1] < 0.5 * var[0], "gloss 15 degrees blurs the grid: neighbour differences %g vs %g", var[1],
          var[0]);
    wp_source_destroy(S);
}

static void test_errors(void)
{
    wp_source *S = cube_of(constant_fn, NULL, 8);
    wp_shade_options o;
    wp_shade_options_init(&o);
    wp_shade_sphere sp = {1, 0, 0};
    wp_image *img = NULL;
    wp_error err = {0};
    CHECK(wp_shade_render(S, S, &sp, 0, 3, &o, &img, &err) == WP_ERR_USAGE && !img, "no spheres");
    o.size = 2;
    CHECK(wp_shade_render(S, S, &sp, 1, 3, &o, &img, &err) == WP_ERR_USAGE, "tiny cells");
    wp_source_destroy(S);
}

int main(void)
{
    test_constant();
    test_directions();
    test_mirror_supersampled();
    test_diffuse();
    test_chrome_and_gloss();
    test_errors();
    return check_finish("shade");
}
