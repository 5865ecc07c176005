/* lighting.c — diffusemap's and mipcube's methods, timed and measured
 * against the brute-force integral over every input texel, for cube inputs
 * of 256- and 1024-pixel faces (made with EWA from Poly Haven's
 * venice_sunset_1k.hdr when $WORLDPROJ_DATA has it, else from envgen's
 * sky). Errors are at 200 evenly spread directions (diffuse) or texel
 * centres (mipcube levels): mean |error| over the mean reference value, and
 * the worst |error| over the largest value.
 * Run: build/tests/bench_lighting [FACE ...]; not a test.
 */
#include "worldproj.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#define NDIR 200

static double now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return t.tv_sec + 1e-9 * t.tv_nsec;
}

static void dirs(double d[NDIR][3])
{
    for (int i = 0; i < NDIR; i++) {
        double z = 1 - (i + 0.5) * 2 / NDIR, r = sqrt(1 - z * z), a = i * 2.399963229728653;
        d[i][0] = r * cos(a), d[i][1] = z, d[i][2] = r * sin(a);
    }
}

static void errors(const float *got, const float *ref, double *mean, double *worst)
{
    /* unused entries are zero in both */
    double se = 0, sv = 0, mx = 0, mv = 0;
    for (int i = 0; i < NDIR * 3; i++) {
        se += fabs(got[i] - ref[i]);
        sv += fabs(ref[i]);
        mx = fmax(mx, fabs(got[i] - ref[i]));
        mv = fmax(mv, fabs(ref[i]));
    }
    *mean = se / sv;
    *worst = mx / mv;
}

static wp_source *input(int face)
{
    wp_error err = {0};
    const char *data = getenv("WORLDPROJ_DATA");
    char path[4096];
    snprintf(path, sizeof path, "%s/polyhaven/venice_sunset_1k.hdr", data ? data : ".");
    wp_image *img = NULL, *faces[6] = {0};
    wp_read_options ro;
    wp_read_options_init(&ro);
    wp_source *src = NULL, *cube = NULL;
    static wp_scene sc;
    wp_proj ll;
    if (data && wp_image_read(&img, path, &ro, &err) == WP_OK) {
        wp_proj_init(&ll, &wp_proj_latlong, img->width, img->height, &err);
        wp_image *imgs[1] = {img};
        wp_source_create(&src, &ll, imgs, &err);
        wp_source_build_pyramid(src, &err);
        wp_image_destroy(img);
    } else {
        wp_scene_init(&sc, WP_SCENE_SKY);
        wp_source_create_fn(&src, 3, wp_scene_eval, &sc, &err);
    }
    wp_proj p;
    wp_proj_init(&p, &wp_proj_cube, face, face, &err);
    for (int f = 0; f < 6; f++)
        wp_image_create(&faces[f], face, face, 3, &err);
    wp_resample_options o;
    wp_resample_options_init(&o);
    o.filter = src->fn ? WP_FILTER_SUPERSAMPLE : WP_FILTER_EWA;
    wp_resample(src, &p, faces, &o, &err);
    wp_source_create(&cube, &p, faces, &err);
    for (int f = 0; f < 6; f++)
        wp_image_destroy(faces[f]);
    wp_source_destroy(src);
    return cube;
}

static void bench(int face)
{
    wp_error err = {0};
    double d[NDIR][3];
    dirs(d);
    wp_source *src = input(face);
    wp_texels *all = NULL, *red = NULL;
    double t0 = now();
    wp_texels_create(&all, src, &err);
    double t_list = now() - t0;
    static float ref[NDIR * 3], got[NDIR * 3];
    t0 = now();
    for (int i = 0; i < NDIR; i++)
        wp_convolve_diffuse(all, d[i], ref + 3 * i);
    double t_brute = (now() - t0) * 2048 / NDIR; /* per 64x32 map */
    printf("\n== input cube of %d-pixel faces (%zu texels)\n", face, all->count);
    printf("diffusemap (64x32 map)             time        mean err  worst err\n");
    printf("  brute force, every texel         %8.3f s   (reference)\n", t_brute + t_list);
    wp_sh sh;
    for (int order = 2; order <= 4; order += 2) {
        t0 = now();
        wp_sh_project(all, order, &sh, &err);
        double t = now() - t0 + t_list;
        for (int i = 0; i < NDIR; i++)
            wp_sh_diffuse(&sh, d[i], got + 3 * i);
        double m, w;
        errors(got, ref, &m, &w);
        printf("  SH order %d                       %8.3f s   %7.3f%%  %7.3f%%\n", order, t,
               100 * m, 100 * w);
    }
    for (int rf = 32; rf <= 128; rf *= 2) {
        t0 = now();
        wp_texels_create_reduced(&red, src, rf, 0, &err);
        double t_red = now() - t0;
        t0 = now();
        for (int i = 0; i < NDIR; i++)
            wp_convolve_diffuse(red, d[i], got + 3 * i);
        double t_map = t_red + (now() - t0) * 2048 / NDIR;
        double m, w;
        errors(got, ref, &m, &w);
        printf("  exact on a %3d-pixel cube        %8.3f s   %7.3f%%  %7.3f%%\n", rf, t_map,
               100 * m, 100 * w);
        wp_texels_destroy(red);
    }

    /* mipcube ggx, 256-pixel output faces. */
    int out_face = 256;
    wp_prefilter_options opt;
    wp_prefilter_options_init(&opt);
    opt.face = out_face;
    wp_image *lv[6 * 16] = {0};
    int levels = 0;
    printf("mipcube ggx, %d-pixel faces        time        per level L: mean / worst err, %%\n",
           out_face);
    for (int samples = 32; samples <= 128; samples *= 2) {
        opt.samples = samples;
        t0 = now();
        wp_prefilter_cube(src, &opt, lv, &levels, &err);
        double t = now() - t0;
        printf("  %3d samples                      %8.3f s  ", samples, t);
        for (int L = 1; L < levels; L++) {
            wp_lobe lobe = wp_prefilter_lobe(WP_PREFILTER_GGX, L, levels, out_face);
            /* At up to NDIR texel centres of the level, spread evenly
             * (a level is compared where it is defined, not where a
             * reader would interpolate it). */
            int n = out_face >> L;
            long total = 6L * n * n, step = total > NDIR ? total / NDIR : 1;
            int k = 0;
            memset(got, 0, sizeof got);
            memset(ref, 0, sizeof ref);
            for (long q = 0; q < total && k < NDIR; q += step, k++) {
                int f = (int)(q / ((long)n * n)), x = (int)(q % n), y = (int)(q / n % n);
                double dd[3];
                wp_proj p;
                wp_proj_init(&p, &wp_proj_cube, n, n, &err);
                wp_proj_to_dir(&p, f, x + 0.5, y + 0.5, dd, NULL);
                wp_convolve_lobe(all, &lobe, dd, ref + 3 * k);
                memcpy(got + 3 * k, wp_image_pixel(lv[L * 6 + f], x, y), 3 * sizeof(float));
            }
            double m, w;
            errors(got, ref, &m, &w);
            printf(" L%d %.1f/%.1f", L, 100 * m, 100 * w);
        }
        printf("\n");
        for (int i = 0; i < levels * 6; i++) {
            wp_image_destroy(lv[i]);
            lv[i] = NULL;
        }
    }
    t0 = now();
    {
        wp_lobe lobe = wp_prefilter_lobe(WP_PREFILTER_GGX, 4, levels, out_face);
        for (int i = 0; i < NDIR; i++)
            wp_convolve_lobe(all, &lobe, d[i], ref + 3 * i);
    }
    double per = (now() - t0) / NDIR;
    printf("  brute force, every texel: %.2g s per output texel, %.0f s for the pyramid\n",
           per, per * 6.0 * out_face * out_face * 4 / 3);
    wp_texels_destroy(all);
    wp_source_destroy(src);
}

int main(int argc, char **argv)
{
    printf("lighting benchmark (mean and worst |error| against the brute force; see "
           "tests/bench/lighting.c)\n");
    if (argc > 1)
        for (int i = 1; i < argc; i++)
            bench(atoi(argv[i]));
    else {
        bench(256);
        bench(1024);
    }
    return 0;
}
