/* test_prefilter.c — prefiltered cubes against the brute-force integral
 * over every input texel: per-level error and energy for phong, ggx and
 * charlie,
 * box levels as plain 2×2 reductions, constants kept constant. */
#include "check.h"
#include "worldproj.h"

#include <string.h>
#include <time.h>

/* A latlong (2h × h) of envgen's sky with a wide, dim sun (so that a
 * small input still resolves it). */
static wp_source *sky(int h)
{
    static wp_scene sc;
    wp_scene_init(&sc, WP_SCENE_SKY);
    sc.sun_radius = 4;
    sc.sun_radiance = 50;
    wp_error err = {0};
    wp_source *fn = NULL, *src = NULL;
    wp_proj p;
    wp_image *img = NULL;
    wp_proj_init(&p, &wp_proj_latlong, 2 * h, h, &err);
    wp_image_create(&img, 2 * h, h, 3, &err);
    wp_source_create_fn(&fn, 3, wp_scene_eval, &sc, &err);
    wp_resample_options ro;
    wp_resample_options_init(&ro);
    ro.filter = WP_FILTER_SUPERSAMPLE;
    wp_image *imgs[1] = {img};
    CHECK(wp_resample(fn, &p, imgs, &ro, &err) == WP_OK, "%s", err.msg);
    CHECK(wp_source_create(&src, &p, imgs, &err) == WP_OK, "%s", err.msg);
    wp_source_build_pyramid(src, &err);
    wp_image_destroy(img);
    wp_source_destroy(fn);
    return src;
}

static double now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return t.tv_sec + 1e-9 * t.tv_nsec;
}

/* Solid-angle mean of channel 0 over a cube level. */
static double cube_mean(wp_image *const f[6], const wp_texels *ref, double *refmean)
{
    wp_proj p;
    wp_error err = {0};
    wp_proj_init(&p, &wp_proj_cube, f[0]->width, f[0]->width, &err);
    wp_texels *t = NULL;
    const float *data[6];
    (void)data;
    wp_source *s = NULL;
    wp_source_create(&s, &p, f, &err);
    wp_texels_create(&t, s, &err);
    double a = 0, m = 0;
    for (size_t k = 0; k < t->count; k++) {
        a += t->weight[k];
        m += t->weight[k] * t->value[k * 3];
    }
    double ra = 0, rm = 0;
    for (size_t k = 0; k < ref->count; k++) {
        ra += ref->weight[k];
        rm += ref->weight[k] * ref->value[k * 3];
    }
    *refmean = rm / ra;
    wp_texels_destroy(t);
    wp_source_destroy(s);
    return m / a;
}

static void lobes(wp_prefilter_kind kind, int face)
{
    wp_error err = {0};
    wp_source *src = sky(128);
    wp_texels *ref = NULL;
    wp_texels_create(&ref, src, &err);
    wp_prefilter_options opt;
    wp_prefilter_options_init(&opt);
    opt.kind = kind;
    opt.face = face;
    wp_image *out[6 * 16] = {0};
    int levels = 0;
    double t0 = now();
    CHECK(wp_prefilter_cube(src, &opt, out, &levels, &err) == WP_OK, "%s", err.msg);
    double t1 = now();
    printf("%s, %d faces from a 256x128 sky: %.3f s; per level: rms "
           "and max error vs brute force (of the mean, of the maximum), energy\n",
           wp_prefilter_name(kind), face, t1 - t0);
    for (int L = 1; L < levels; L++) {
        wp_lobe lobe = wp_prefilter_lobe(kind, L, levels, face);
        wp_proj p;
        wp_proj_init(&p, &wp_proj_cube, face >> L, face >> L, &err);
        double se = 0, sv = 0, emax = 0, vmax = 0;
        long n = 0;
        for (int f = 0; f < 6; f++)
            for (int y = 0; y < p.height; y++)
                for (int x = 0; x < p.width; x++) {
                    double d[3];
                    float v[3];
                    wp_proj_to_dir(&p, f, x + 0.5, y + 0.5, d, NULL);
                    wp_convolve_lobe(ref, &lobe, d, v);
                    const float *o = wp_image_pixel(out[L * 6 + f], x, y);
                    for (int c = 0; c < 3; c++) {
                        se += (o[c] - v[c]) * (o[c] - v[c]);
                        emax = fmax(emax, fabs(o[c] - v[c]));
                        vmax = fmax(vmax, v[c]);
                        sv += v[c];
                        n++;
                    }
                }
        double rms = sqrt(se / n) / (sv / n), refmean;
        double mean = cube_mean(&out[L * 6], ref, &refmean);
        printf("  level %d (%4d, %s %-8.4g) rms %.4f max %.4f energy %.4f\n", L,
               face >> L, kind != WP_PREFILTER_PHONG ? "roughness" : "exponent",
               lobe.param, rms, emax / vmax, mean / refmean);
        /* Measured: rms 0.2-1.2% of the mean and max 0.2-1.0% of the
         * maximum, except ggx level 1 of 64-pixel faces (rms 3.4%, max
         * 1.4%), whose lobe spans three texels of this 256x128 input
         * around a sun 150 times brighter than the sky: resolution, not
         * the tree. (Filtered importance sampling, the method before,
         * gave 1-3.6% rms with 64 samples, 0.7-1.8% with 256.) */
        /* charlie, level 1 (roughness 0.2-0.25): rms 2.0-2.6%, max
         * 3.1-5.2%; its ring near the horizon is narrower than the
         * level's texels and varies fast across the tree's nodes; from
         * level 2 on under 1%. */
        bool ring = kind == WP_PREFILTER_CHARLIE && L == 1;
        CHECK(rms < 0.04, "%s level %d: rms error %.4f", wp_prefilter_name(kind), L, rms);
        CHECK(emax / vmax < (ring ? 0.06 : 0.02), "%s level %d: max error %.4f of the maximum",
              wp_prefilter_name(kind), L, emax / vmax);
        /* Energy from one value per texel: coarse levels sample a
         * smooth function at few points. */
        /* (charlie's 1-pixel level: six values of a function with a ring
         * are a poor sample of its mean; measured 1.04) */
        bool one = kind == WP_PREFILTER_CHARLIE && (face >> L) == 1;
        CHECK(fabs(mean / refmean - 1) < (one ? 0.05 : 0.02), "%s level %d: energy %.4f",
              wp_prefilter_name(kind), L, mean / refmean);
    }
    for (int i = 0; i < levels * 6; i++)
        wp_image_destroy(out[i]);
    wp_texels_destroy(ref);
    wp_source_destroy(src);
}

static void box_and_constant(void)
{
    wp_error err = {0};
    wp_source *src = sky(64);
    wp_prefilter_options opt;
    wp_prefilter_options_init(&opt);
    opt.kind = WP_PREFILTER_BOX;
    opt.face = 16;
    wp_image *out[6 * 16] = {0};
    int levels = 0;
    CHECK(wp_prefilter_cube(src, &opt, out, &levels, &err) == WP_OK, "%s", err.msg);
    CHECK(levels == 5, "16-pixel faces give 5 levels, got %d", levels);
    double worst = 0;
    for (int L = 1; L < levels; L++)
        for (int f = 0; f < 6; f++)
            for (int y = 0; y < out[L * 6]->height; y++)
                for (int x = 0; x < out[L * 6]->width; x++) {
                    const wp_image *a = out[(L - 1) * 6 + f];
                    double m = 0.25 * (wp_image_pixel(a, 2 * x, 2 * y)[0] +
                                       wp_image_pixel(a, 2 * x + 1, 2 * y)[0] +
                                       wp_image_pixel(a, 2 * x, 2 * y + 1)[0] +
                                       wp_image_pixel(a, 2 * x + 1, 2 * y + 1)[0]);
                    worst = fmax(worst, fabs(m - wp_image_pixel(out[L * 6 + f], x, y)[0]));
                }
    CHECK(worst < 1e-5, "box levels are 2x2 reductions: %g", worst);
    for (int i = 0; i < levels * 6; i++)
        wp_image_destroy(out[i]);
    wp_source_destroy(src);

    /* A constant stays constant through every lobe level. */
    wp_image *img = NULL;
    wp_proj p;
    wp_proj_init(&p, &wp_proj_latlong, 64, 32, &err);
    wp_image_create(&img, 64, 32, 1, &err);
    for (int i = 0; i < 64 * 32; i++)
        img->data[i] = 0.75f;
    wp_image *imgs[1] = {img};
    wp_source_create(&src, &p, imgs, &err);
    for (int k = WP_PREFILTER_PHONG; k <= WP_PREFILTER_CHARLIE; k++) {
        opt.kind = (wp_prefilter_kind)k;
        CHECK(wp_prefilter_cube(src, &opt, out, &levels, &err) == WP_OK, "%s", err.msg);
        double dev = 0;
        for (int i = 0; i < levels * 6; i++) {
            for (int j = 0; j < out[i]->width * out[i]->height; j++)
                dev = fmax(dev, fabs(out[i]->data[j] - 0.75));
            wp_image_destroy(out[i]);
        }
        CHECK(dev < 1e-4, "%s: a constant deviates by %g", wp_prefilter_name(opt.kind), dev);
    }
    wp_image_destroy(img);
    wp_source_destroy(src);
}

/* The same result for any number of threads (the engine's fixed split). */
static void threads_agree(void)
{
    wp_error err = {0};
    wp_source *src = sky(64);
    wp_prefilter_options opt;
    wp_prefilter_options_init(&opt);
    opt.face = 16;
    wp_image *a[6 * 16] = {0}, *b[6 * 16] = {0};
    int la = 0, lb = 0;
    opt.threads = 1;
    CHECK(wp_prefilter_cube(src, &opt, a, &la, &err) == WP_OK, "%s", err.msg);
    opt.threads = 3;
    CHECK(wp_prefilter_cube(src, &opt, b, &lb, &err) == WP_OK, "%s", err.msg);
    CHECK(la == lb, "levels %d and %d", la, lb);
    long differ = 0;
    for (int i = 0; i < la * 6; i++) {
        for (int j = 0; j < a[i]->height; j++)
            differ += memcmp(wp_image_pixel(a[i], 0, j), wp_image_pixel(b[i], 0, j),
                             sizeof(float) * 3 * (size_t)a[i]->width) != 0;
        wp_image_destroy(a[i]);
        wp_image_destroy(b[i]);
    }
    CHECK(differ == 0, "1 and 3 threads differ in %ld rows", differ);
    wp_source_destroy(src);
}

int main(void)
{
    box_and_constant();
    threads_agree();
    lobes(WP_PREFILTER_PHONG, 16);
    lobes(WP_PREFILTER_GGX, 16);
    lobes(WP_PREFILTER_GGX, 64);
    lobes(WP_PREFILTER_CHARLIE, 16);
    lobes(WP_PREFILTER_CHARLIE, 32);
    return check_finish("prefilter");
}
