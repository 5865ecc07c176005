/* ewa_speed.c — the EWA filter's cost against bilinear on the
 * conversions that matter: a 4096 × 2048 latitude-longitude map to cube
 * faces of 1024 (about 1:1 at the horizon) and 256 (4:1 minification),
 * and back. Prints wall-clock seconds per conversion, best of a few runs.
 * Not a test: `meson test -C build --benchmark` or run it directly, with
 * an optional thread count (default 1, so numbers compare across
 * machines) and an optional latlong height (default 2048). A third
 * argument, a filter name, runs each conversion once with that filter
 * alone: for instruction counts, which a shared machine does not disturb,
 *     valgrind --tool=callgrind --toggle-collect='timed*' \
 *         build/tests/ewa_speed 1 512 ewa 1
 * (and the same with bilinear) counts the conversions only, not the
 * making of the inputs. A fourth argument, 0–3, runs that conversion
 * alone (in the order printed), and it prints the output pixel count:
 * instructions per output pixel are callgrind's total over it.
 *
 * Measured so (H = 512, one thread, an AVX2 machine), instructions per
 * output pixel, and EWA's over bilinear's (before: the projections'
 * Jacobians filled per pixel into [i][3][2] and [i][2][3] arrays; now
 * rows of one array per entry, wp_jac_row, in the rows' vectorised loops):
 *   conversion                          bilinear    EWA          before
 *   0 latlong → cube 256 (1:1)             116      534 (4.6×)   119  664 (5.6×)
 *   1 latlong → cube 64 (4:1)              136      760 (5.6×)   140  890 (6.3×)
 *   3 cube 256 → latlong 256×128 (4:1)     135      689 (5.1×)   189  800 (4.2×)
 * The Jacobians' share, EWA's to_dir_row + from_dir_row + chain over
 * bilinear's to_dir_row + from_dir_row: 27, 28 and 28 a pixel (before
 * 149, 150 and 85); to_dir 7.7, 8.0, 4.3, from_dir 7.2, 7.5, 11.6, chain
 * 12.1, 12.3, 12.1. Case 3's bilinear fell with the cube's branch-free
 * inverse (from_dir_row 69 → 20).
 * With 2 … 4 texels across (the level choice before WP__EWA_MINOR = 4),
 * the walks gave 958 and 888 in
 * cases 1 and 3: the wider level choice is cheaper at 4:1, as fewer
 * pixels blend two levels. Of the 958 then: 473 the per-pixel loop with
 * its level walks inlined (a box at most 4 texels wide is walked two
 * rows a vector, wider ones 8 texels a row), 139 the scalar per-pixel
 * setup (level, plane, position per pass), 136 the vectorised setup (SVD
 * 41, footprints, plans and the walks' packed numbers 95), 186 the
 * directions and positions with their Jacobians, 15 the rest. In case 0
 * the per-pixel loop is 270, the setup 85 + 117. The cost per pixel is
 * mostly per texel row and per pixel, not per texel: 4 … 8 texels across
 * the footprint at the chosen level and up to 16 times that along (the
 * eccentricity clamp) where a latlong's rows converge to its poles.
 * The pyramids of ewa_speed 1 512 (a 1024 × 512 latlong and a 256 cube)
 * take 0.146G instructions (0.44G before the fill's fast paths; the
 * whole program's total 0.54G, from 0.84G), 88 % of them the borders'
 * fill (116 texels around every level, or the level's size where that is
 * less: 0.51M latlong and 0.94M cube texels): 117M the cube's runs
 * (source.c's fit_run and fill_run; 85M of it the bilinear reads with
 * their taps, 7M the fits' directions), the rest the runs' bookkeeping
 * and the latlong's row copies; the reduction itself is 11 %.
 * End to end, cube2latlong -j 1 from a 1024 cube (16-bit PNG, 6x1) to
 * 512 × 256 counts 3.19G instructions with EWA against 2.46G bilinear
 * (3.96G and 2.47G before), the pyramid 0.59G of them (1.35G before).
 */
#include "bench.h"
#include "wp_resample.h"
#include "wp_scene.h"

#include <stdio.h>
#include <stdlib.h>
#include <time.h>

static wp_status die(const wp_error *err)
{
    bench_die("ewa_speed", err);
}

/* Best of `runs` conversions of src into dst with filter f, seconds.
 * Not inlined, so that callgrind can count it alone. */
__attribute__((noinline)) static double timed(const wp_source *src, const wp_proj *dst, wp_filter f,
                    int threads, int runs)
{
    wp_error err;
    wp_image *out[6] = {0};
    for (int i = 0; i < dst->cls->planes; i++)
        if (wp_image_create(&out[i], dst->width, dst->height, src->channels, &err))
            die(&err);
    wp_resample_options o;
    wp_resample_options_init(&o);
    o.filter = f;
    o.threads = threads;
    double best = 1e30;
    for (int r = 0; r < runs; r++) {
        double t0 = bench_now();
        if (wp_resample(src, dst, out, &o, &err) != WP_OK)
            die(&err);
        double t = bench_now() - t0;
        best = t < best ? t : best;
    }
    for (int i = 0; i < dst->cls->planes; i++)
        wp_image_destroy(out[i]);
    return best;
}

static int only = -1; /* a filter to run alone, once */
static int which = -1; /* a conversion to run alone */
static int count;      /* conversions so far */

static void compare(const char *what, const wp_source *src, const wp_proj *dst,
                    int threads)
{
    if (which >= 0 && count++ != which)
        return;
    if (only >= 0) {
        long n = (long)dst->width * dst->height * dst->cls->planes;
        printf("%-34s %s %7.3f s, %ld output pixels\n", what,
               wp_filter_name((wp_filter)only),
               timed(src, dst, (wp_filter)only, threads, 1), n);
        return;
    }
    double b = timed(src, dst, WP_FILTER_BILINEAR, threads, 3);
    double e = timed(src, dst, WP_FILTER_EWA, threads, 3);
    printf("%-34s bilinear %7.3f s   ewa %7.3f s   ratio %.2f\n", what, b, e, e / b);
}

int main(int argc, char **argv)
{
    int threads = argc > 1 ? atoi(argv[1]) : 1;
    int H = argc > 2 ? atoi(argv[2]) : 2048;
    if (argc > 3 && (only = wp_filter_parse(argv[3])) < 0) {
        fprintf(stderr, "ewa_speed: %s: unknown filter\n", argv[3]);
        return 64;
    }
    if (argc > 4)
        which = atoi(argv[4]);
    wp_error err;
    wp_scene sky;
    wp_scene_init(&sky, WP_SCENE_SKY);
    wp_source *fn;
    if (wp_source_create_fn(&fn, 3, wp_scene_eval, &sky, &err))
        die(&err);

    wp_proj ll;
    if (wp_proj_init(&ll, &wp_proj_latlong, 2 * H, H, &err))
        die(&err);
    wp_image *img[1];
    if (wp_image_create(&img[0], 2 * H, H, 3, &err))
        die(&err);
    wp_resample_options o;
    wp_resample_options_init(&o);
    o.filter = WP_FILTER_NEAREST;
    if (wp_resample(fn, &ll, img, &o, &err))
        die(&err);
    wp_source *src;
    double t0 = bench_now();
    if (wp_source_create(&src, &ll, img, &err))
        die(&err);
    double t1 = bench_now();
    if (wp_source_build_pyramid(src, &err))
        die(&err);
    double t2 = bench_now();
    printf("latlong %d×%d, %d thread(s): source %.3f s, pyramid %.3f s\n", 2 * H, H,
           threads, t1 - t0, t2 - t1);

    char what[64];
    int sizes[2] = {H / 2, H / 8};
    for (int k = 0; k < 2; k++) {
        wp_proj cube;
        wp_proj_init(&cube, &wp_proj_cube, sizes[k], sizes[k], &err);
        snprintf(what, sizeof what, "latlong → cube 6×%d²", sizes[k]);
        compare(what, src, &cube, threads);
    }

    /* And back: a cube of 1024 to latlongs of 4096 and 1024. */
    wp_proj cube;
    wp_proj_init(&cube, &wp_proj_cube, H / 2, H / 2, &err);
    wp_image *faces[6];
    for (int i = 0; i < 6; i++)
        if (wp_image_create(&faces[i], H / 2, H / 2, 3, &err))
            die(&err);
    if (wp_resample(fn, &cube, faces, &o, &err))
        die(&err);
    wp_source *csrc;
    if (wp_source_create(&csrc, &cube, faces, &err) ||
        wp_source_build_pyramid(csrc, &err))
        die(&err);
    int lh[2] = {H, H / 4};
    for (int k = 0; k < 2; k++) {
        wp_proj out;
        wp_proj_init(&out, &wp_proj_latlong, 2 * lh[k], lh[k], &err);
        snprintf(what, sizeof what, "cube 6×%d² → latlong %d×%d", H / 2, 2 * lh[k], lh[k]);
        compare(what, csrc, &out, threads);
    }

    wp_source_destroy(csrc);
    for (int i = 0; i < 6; i++)
        wp_image_destroy(faces[i]);
    wp_source_destroy(src);
    wp_image_destroy(img[0]);
    wp_source_destroy(fn);
    return 0;
}
