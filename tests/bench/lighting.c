/* lighting.c — diffusemap's and mipcube's methods, timed and measured
 * against the brute-force integral over every input texel, for cube inputs
 * of 256- and 512-pixel faces by default (made with EWA from Poly Haven's
 * venice_sunset_1k.hdr when $WORLDPROJ_DATA has it, else from envgen's
 * sky). Errors are at 200 evenly spread directions (diffuse) or texel
 * centres (mipcube levels): mean |error| over the mean reference value, and
 * the worst |error| over the largest value. Times: wall clock and the
 * process's CPU time (both threads), which is steadier on a shared machine.
 * envshade: the default sheet (five 128-pixel spheres) from the same cube,
 * timed, and its mirror sphere against 16 x 16 reflected rays per pixel
 * weighted as EWA's pixel footprint (a Gaussian of sigma 1/2 pixel). A
 * 1024-pixel input also gets a mipcube of 1024-pixel faces (errors at 50
 * texels per level).
 * Run: build/tests/bench_lighting [FACE ...] (default 256 512); not a test. PARTS (a
 * variable of the environment: any of diffuse, mipcube, bigcube (the
 * 1024-pixel mipcube), envshade; default all) limits what runs.
 */
#include "bench.h"
#include "worldproj.h"
#include "../mirror_reference.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#define NDIR 200

static double cpu(void)
{
    struct timespec t;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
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

static bool part(const char *name)
{
    const char *p = getenv("PARTS");
    return !p || strstr(p, name);
}

/* mipcube ggx of out_face-pixel faces against the brute force at up to
 * ndir texel centres per level. */
static void mipcube_rows(const wp_source *src, const wp_texels *all, int out_face, int ndir)
{
    wp_error err = {0};
    static float ref[NDIR * 3], got[NDIR * 3];
    wp_prefilter_options opt;
    wp_prefilter_options_init(&opt);
    opt.face = out_face;
    wp_image *lv[6 * 16] = {0};
    int levels = 0;
    printf("mipcube ggx, %d-pixel faces       time        per level L: mean / worst err, %%\n",
           out_face);
    {
        double t0 = bench_now(), c0 = cpu();
        wp_prefilter_cube((wp_source *)src, &opt, lv, &levels, &err);
        double t = bench_now() - t0, tc = cpu() - c0;
        printf("  tree walk              %8.3f s (CPU %.3f s) ", t, tc);
        for (int L = 1; L < levels; L++) {
            wp_lobe lobe = wp_prefilter_lobe(WP_PREFILTER_GGX, L, levels, out_face);
            /* At up to ndir texel centres of the level, spread evenly
             * (a level is compared where it is defined, not where a
             * reader would interpolate it). */
            int n = out_face >> L;
            long total = 6L * n * n, step = total > ndir ? total / ndir : 1;
            int k = 0;
            memset(got, 0, sizeof got);
            memset(ref, 0, sizeof ref);
            for (long q = 0; q < total && k < ndir; q += step, k++) {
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
            printf(" L%d %.2f/%.2f", L, 100 * m, 100 * w);
            fflush(stdout);
        }
        printf("\n");
        for (int i = 0; i < levels * 6; i++) {
            wp_image_destroy(lv[i]);
            lv[i] = NULL;
        }
    }
}

static void envshade_rows(wp_source *src, const wp_texels *all)
{
    wp_error err = {0};
    wp_source_build_pyramid(src, &err);
    static wp_sh sh;
    wp_source *D = NULL;
    wp_shade_sphere sp[WP_SHADE_MAX_SPHERES];
    int count = wp_shade_default_spheres(sp);
    wp_shade_options o;
    wp_shade_options_init(&o);
    wp_image *img = NULL;
    double t0 = bench_now();
    wp_sh_project(all, 2, &sh, &err);
    wp_shade_diffuse_table(&D, &sh, 32, &err);
    double t_d = bench_now() - t0;
    t0 = bench_now();
    wp_shade_render(D, src, sp, count, 3, &o, &img, &err);
    double t_r = bench_now() - t0;
    printf("envshade (5 spheres of 128 pixels) time        mirror sphere vs 256 rays/pixel\n");
    double e[2] = {0, 0}, sum = 0, rho = o.radius_fraction * o.size / 2;
    wp_image *one = NULL;
    for (int f = 0; f < 2; f++) { /* EWA (the sheet's last sphere), one bilinear ray */
        if (f == 1) {
            o.filter = WP_FILTER_BILINEAR;
            wp_shade_render(D, src, &sp[count - 1], 1, 3, &o, &one, &err);
        }
        const wp_image *im = f ? one : img;
        int x0 = f ? 0 : (count - 1) * o.size;
        for (int y = 0; y < o.size; y++)
            for (int x = 0; x < o.size; x++) {
                double sx = (x + 0.5 - o.size / 2.0) / rho, sy = (o.size / 2.0 - (y + 0.5)) / rho;
                if (hypot(sx, sy) > 0.95)
                    continue;
                double ref[3];
                mirror_reference(src, &o, sx, sy, rho, 16, 1, ref);
                for (int c = 0; c < 3; c++) {
                    e[f] += fabs(wp_image_pixel(im, x0 + x, y)[c] - ref[c]);
                    if (f == 0)
                        sum += ref[c];
                }
            }
    }
    printf("  D table (SH order 2, 64x32)      %8.3f s\n", t_d);
    printf("  the sheet, EWA                   %8.3f s   mean err %.2f%%\n", t_r, 100 * e[0] / sum);
    printf("  one bilinear ray per pixel                   mean err %.2f%%\n", 100 * e[1] / sum);
    wp_image_destroy(img);
    wp_image_destroy(one);
    wp_source_destroy(D);
}

static void bench(int face)
{
    wp_error err = {0};
    double d[NDIR][3];
    dirs(d);
    wp_source *src = input(face);
    wp_texels *all = NULL, *red = NULL;
    double t0 = bench_now();
    wp_texels_create(&all, src, &err);
    double t_list = bench_now() - t0;
    static float ref[NDIR * 3], got[NDIR * 3];
    printf("\n== input cube of %d-pixel faces (%zu texels)\n", face, all->count);
    if (part("diffuse")) {
        t0 = bench_now();
        for (int i = 0; i < NDIR; i++)
            wp_convolve_diffuse(all, d[i], ref + 3 * i);
        double t_brute = (bench_now() - t0) * 2048 / NDIR; /* per 64x32 map */
        printf("diffusemap (64x32 map)             time        mean err  worst err\n");
        printf("  brute force, every texel         %8.3f s   (reference)\n", t_brute + t_list);
        wp_sh sh;
        for (int order = 2; order <= 4; order += 2) {
            t0 = bench_now();
            double c0 = cpu();
            wp_sh_project_source(src, order, &sh, &err);
            double t = bench_now() - t0, tc = cpu() - c0;
            for (int i = 0; i < NDIR; i++)
                wp_sh_diffuse(&sh, d[i], got + 3 * i);
            double m, w;
            errors(got, ref, &m, &w);
            printf("  SH order %d                       %8.3f s   %7.3f%%  %7.3f%%  (CPU %.3f s)\n",
                   order, t, 100 * m, 100 * w, tc);
        }
        for (int rf = 32; rf <= 128; rf *= 2) {
            t0 = bench_now();
            double c0 = cpu();
            wp_texels_create_reduced(&red, src, rf, 0, &err);
            double t_red = bench_now() - t0, c_red = cpu() - c0;
            t0 = bench_now();
            c0 = cpu();
            for (int i = 0; i < NDIR; i++)
                wp_convolve_diffuse(red, d[i], got + 3 * i);
            double t_map = t_red + (bench_now() - t0) * 2048 / NDIR;
            double c_map = c_red + (cpu() - c0) * 2048 / NDIR;
            double m, w;
            errors(got, ref, &m, &w);
            printf("  exact on a %3d-pixel cube        %8.3f s   %7.3f%%  %7.3f%%  (CPU %.3f s)\n",
                   rf, t_map, 100 * m, 100 * w, c_map);
            wp_texels_destroy(red);
        }
    }
    if (part("mipcube")) {
        mipcube_rows(src, all, 256, NDIR);
        t0 = bench_now();
        wp_lobe lobe = wp_prefilter_lobe(WP_PREFILTER_GGX, 4, 9, 256);
        for (int i = 0; i < NDIR; i++)
            wp_convolve_lobe(all, &lobe, d[i], ref + 3 * i);
        double per = (bench_now() - t0) / NDIR;
        printf("  brute force, every texel: %.2g s per output texel, %.0f s for the pyramid\n",
               per, per * 6.0 * 256 * 256 * 4 / 3);
    }
    if (face >= 1024 && part("bigcube"))
        mipcube_rows(src, all, 1024, 50);
    if (part("envshade"))
        envshade_rows(src, all);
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
        bench(512);
    }
    return 0;
}
