/* gather_floor.c — how close the engine's compute comes to the floor.
 *
 * The floor is a table-driven bilinear gather for the reference
 * case, a 4096 × 2048 RGB float latitude-longitude map to six 1024² cube
 * faces: a table, built beforehand and not timed, holds for every output
 * pixel the offset of its top-left input texel and its two bilinear
 * fractions (12 bytes); the timed loop only reads the table, four texels
 * and writes the pixel. Nothing can do the conversion with less work per
 * pixel (FFmpeg's v360 does this after building a 96-byte-per-pixel table).
 *
 * Then the engine (wp_resample, bilinear, no table: every direction and
 * position computed on the fly) on the same source and output, with one
 * thread and with two, and the reverse conversion (cube to latlong). Each
 * time is the best of RUNS runs (default 5; I/O is not part of any of it).
 *
 *   gather_floor [RUNS]
 *
 * Prints one line per measurement and the ratios the issue asks about:
 * engine / floor (target ≤ 3) and 1 thread / 2 threads (target ≥ 1.7).
 */
#include "bench.h"
#include "wp_resample.h"

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#define LL_W 4096
#define LL_H 2048
#define FACE 1024
#define CH 3

static void die(const wp_error *err)
{
    bench_die("gather_floor", err);
}

typedef struct tap {
    int32_t offset; /* floats from the plane's origin to the top-left texel */
    float fx, fy;
} tap;

/* The timed floor: one thread, table in, pixels out. */
static void gather(const tap *table, size_t n, const float *origin, ptrdiff_t stride,
                   float *out)
{
    for (size_t i = 0; i < n; i++) {
        const float *p = origin + table[i].offset, *q = p + stride;
        float fx = table[i].fx, fy = table[i].fy;
        for (int c = 0; c < CH; c++) {
            float top = p[c] + fx * (p[c + CH] - p[c]);
            float bot = q[c] + fx * (q[c + CH] - q[c]);
            out[i * CH + (size_t)c] = top + fy * (bot - top);
        }
    }
}

static double time_engine(const wp_source *src, const wp_proj *dst, wp_image *out[],
                          int threads, int runs)
{
    wp_error err = {0};
    wp_resample_options o;
    wp_resample_options_init(&o);
    o.threads = threads;
    double best = 1e30;
    for (int r = 0; r < runs; r++) {
        double t0 = bench_now();
        if (wp_resample(src, dst, out, &o, &err) != WP_OK)
            die(&err);
        double t = bench_now() - t0;
        best = t < best ? t : best;
    }
    return best;
}

int main(int argc, char **argv)
{
    int runs = argc > 1 ? atoi(argv[1]) : 5;
    if (runs < 1)
        runs = 1;
    wp_error err = {0};
    wp_image *ll;
    if (wp_image_create(&ll, LL_W, LL_H, CH, &err))
        die(&err);
    for (int y = 0; y < LL_H; y++)
        for (int x = 0; x < LL_W; x++)
            for (int c = 0; c < CH; c++)
                wp_image_pixel(ll, x, y)[c] =
                    (float)(0.5 + 0.5 * sin(0.01 * x * (c + 1) + 0.003 * y * y / (c + 1)));
    wp_proj llp, cube;
    wp_source *src;
    if (wp_proj_init(&llp, &wp_proj_latlong, LL_W, LL_H, &err) ||
        wp_proj_init(&cube, &wp_proj_cube, FACE, FACE, &err) ||
        wp_source_create(&src, &llp, &ll, &err))
        die(&err);
    const wp_plane *pl = &src->plane[0];

    /* The table, from the same geometry the engine uses. */
    size_t n = (size_t)6 * FACE * FACE;
    tap *table = malloc(n * sizeof *table);
    float *flat = malloc(n * CH * sizeof *flat);
    if (!table || !flat)
        return 1;
    for (int f = 0, i = 0; f < 6; f++)
        for (int y = 0; y < FACE; y++)
            for (int x = 0; x < FACE; x++, i++) {
                double d[3], sx, sy;
                int sp;
                wp_proj_to_dir(&cube, f, x + 0.5, y + 0.5, d, NULL);
                wp_proj_from_dir(&llp, d, &sp, &sx, &sy, NULL);
                int ix = (int)floor(sx - 0.5), iy = (int)floor(sy - 0.5);
                table[i].offset = (int32_t)(iy * (ptrdiff_t)pl->stride + ix * CH);
                table[i].fx = (float)(sx - 0.5 - ix);
                table[i].fy = (float)(sy - 0.5 - iy);
            }
    double floor_t = 1e30;
    for (int r = 0; r < runs; r++) {
        double t0 = bench_now();
        gather(table, n, pl->origin, (ptrdiff_t)pl->stride, flat);
        double t = bench_now() - t0;
        floor_t = t < floor_t ? t : floor_t;
    }
    /* The engine must agree with the floor, or the comparison means nothing. */
    wp_image *faces[6];
    for (int f = 0; f < 6; f++)
        if (wp_image_create(&faces[f], FACE, FACE, CH, &err))
            die(&err);
    double e1 = time_engine(src, &cube, faces, 1, runs);
    double e2 = time_engine(src, &cube, faces, 2, runs);
    double maxdiff = 0;
    for (int f = 0; f < 6; f++)
        for (int y = 0; y < FACE; y++)
            for (int x = 0; x < FACE * CH; x++) {
                double d = fabs(wp_image_pixel(faces[f], 0, y)[x] -
                                flat[((size_t)(f * FACE + y) * FACE) * CH + (size_t)x]);
                maxdiff = d > maxdiff ? d : maxdiff;
            }

    /* And back: six faces to the latlong, engine only. */
    wp_source *csrc;
    if (wp_source_create(&csrc, &cube, faces, &err))
        die(&err);
    double b1 = time_engine(csrc, &llp, &ll, 1, runs);
    double b2 = time_engine(csrc, &llp, &ll, 2, runs);

    printf("latlong %d×%d → 6×%d², RGB float, best of %d runs\n", LL_W, LL_H, FACE, runs);
    printf("floor (table-driven bilinear gather, 1 thread)  %7.1f ms\n", 1e3 * floor_t);
    printf("engine bilinear, 1 thread                        %7.1f ms  %.2f × floor\n",
           1e3 * e1, e1 / floor_t);
    printf("engine bilinear, 2 threads                       %7.1f ms  %.2f × floor, "
           "%.2f × faster than 1 thread\n", 1e3 * e2, e2 / floor_t, e1 / e2);
    printf("engine vs floor, largest difference              %.2g\n", maxdiff);
    printf("cube 6×%d² → latlong %d×%d, engine, 1 thread       %7.1f ms\n", FACE, LL_W,
           LL_H, 1e3 * b1);
    printf("cube 6×%d² → latlong %d×%d, engine, 2 threads      %7.1f ms  %.2f × faster\n",
           FACE, LL_W, LL_H, 1e3 * b2, b1 / b2);
    for (int f = 0; f < 6; f++)
        wp_image_destroy(faces[f]);
    wp_source_destroy(csrc);
    wp_source_destroy(src);
    wp_image_destroy(ll);
    free(table);
    free(flat);
    return maxdiff < 1e-4 ? 0 : 1;
}
