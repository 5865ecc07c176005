/* test_ewa.c — the EWA filter and its mip pyramids.
 *
 * White-box checks of the ellipse a Jacobian gives, the weight table and
 * the level selection (through the private sampling/sampling.h); then through the
 * engine: constants stay constant for every projection pair with
 * rotation and minification; solid-angle-weighted mean radiance is
 * preserved; a checkerboard far finer than the output comes out flat grey
 * where bilinear does not; no seam at cube edges, a latlong's seam column
 * or its poles; direction-encoded maps keep their geometry; and the cone
 * API on known cases.
 */
#include "check.h"
#include "geometry_check.h"
#include "sampling/sampling.h"
#include "wp_convolve.h"
#include "wp_resample.h"
#include "wp_scene.h"

#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

/* ---- helpers ---- */

typedef struct field {
    int kind; /* 0 smooth, 1 directions, 2 step (y > 0), 3 checks */
    double freq;
} field;

static void field_eval(const void *user, const double d[3], float *out)
{
    const field *f = user;
    switch (f->kind) {
    case 0: {
        double k = f->freq;
        double v = 1.0 + 0.5 * d[0] + 0.3 * d[1] * d[2] +
                   0.25 * sin(k * d[0] + 1.0) * cos(k * 0.7 * d[1] - 0.3) +
                   0.2 * cos(k * 1.3 * d[2] + 0.5 * d[0]);
        out[0] = (float)v;
        out[1] = (float)(2.0 - 0.5 * d[1]);
        out[2] = (float)(1.0 + 0.4 * sin(k * (d[0] + d[2])));
        break;
    }
    case 1:
        out[0] = (float)d[0], out[1] = (float)d[1], out[2] = (float)d[2];
        break;
    case 2:
        out[0] = out[1] = out[2] = d[1] > 0 ? 1.0f : 0.0f;
        break;
    default:
        out[0] = out[1] = out[2] = 0;
    }
}

/* Renders a function into planes of p with supersample n. */
static void render(const wp_proj *p, wp_direction_fn fn, const void *user,
                   int n, wp_image *planes[])
{
    wp_error err;
    wp_source *src;
    wp_source_create_fn(&src, 3, fn, user, &err);
    for (int i = 0; i < p->cls->planes; i++)
        wp_image_create(&planes[i], p->width, p->height, 3, &err);
    wp_resample_options o;
    wp_resample_options_init(&o);
    o.filter = n > 1 ? WP_FILTER_SUPERSAMPLE : WP_FILTER_NEAREST;
    o.supersample = n;
    wp_resample(src, p, planes, &o, &err);
    wp_source_destroy(src);
}

static wp_source *make_source(const wp_proj *p, wp_image *planes[])
{
    wp_error err;
    wp_source *src = NULL;
    CHECK(wp_source_create(&src, p, planes, &err) == WP_OK, "source: %s", err.msg);
    CHECK(wp_source_build_pyramid(src, &err) == WP_OK, "pyramid: %s", err.msg);
    return src;
}

static void convert(const wp_source *src, const wp_proj *dst, wp_filter f,
                    const double ypr[3], wp_image *out[])
{
    wp_error err;
    for (int i = 0; i < dst->cls->planes; i++)
        wp_image_create(&out[i], dst->width, dst->height, src->channels, &err);
    wp_resample_options o;
    wp_resample_options_init(&o);
    o.filter = f;
    if (ypr)
        wp_rotation_from_ypr(o.rotation, ypr[0], ypr[1], ypr[2]);
    CHECK(wp_resample(src, dst, out, &o, &err) == WP_OK, "resample: %s", err.msg);
}

static void destroy(const wp_proj *p, wp_image *planes[])
{
    for (int i = 0; i < p->cls->planes; i++) {
        wp_image_destroy(planes[i]);
        planes[i] = NULL;
    }
}

static void init(wp_proj *p, const wp_proj_class *c, int size)
{
    int w, h;
    wp_error err;
    c->default_size(size, &w, &h);
    wp_proj_init(p, c, w, h, &err);
}

/* ---- the ellipse, the table, the levels ---- */

static void ellipse(void)
{
    wp_proj p;
    init(&p, &wp_proj_latlong, 512); /* 1024 × 512: levels to 1 × 1 */
    wp_image *pl[1];
    field f = {0, 3};
    render(&p, field_eval, &f, 1, pl);
    wp_source *src = make_source(&p, pl);
    CHECK(src->pyramid->levels == 11, "1024×512 has %d levels", src->pyramid->levels);
    CHECK(src->pyramid->width[3] == 128 && src->pyramid->height[3] == 64 &&
              src->pyramid->width[10] == 1 && src->pyramid->height[10] == 1,
          "level sizes");
    CHECK(src->pyramid->level[1][0].border == WP__EWA_BORDER &&
              src->plane[0].border == WP__BORDER,
          "borders: level 0 keeps the source's plane (%d), level 1 has %d",
          src->plane[0].border, src->pyramid->level[1][0].border);

    /* J = R(θ)·diag(3, 1): axes 3 and 1, major along θ; at level 0 the
     * footprint is J itself and M its inverse. */
    double th = 30 * M_PI / 180, c = cos(th), s = sin(th);
    double J[2][2] = {{3 * c, -s}, {3 * s, c}};
    wp__ewa_setup e;
    wp__ewa_box b;
    CHECK(wp__ewa_setup_of(src, (const double(*)[2])J, &e), "setup");
    CHECK_NEAR(e.major, 3, 1e-12, "major axis");
    CHECK_NEAR(e.minor, 1, 1e-12, "minor axis");
    CHECK_NEAR(atan2(e.uy, e.ux), th, 1e-12, "orientation");
    CHECK(e.level[0] == 0 && e.blend == 0, "a minor axis of 1 texel stays on level 0");
    wp__ewa_box_of(&e, 1, &b);
    double worst = 0;
    for (int i = 0; i < 2; i++)
        for (int k = 0; k < 2; k++) {
            worst = fmax(worst, fabs(b.J[i][k] - J[i][k]));
            double mj = b.M[i][0] * J[0][k] + b.M[i][1] * J[1][k];
            worst = fmax(worst, fabs(mj - (i == k)));
        }
    CHECK(worst < 1e-12, "footprint of R·diag(3, 1): off by %g", worst);
    /* A mirroring J keeps its sign. */
    double Jm[2][2] = {{-2, 0}, {0, 1.5}};
    wp__ewa_setup_of(src, (const double(*)[2])Jm, &e);
    wp__ewa_box_of(&e, 1, &b);
    CHECK(fabs(b.J[0][0] + 2) < 1e-12 && fabs(b.J[1][1] - 1.5) < 1e-12 &&
              fabs(b.J[0][1]) < 1e-12 && fabs(b.J[1][0]) < 1e-12,
          "mirrored footprint: %g %g %g %g", b.J[0][0], b.J[0][1], b.J[1][0], b.J[1][1]);
    /* Magnification: the footprint is one texel, the weights the unit
     * tent (w = ½: support 1, slope 1). */
    double Js[2][2] = {{0.25 * c, -0.25 * s}, {0.25 * s, 0.25 * c}};
    wp__ewa_setup_of(src, (const double(*)[2])Js, &e);
    wp__ewa_box_of(&e, 1, &b);
    CHECK(fabs(fabs(b.J[0][0] * b.J[1][1] - b.J[0][1] * b.J[1][0]) - 1) < 1e-12 &&
              fabs(b.J[0][0] - c) < 1e-12 && fabs(b.J[1][0] - s) < 1e-12,
          "magnified footprint is not the unit rotation");
    CHECK(fabs(b.hx - 1) < 1e-12 && fabs(b.kx - 1) < 1e-12 && fabs(b.hy - 1) < 1e-12,
          "magnified weights not the tent: h %g k %g", b.hx, b.kx);

    /* A vertical major axis, and the eccentricity clamp lengthening the
     * minor axis to 1/16 of the major. */
    double Jv[2][2] = {{0.5, 0}, {0, 128}};
    wp__ewa_setup_of(src, (const double(*)[2])Jv, &e);
    CHECK_NEAR(e.major, 128, 1e-12, "vertical major");
    CHECK_NEAR(fabs(atan2(e.uy, e.ux)), M_PI / 2, 1e-12, "vertical orientation");
    CHECK_NEAR(e.minor, 8, 1e-12, "clamped minor (128 / 16)");
    CHECK(e.level[0] == 1 && e.level[1] == 1 && e.blend == 0,
          "minor 8 → level 1 alone: %d %d %g", e.level[0], e.level[1], e.blend);

    /* Level selection: level ⌊log2(minor / 4)⌋, which sees 4 … 8 texels
     * across; the next level blended in over the last quarter of the
     * octave, linearly in the minor axis from 2^¾ of the level's least. */
    double st = pow(2, 0.75);
    struct { double k; int l0, l1; double t; } cases[] = {
        {0.5, 0, 0, 0}, {1.0, 0, 0, 0}, {4.0, 0, 0, 0}, {6.0, 0, 0, 0},
        {7.0, 0, 1, (1.75 - st) / (2 - st)}, {8, 1, 1, 0}, {15.8, 1, 2, (1.975 - st) / (2 - st)},
        {1400, 8, 8, 0}, {2e6, 10, 10, 0},
    };
    for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++) {
        double Jk[2][2] = {{cases[k].k, 0}, {0, cases[k].k}};
        wp__ewa_setup_of(src, (const double(*)[2])Jk, &e);
        CHECK(e.level[0] == cases[k].l0 && e.level[1] == cases[k].l1 &&
                  fabs(e.blend - cases[k].t) < 1e-6,
              "J = %g·I: levels %d %d blend %g, expected %d %d %g", cases[k].k,
              e.level[0], e.level[1], e.blend, cases[k].l0, cases[k].l1, cases[k].t);
    }

    /* The border holds every footprint read at a level below the
     * coarsest: random Jacobians of every size, shape and orientation. */
    double reach_max = 0;
    unsigned rs = 12345;
    for (int q = 0; q < 20000; q++) {
        double r[4];
        for (int i = 0; i < 4; i++) {
            rs = rs * 1103515245u + 12345u;
            r[i] = ((rs >> 8) & 0xffff) / 65536.0;
        }
        double a = pow(2, 12 * r[0] - 2), ecc = pow(2, 6 * r[1]), t1 = M_PI * r[2];
        double t2 = M_PI * r[3];
        double Jr[2][2] = {{a * cos(t1) * cos(t2) - a / ecc * sin(t1) * sin(t2),
                            -a * cos(t1) * sin(t2) - a / ecc * sin(t1) * cos(t2)},
                           {a * sin(t1) * cos(t2) + a / ecc * cos(t1) * sin(t2),
                            -a * sin(t1) * sin(t2) + a / ecc * cos(t1) * cos(t2)}};
        wp__ewa_setup_of(src, (const double(*)[2])Jr, &e);
        for (int k = 0; k < 2; k++) {
            int L = e.level[k];
            if (L == 0 || L == src->pyramid->levels - 1)
                continue;
            wp__ewa_box_of(&e, src->pyramid->sx[L], &b);
            double rx = fabs(b.J[0][0]) * b.hx + fabs(b.J[0][1]) * b.hy;
            double ry = fabs(b.J[1][0]) * b.hx + fabs(b.J[1][1]) * b.hy;
            reach_max = fmax(reach_max, fmax(rx, ry));
        }
    }
    printf("largest footprint reach at levels 1 … n − 2: %.1f texels (border %d)\n",
           reach_max, WP__EWA_BORDER);
    CHECK(reach_max < WP__EWA_BORDER - 1, "a footprint reaches %.1f texels", reach_max);

    /* Non-finite Jacobians are refused (bilinear is used). */
    double Jn[2][2] = {{NAN, 0}, {0, 1}}, Ji[2][2] = {{INFINITY, 0}, {0, 1}};
    double J0[2][2] = {{0, 0}, {0, 0}};
    CHECK(!wp__ewa_setup_of(src, (const double(*)[2])Jn, &e), "NaN J accepted");
    CHECK(!wp__ewa_setup_of(src, (const double(*)[2])Ji, &e), "infinite J accepted");
    CHECK(!wp__ewa_setup_of(src, (const double(*)[2])J0, &e), "zero J accepted");
    CHECK(!wp__ewa_setup_of(src, NULL, &e), "NULL J accepted");
    float va[3], vb[3];
    wp_source_sample(src, WP_FILTER_EWA, 0, 100.3, 50.7, (const double(*)[2])Jn, va);
    wp_source_sample(src, WP_FILTER_BILINEAR, 0, 100.3, 50.7, NULL, vb);
    CHECK(!memcmp(va, vb, sizeof va), "NaN J does not fall back to bilinear");
    /* At 1:1 the weights are sharp.c's interpolating kernel (spline16,
     * not bilinear's tent): on a smooth field, no ring to clamp. */
    double J1[2][2] = {{1, 0}, {0, 1}};
    wp_source_sample(src, WP_FILTER_EWA, 0, 100.3, 50.7, (const double(*)[2])J1, va);
    wp_source_sample(src, WP_FILTER_SPLINE16, 0, 100.3, 50.7, NULL, vb);
    CHECK(fabs(va[0] - vb[0]) < 1e-6 && fabs(va[1] - vb[1]) < 1e-6 &&
              fabs(va[2] - vb[2]) < 1e-6,
          "EWA at J = I is not spline16: %g vs %g", va[0], vb[0]);
    wp_source_destroy(src);
    wp_image_destroy(pl[0]);
}

/* A setup and footprint for J at level 0 of a source without a pyramid. */
static void box_of(const double J[2][2], wp__ewa_box *b)
{
    wp_source none;
    memset(&none, 0, sizeof none);
    wp__ewa_setup e;
    CHECK(wp__ewa_setup_of(&none, J, &e), "setup");
    wp__ewa_box_of(&e, 1, b);
}

/* The weights over a grid. On a plane holding 1 left of a texel edge and
 * 0 right of it, an axis-aligned footprint returns exactly the share of
 * its box left of the edge (the weights are the texels' overlaps with
 * the box), a parallelogram nearly so. On a plane holding each texel's
 * own centre, the weights are symmetric about the footprint's centre
 * (exact at a texel centre or midpoint); on one holding (u², v², uv)
 * about the centre, their moments are the box's, J·Jᵀ/12, plus the
 * texel's, within the grid's sampling of the ramps. */
static void symmetry(void)
{
    wp_plane p;
    wp_error err;
    wp__plane_alloc(&p, 64, 64, 3, WP__EWA_BORDER, &err);
    for (int y = -p.border; y < p.height + p.border; y++)
        for (int x = -p.border; x < p.width + p.border; x++) {
            float *v = p.origin + (ptrdiff_t)y * (ptrdiff_t)p.stride + 3 * x;
            v[0] = x < 32 ? 1.0f : 0.0f;
            v[1] = (float)(x + 0.5), v[2] = (float)(y + 0.5);
        }
    /* Footprints of x-extent 5, 1.5, 2.5, 3 around x = 31.1. */
    struct { double J[2][2], share; } steps[] = {
        {{{5, 0}, {0, 3}}, 3.4 / 5}, {{{1.5, 0}, {0, 2}}, 1.0},
        {{{2.5, 0}, {0, 7}}, 2.15 / 2.5}, {{{0, 3}, {-4, 0}}, 2.4 / 3},
    };
    for (size_t k = 0; k < sizeof steps / sizeof steps[0]; k++) {
        wp__ewa_box b;
        box_of((const double(*)[2])steps[k].J, &b);
        float o[3];
        wp__ewa_level(&p, 31.1, 20.7, &b, o);
        double want = steps[k].share;
        CHECK(fabs(o[0] - want) < 1e-5, "aligned footprint %zu: share %.6f, box %.6f", k,
              o[0], want);
    }
    /* A shear: the box's share left of the edge, from the exact area. */
    {
        double Jsh[2][2] = {{4, 2}, {0, 3}};
        wp__ewa_box b;
        box_of((const double(*)[2])Jsh, &b);
        float o[3];
        wp__ewa_level(&p, 30.3, 20.7, &b, o);
        /* x = 30.3 + 4a + 2c over a, c ∈ [−½, ½]: share with x < 32. */
        double n = 0, in = 0;
        for (int i = 0; i < 1000; i++)
            for (int j = 0; j < 1000; j++) {
                double a = (i + 0.5) / 1000 - 0.5, cc = (j + 0.5) / 1000 - 0.5;
                in += 30.3 + 4 * a + 2 * cc < 32;
                n++;
            }
        printf("sheared footprint: share left of an edge %.4f, exact %.4f\n", o[0], in / n);
        CHECK(fabs(o[0] - in / n) < 0.02, "sheared footprint: share %.4f, exact %.4f", o[0],
              in / n);
    }
    double Js[][2][2] = {{{2, 0}, {0, 2}},   {{5, 1.5}, {0.5, 2}}, {{12, -3}, {2, 6}},
                         {{1, 0}, {0, 1}},   {{30, 10}, {-1, 3}},  {{3, 2}, {0, 3}}};
    double pos[][2] = {{20.5, 30.5}, {21, 30.5}, {21, 31}, {20.5, 31}};
    double worst_sym = 0, worst_any = 0;
    for (size_t k = 0; k < sizeof Js / sizeof Js[0]; k++) {
        wp__ewa_box b;
        box_of((const double(*)[2])Js[k], &b);
        for (size_t q = 0; q < sizeof pos / sizeof pos[0]; q++) {
            float o[3];
            wp__ewa_level(&p, pos[q][0], pos[q][1], &b, o);
            worst_sym = fmax(worst_sym, hypot(o[1] - pos[q][0], o[2] - pos[q][1]));
        }
        for (int q = 0; q < 50; q++) {
            double x = 20 + 0.0371 * q, y = 30 + 0.0193 * q;
            float o[3];
            wp__ewa_level(&p, x, y, &b, o);
            worst_any = fmax(worst_any, hypot(o[1] - x, o[2] - y));
        }
    }
    printf("weights' centroid: off by %.2g at centres and midpoints, %.2g anywhere\n",
           worst_sym, worst_any);
    CHECK(worst_sym < 1e-4, "weights not symmetric: centroid off by %.3g texels", worst_sym);
    CHECK(worst_any < 0.05, "centroid off by %.3g texels", worst_any);
    free(p.mem);

    wp__plane_alloc(&p, 64, 64, 3, WP__EWA_BORDER, &err);
    double cx = 32, cy = 32;
    for (int y = -p.border; y < p.height + p.border; y++)
        for (int x = -p.border; x < p.width + p.border; x++) {
            float *v = p.origin + (ptrdiff_t)y * (ptrdiff_t)p.stride + 3 * x;
            double u = x + 0.5 - cx, w = y + 0.5 - cy;
            v[0] = (float)(u * u), v[1] = (float)(w * w), v[2] = (float)(u * w);
        }
    double Jc[][2][2] = {{{8, 0}, {0, 8}}, {{10, 4}, {-2, 6}}, {{3, -1}, {2, 9}}};
    double worst = 0;
    for (size_t k = 0; k < sizeof Jc / sizeof Jc[0]; k++) {
        wp__ewa_box b;
        box_of((const double(*)[2])Jc[k], &b);
        float o[3];
        wp__ewa_level(&p, cx, cy, &b, o);
        /* The box's covariance J·Jᵀ/12, and the texel's I/12 smeared by
         * the ramps: in q the ramp adds (2w)²/12 per axis. */
        const double(*A)[2] = (const double(*)[2])b.J;
        double cq[2] = {(1 + 1 / (b.kx * b.kx)) / 12, (1 + 1 / (b.ky * b.ky)) / 12};
        double T[3] = {A[0][0] * A[0][0] * cq[0] + A[0][1] * A[0][1] * cq[1],
                       A[0][0] * A[1][0] * cq[0] + A[0][1] * A[1][1] * cq[1],
                       A[1][0] * A[1][0] * cq[0] + A[1][1] * A[1][1] * cq[1]};
        double tr = T[0] + T[2];
        worst = fmax(worst, fabs(o[0] - T[0]) / tr);
        worst = fmax(worst, fabs(o[1] - T[2]) / tr);
        worst = fmax(worst, fabs(o[2] - T[1]) / tr);
    }
    CHECK(worst < 0.02, "weights' covariance off by %.3g of its trace", worst);
    free(p.mem);
}

/* Every channel count gives each channel the same value: the walk runs
 * 8 texels a vector for 1 to 4 channels (where the processor has AVX2)
 * and in plain C for more, so 7 channels check the others. Footprints
 * small and large, axis-aligned and slanted (whose walk follows each
 * row's span), near a plane's edge; and through the engine, with
 * levels blended. */
static float chan(int x, int y, int c)
{
    return (float)(2 + sin(0.31 * x + c) + cos(0.17 * y - 0.5 * c) + 0.1 * c);
}

static void chan_fn(const void *user, const double d[3], float *out)
{
    int ch = *(const int *)user;
    for (int c = 0; c < ch; c++)
        out[c] = (float)(1.5 + sin(9 * d[0] + c) * cos(7 * d[1] - c) + 0.3 * d[2] * c);
}

static void channels(void)
{
    enum { N = 7 };
    static const int counts[] = {1, 2, 3, 4, 5, N};
    double Js[][2][2] = {{{1, 0}, {0, 1}},   {{0.4, 0.1}, {-0.2, 0.7}}, {{2.5, 0.3}, {0.2, 2}},
                         {{5, 1.5}, {0.5, 2}}, {{12, -3}, {2, 6}},      {{30, 10}, {-1, 3}},
                         {{40, 38}, {38, 40}}, {{-30, 29}, {4, -3}},    {{0, 9}, {-11, 0}}};
    double pos[][2] = {{20.3, 30.6}, {0.2, 63.9}, {63.5, 1.25}, {-3.7, 40.1}, {32, 32}};
    wp_plane pl[sizeof counts / sizeof counts[0]];
    wp_error err;
    for (size_t n = 0; n < sizeof counts / sizeof counts[0]; n++) {
        int ch = counts[n];
        wp__plane_alloc(&pl[n], 64, 64, ch, WP__EWA_BORDER, &err);
        for (int y = -pl[n].border; y < pl[n].height + pl[n].border; y++)
            for (int x = -pl[n].border; x < pl[n].width + pl[n].border; x++)
                for (int c = 0; c < ch; c++)
                    pl[n].origin[(ptrdiff_t)y * (ptrdiff_t)pl[n].stride + x * ch + c] =
                        chan(x, y, c);
    }
    double worst = 0;
    for (size_t k = 0; k < sizeof Js / sizeof Js[0]; k++) {
        wp__ewa_box b;
        box_of((const double(*)[2])Js[k], &b);
        for (size_t q = 0; q < sizeof pos / sizeof pos[0]; q++) {
            float ref[N];
            size_t last = sizeof counts / sizeof counts[0] - 1;
            wp__ewa_level(&pl[last], pos[q][0], pos[q][1], &b, ref);
            for (size_t n = 0; n < last; n++) {
                float o[N];
                wp__ewa_level(&pl[n], pos[q][0], pos[q][1], &b, o);
                for (int c = 0; c < counts[n]; c++) {
                    double d = fabs(o[c] - ref[c]) / fabs(ref[c]);
                    worst = fmax(worst, d);
                    CHECK(d < 1e-5, "%d channels, footprint %zu at (%g, %g): channel %d "
                                    "%.7g, %d channels %.7g", counts[n], k, pos[q][0],
                          pos[q][1], c, o[c], N, ref[c]);
                }
            }
        }
    }
    printf("channel counts 1 … %d: largest relative difference %.2g\n", N, worst);
    for (size_t n = 0; n < sizeof counts / sizeof counts[0]; n++)
        free(pl[n].mem);

    /* Through the engine: a latlong to cubes of 1:1 and 5:1, rotated. */
    wp_proj in;
    init(&in, &wp_proj_latlong, 80);
    wp_source *srcs[sizeof counts / sizeof counts[0]];
    wp_image *ips[sizeof counts / sizeof counts[0]][1];
    for (size_t n = 0; n < sizeof counts / sizeof counts[0]; n++) {
        wp_source *fn;
        wp_source_create_fn(&fn, counts[n], chan_fn, &counts[n], &err);
        wp_image_create(&ips[n][0], in.width, in.height, counts[n], &err);
        wp_resample_options o;
        wp_resample_options_init(&o);
        o.filter = WP_FILTER_NEAREST;
        wp_resample(fn, &in, ips[n], &o, &err);
        wp_source_destroy(fn);
        srcs[n] = make_source(&in, ips[n]);
    }
    double ypr[3] = {15, -30, 5};
    for (int size = 8; size <= 40; size *= 5) {
        wp_proj out;
        init(&out, &wp_proj_cube, size);
        wp_image *ref[6];
        size_t last = sizeof counts / sizeof counts[0] - 1;
        convert(srcs[last], &out, WP_FILTER_EWA, ypr, ref);
        double w = 0;
        for (size_t n = 0; n < last; n++) {
            wp_image *op[6];
            convert(srcs[n], &out, WP_FILTER_EWA, ypr, op);
            for (int i = 0; i < 6; i++)
                for (int y = 0; y < size; y++)
                    for (int x = 0; x < size; x++) {
                        const float *a = wp_image_pixel(op[i], x, y);
                        const float *r = wp_image_pixel(ref[i], x, y);
                        for (int c = 0; c < counts[n]; c++)
                            w = fmax(w, fabs(a[c] - r[c]) / fmax(fabs(r[c]), 1));
                    }
            destroy(&out, op);
        }
        printf("channel counts through the engine, cube %d: largest relative difference "
               "%.2g\n", size, w);
        CHECK(w < 1e-5, "cube %d: channel counts differ by %.3g", size, w);
        destroy(&out, ref);
    }
    for (size_t n = 0; n < sizeof counts / sizeof counts[0]; n++) {
        wp_source_destroy(srcs[n]);
        wp_image_destroy(ips[n][0]);
    }
}

/* The pyramid's levels: a texel of an even level the mean of its 2 × 2
 * (reduced in one pass in float), and the mean of the whole plane kept
 * down to the last level (odd sizes, 3-tap kernels), for a latlong
 * 24 × 12 (12 × 6, 6 × 3, then 3 × 2 and 2 × 1 from odd heights) with
 * 1, 3 and 5 channels. */
static void pyramid(void)
{
    static const int counts[] = {1, 3, 5};
    for (size_t n = 0; n < sizeof counts / sizeof counts[0]; n++) {
        int ch = counts[n];
        wp_proj p;
        wp_error err;
        wp_proj_init(&p, &wp_proj_latlong, 24, 12, &err);
        wp_image *im[1];
        wp_image_create(&im[0], 24, 12, ch, &err);
        double mean[8] = {0};
        for (int y = 0; y < 12; y++)
            for (int x = 0; x < 24; x++)
                for (int c = 0; c < ch; c++) {
                    float v = chan(x, y, c);
                    ((float *)wp_image_pixel(im[0], x, y))[c] = v;
                    mean[c] += v / (24.0 * 12.0);
                }
        wp_source *src = make_source(&p, im);
        const wp__pyramid *pyr = src->pyramid;
        CHECK(pyr->levels == 6, "latlong 24×12: %d levels", pyr->levels);
        double worst = 0;
        for (int L = 1; L < 3; L++) {
            const wp_plane *c = &pyr->level[L][0];
            const wp_plane *f = L == 1 ? &src->plane[0] : &pyr->level[L - 1][0];
            for (int y = 0; y < c->height; y++)
                for (int x = 0; x < c->width; x++)
                    for (int k = 0; k < ch; k++) {
                        double m = 0;
                        for (int j = 0; j < 4; j++)
                            m += f->origin[(ptrdiff_t)(2 * y + j / 2) * (ptrdiff_t)f->stride +
                                           (2 * x + j % 2) * ch + k];
                        double d = fabs(c->origin[(ptrdiff_t)y * (ptrdiff_t)c->stride +
                                                  x * ch + k] - m / 4);
                        worst = fmax(worst, d);
                    }
        }
        CHECK(worst < 1e-6, "%d channels: an even level's texel off its 2×2 mean by %.3g",
              ch, worst);
        const wp_plane *last = &pyr->level[pyr->levels - 1][0];
        CHECK(last->width == 1 && last->height == 1, "last level %d×%d", last->width,
              last->height);
        for (int k = 0; k < ch; k++)
            CHECK(fabs(last->origin[k] - mean[k]) < 1e-5 * mean[k],
                  "%d channels: last level's channel %d %.7g, the plane's mean %.7g", ch, k,
                  last->origin[k], mean[k]);
        wp_source_destroy(src);
        wp_image_destroy(im[0]);
    }
}

/* Every border texel of every level (level 0's too) against the
 * geometric fill done here with the scalar projections: the texel
 * centre's direction, the projection extended past the edge, read back
 * bilinearly (clamped to the plane, a position within 1e-6 texel of a
 * centre copied; a latlong's reads wrap around its seam). source.c
 * copies a latlong's texels instead (these values: its wrap and pole rows
 * land on centres, or for an odd width over the pole halfway between two,
 * whose mean wraps around the seam, where a clamped read takes one of the
 * two, up to 0.5 off here) and fits a cube's runs to a few directions. */
static double border_ref(const wp_proj *p, const wp_plane planes[], int pl, int x, int y,
                         int c)
{
    double d[3], sx, sy;
    int sp;
    const wp_plane *q = &planes[pl];
    if (!wp_proj_to_dir(p, pl, x + 0.5, y + 0.5, d, NULL) ||
        !wp_proj_from_dir(p, d, &sp, &sx, &sy, NULL)) { /* the edge repeated */
        x = x < 0 ? 0 : (x >= q->width ? q->width - 1 : x);
        y = y < 0 ? 0 : (y >= q->height ? q->height - 1 : y);
        return q->origin[(ptrdiff_t)y * (ptrdiff_t)q->stride + x * q->channels + c];
    }
    q = &planes[sp];
    bool wraps = p->cls == &wp_proj_latlong; /* around the seam */
    double fx = sx - 0.5, fy = sy - 0.5, x0 = floor(fx), y0 = floor(fy);
    double tx = fx - x0, ty = fy - y0;
    if (tx < 1e-6 || tx > 1 - 1e-6)
        x0 += tx > 0.5, tx = 0;
    if (ty < 1e-6 || ty > 1 - 1e-6)
        y0 += ty > 0.5, ty = 0;
    double v = 0;
    for (int j = 0; j < 4; j++) {
        int xi = (int)x0 + j % 2, yi = (int)y0 + j / 2;
        if (wraps)
            xi = (xi + q->width) % q->width;
        xi = xi < 0 ? 0 : (xi >= q->width ? q->width - 1 : xi);
        yi = yi < 0 ? 0 : (yi >= q->height ? q->height - 1 : yi);
        double wgt = (j % 2 ? tx : 1 - tx) * (j / 2 ? ty : 1 - ty);
        if (wgt != 0)
            v += wgt * q->origin[(ptrdiff_t)yi * (ptrdiff_t)q->stride + xi * q->channels + c];
    }
    return v;
}

static void borders(void)
{
    static const struct {
        const wp_proj_class *cls;
        int w, h;
    } cases[] = {
        {&wp_proj_latlong, 32, 16},  {&wp_proj_latlong, 1024, 512},
        {&wp_proj_latlong, 50, 25},  {&wp_proj_latlong, 600, 300},
        {&wp_proj_latlong, 302, 151}, {&wp_proj_latlong, 3, 2},
        {&wp_proj_cube, 24, 24},     {&wp_proj_cube, 13, 13},
        {&wp_proj_cube, 300, 300},   {&wp_proj_equalarea, 40, 20},
        {&wp_proj_halfcube, 32, 32},
    };
    field f = {1, 0};
    for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++) {
        wp_proj p;
        wp_error err;
        wp_proj_init(&p, cases[k].cls, cases[k].w, cases[k].h, &err);
        wp_image *im[6] = {0};
        render(&p, field_eval, &f, 1, im);
        wp_source *src = make_source(&p, im);
        const wp__pyramid *pyr = src->pyramid;
        double worst = 0;
        long exact = 0, total = 0;
        for (int L = 0; L < pyr->levels; L++) {
            wp_proj lp = p;
            lp.width = pyr->width[L];
            lp.height = pyr->height[L];
            const wp_plane *planes = L ? pyr->level[L] : src->plane;
            for (int pl = 0; pl < p.cls->planes; pl++) {
                const wp_plane *q = &planes[pl];
                for (int y = -q->border; y < q->height + q->border; y++)
                    for (int x = -q->border; x < q->width + q->border; x++) {
                        if (x >= 0 && x < q->width && y >= 0 && y < q->height)
                            continue;
                        for (int c = 0; c < 3; c++) {
                            double r = border_ref(&lp, planes, pl, x, y, c);
                            float v = q->origin[(ptrdiff_t)y * (ptrdiff_t)q->stride +
                                                x * 3 + c];
                            double e = isnan(r) ? INFINITY : fabs(v - r);
                            worst = fmax(worst, e);
                            exact += e == 0;
                            total++;
                        }
                    }
            }
        }
        printf("border fill %s %d×%d (%d levels): %ld of %ld values exact, "
               "largest difference %.3g\n",
               p.cls->name, p.width, p.height, pyr->levels, exact, total, worst);
        CHECK(worst < 2e-6, "%s %d×%d: a border texel %.3g off the geometric fill",
              p.cls->name, p.width, p.height, worst);
        if (p.cls == &wp_proj_latlong && (cases[k].w & (cases[k].w - 1)) == 0)
            CHECK(exact == total, "latlong %d×%d: copies not exact", p.width, p.height);
        wp_source_destroy(src);
        for (int i = 0; i < 6; i++)
            wp_image_destroy(im[i]);
    }
}

/* ---- through the engine ---- */

/* A constant stays constant (relative 1e-6) for every pair, rotated, at
 * 1:1-ish and at strong minification (every filter: test_resample). */
static void constant(void)
{
    double ypr[3] = {10, 20, 30};
    for (const wp_proj_class *const *a = wp_proj_all(); *a; a++) {
        wp_proj in;
        init(&in, *a, 48);
        wp_image *ip[6];
        wp_error err;
        for (int i = 0; i < (*a)->planes; i++) {
            wp_image_create(&ip[i], in.width, in.height, 4, &err);
            for (int y = 0; y < in.height; y++)
                for (int x = 0; x < in.width; x++) {
                    float *v = wp_image_pixel(ip[i], x, y);
                    v[0] = 0.25f, v[1] = 3.0f, v[2] = 1000.0f, v[3] = 1.0f;
                }
        }
        wp_source *src = make_source(&in, ip);
        for (const wp_proj_class *const *b = wp_proj_all(); *b; b++)
            for (int size = 6; size <= 48; size *= 8) {
                wp_proj out;
                init(&out, *b, size);
                wp_image *op[6];
                convert(src, &out, WP_FILTER_EWA, ypr, op);
                double worst = 0;
                for (int i = 0; i < out.cls->planes; i++)
                    for (int y = 0; y < out.height; y++)
                        for (int x = 0; x < out.width; x++) {
                            double d[3];
                            if (!wp_proj_to_dir(&out, i, x + 0.5, y + 0.5, d, NULL))
                                continue;
                            /* Projections that do not cover the sphere
                             * (the half cube, fisheyes) leave the rest
                             * zero. */
                            double R[3][3], q[3], ix, iy;
                            int ipl;
                            wp_rotation_from_ypr(R, ypr[0], ypr[1], ypr[2]);
                            for (int k = 0; k < 3; k++)
                                q[k] = R[k][0] * d[0] + R[k][1] * d[1] + R[k][2] * d[2];
                            if (!wp_proj_from_dir(&in, q, &ipl, &ix, &iy, NULL))
                                continue;
                            const float *v = wp_image_pixel(op[i], x, y);
                            worst = fmax(worst, fabs(v[0] / 0.25 - 1));
                            worst = fmax(worst, fabs(v[1] / 3.0 - 1));
                            worst = fmax(worst, fabs(v[2] / 1000.0 - 1));
                            worst = fmax(worst, fabs(v[3] - 1));
                        }
                CHECK(worst < 1e-6, "constant %s → %s (%d, rotated) varies by %.3g",
                      (*a)->name, (*b)->name, size, worst);
                destroy(&out, op);
            }
        wp_source_destroy(src);
        destroy(&in, ip);
    }
}

/* Mean radiance weighted by solid angle (wp_texel_row's per pixel). */
static void weighted_mean(const wp_proj *p, wp_image *const planes[], double m[3])
{
    double s = 0, *dir = malloc(sizeof(double) * 3 * (size_t)p->width),
           *om = malloc(sizeof(double) * (size_t)p->width);
    m[0] = m[1] = m[2] = 0;
    for (int i = 0; i < p->cls->planes; i++)
        for (int y = 0; y < p->height; y++) {
            wp_texel_row(p, i, y, dir, om);
            for (int x = 0; x < p->width; x++) {
                const float *v = wp_image_pixel(planes[i], x, y);
                for (int c = 0; c < 3; c++)
                    m[c] += om[x] * v[c];
                s += om[x];
            }
        }
    for (int c = 0; c < 3; c++)
        m[c] /= s;
    free(dir);
    free(om);
}

static void energy(void)
{
    wp_scene sky;
    wp_scene_init(&sky, WP_SCENE_SKY);
    wp_scene_set_sun(&sky, 135, 30);
    sky.sun_radius = 3; /* a sun of a few texels, so that both maps hold it */
    sky.sun_radiance = 200;
    field smooth = {0, 6};
    struct { const char *name; wp_direction_fn fn; const void *user; double tol; } envs[] = {
        {"smooth field", field_eval, &smooth, 2e-3},
        {"sky", wp_scene_eval, &sky, 1e-2},
    };
    for (size_t e = 0; e < sizeof envs / sizeof envs[0]; e++) {
        wp_proj ll, cube;
        init(&ll, &wp_proj_latlong, 256);
        init(&cube, &wp_proj_cube, 128);
        wp_image *lp[1], *cp[6];
        render(&ll, envs[e].fn, envs[e].user, 4, lp);
        render(&cube, envs[e].fn, envs[e].user, 4, cp);
        wp_source *ls = make_source(&ll, lp), *cs = make_source(&cube, cp);
        double m_ll[3], m_cube[3];
        weighted_mean(&ll, lp, m_ll);
        weighted_mean(&cube, cp, m_cube);
        int sizes[2] = {128, 32};
        for (int k = 0; k < 2; k++) {
            wp_proj oc, ol;
            init(&oc, &wp_proj_cube, sizes[k]);
            init(&ol, &wp_proj_latlong, 2 * sizes[k]);
            wp_image *oc_p[6], *ol_p[1];
            convert(ls, &oc, WP_FILTER_EWA, NULL, oc_p);
            convert(cs, &ol, WP_FILTER_EWA, NULL, ol_p);
            double m1[3], m2[3];
            weighted_mean(&oc, oc_p, m1);
            weighted_mean(&ol, ol_p, m2);
            double e1 = 0, e2 = 0;
            for (int c = 0; c < 3; c++) {
                e1 = fmax(e1, fabs(m1[c] / m_ll[c] - 1));
                e2 = fmax(e2, fabs(m2[c] / m_cube[c] - 1));
            }
            printf("energy %s: latlong → cube %d: %.2e, cube → latlong %d: %.2e\n",
                   envs[e].name, sizes[k], e1, 4 * sizes[k], e2);
            CHECK(e1 < envs[e].tol, "%s latlong → cube %d: mean off by %.3g", envs[e].name,
                  sizes[k], e1);
            CHECK(e2 < envs[e].tol, "%s cube → latlong %d: mean off by %.3g", envs[e].name,
                  4 * sizes[k], e2);
            destroy(&oc, oc_p);
            destroy(&ol, ol_p);
        }
        wp_source_destroy(ls);
        wp_source_destroy(cs);
        destroy(&ll, lp);
        destroy(&cube, cp);
    }
}

/* ---- the kernels and sharp.c's reconstruction ---- */

/* A plane of w × h texels, border WP__BORDER, holding f(x, y) at texel
 * centres (the border too). */
static void plane_of(wp_plane *p, int w, int h, double (*f)(double, double))
{
    wp_error err;
    CHECK(wp__plane_alloc(p, w, h, 3, WP__BORDER, &err) == WP_OK, "plane");
    for (int y = -WP__BORDER; y < h + WP__BORDER; y++)
        for (int x = -WP__BORDER; x < w + WP__BORDER; x++) {
            float *t = p->origin + (ptrdiff_t)y * (ptrdiff_t)p->stride + (ptrdiff_t)x * 3;
            double v = f(x + 0.5, y + 0.5);
            t[0] = (float)v, t[1] = (float)(2 * v), t[2] = 1;
        }
}

static double ramp(double x, double y) { return 0.25 * x - 0.125 * y + 3; }

/* Dark sky with a bright sun of 3 × 3 texels and a lone bright texel. */
static double sun_texels(double x, double y)
{
    bool sun = fabs(x - 20) < 1.6 && fabs(y - 20) < 1.6;
    bool spike = fabs(x - 30.5) < 0.6 && fabs(y - 12.5) < 0.6;
    return sun || spike ? 1000 : 0.01;
}

static void kernels(void)
{
    static const wp_filter fs[] = {WP_FILTER_LANCZOS, WP_FILTER_LANCZOS3,
                                   WP_FILTER_SPLINE16, WP_FILTER_SPLINE36,
                                   WP_FILTER_SPLINE64};
    wp_plane rp;
    plane_of(&rp, 40, 40, ramp);
    for (size_t f = 0; f < sizeof fs / sizeof fs[0]; f++) {
        const wp__kernel *k = wp__kernel_of(fs[f]);
        const char *name = wp_filter_name(fs[f]);
        CHECK(k && k->radius <= WP__KERNEL_MAX_RADIUS && k->radius <= WP__BORDER,
              "%s: no kernel", name);
        CHECK(wp_filter_parse(name) == (int)fs[f], "%s does not parse", name);
        /* Interpolating (1 at 0, 0 at the other integers), symmetric, and
         * a partition of unity (splines exactly, Lanczos nearly). */
        double worst_sym = 0, worst_sum = 0, worst_int = fabs(k->fn(0) - 1);
        for (int n = 1; n <= k->radius; n++)
            worst_int = fmax(worst_int, fabs(k->fn(n)) + fabs(k->fn(-n)));
        for (double t = 0; t < 1; t += 1.0 / 64) {
            double sum = 0;
            for (int i = -k->radius; i <= k->radius; i++) {
                sum += k->fn(t + i);
                worst_sym = fmax(worst_sym, fabs(k->fn(t + i) - k->fn(-t - i)));
            }
            worst_sum = fmax(worst_sum, fabs(sum - 1));
        }
        bool spline = k->poly != NULL;
        printf("kernel %s: interpolation %.1e, symmetry %.1e, Σ − 1 %.1e\n", name,
               worst_int, worst_sym, worst_sum);
        CHECK(worst_int < 1e-12 && worst_sym < 1e-12, "%s: not interpolating (%g) or "
              "symmetric (%g)", name, worst_int, worst_sym);
        CHECK(worst_sum < (spline ? 1e-12 : 2e-2), "%s: weights sum to 1 ± %g", name,
              worst_sum);
        /* The filter's weights are normalised: constants exactly, and
         * linear ramps (splines exactly; Lanczos, whose weights are not a
         * partition of unity, within 5 % of the ramp's step per texel). */
        double worst = 0;
        for (int q = 0; q < 200; q++) {
            double x = 10 + 20 * ((q * 37) % 200) / 200.0, y = 10 + 20 * ((q * 91) % 200) / 200.0;
            float v[3];
            wp__filter_kernel(&rp, k, x, y, v);
            worst = fmax(worst, fabs(v[0] - ramp(x, y)));
            worst = fmax(worst, fabs(v[2] - 1));
        }
        CHECK(worst < (spline ? 2e-5 : 0.05 * 0.25), "%s: ramp off by %g", name, worst);
    }

    /* sharp.c: constants exactly, ramps, at any scale and orientation. */
    double worst_c = 0, worst_r = 0, worst_r1 = 0;
    for (int q = 0; q < 400; q++) {
        double x = 14 + 12 * ((q * 37) % 400) / 400.0, y = 14 + 12 * ((q * 91) % 400) / 400.0;
        double th = 0.1 * q, s1 = 0.2 + 0.01 * (q % 300), s2 = s1 * (0.1 + 0.9 * ((q * 7) % 10) / 9.0);
        float v[3];
        wp__ewa_sharp(&rp, x, y, s1, s2, fabs(cos(th)), sin(th) * (cos(th) < 0 ? -1 : 1), 0, v);
        worst_c = fmax(worst_c, fabs(v[2] - 1));
        worst_r = fmax(worst_r, fabs(v[0] - ramp(x, y)));
        if (q % 4 == 0) { /* axis-aligned, at 1:1 and in magnification */
            wp__ewa_sharp(&rp, x, y, 1, fmin(s2, 1), 1, 0, 0, v);
            worst_r1 = fmax(worst_r1, fabs(v[0] - ramp(x, y)));
        }
    }
    printf("sharp: constant %.1e, ramp %.1e (aligned at 1:1 %.1e)\n", worst_c, worst_r,
           worst_r1);
    CHECK(worst_c < 1e-6, "sharp: a constant is off by %g", worst_c);
    CHECK(worst_r1 < 2e-5, "sharp: an aligned ramp at 1:1 is off by %g", worst_r1);
    /* Turned off the texel grid, the kernel's product along the
     * ellipse's axes is not exactly linear on the texels it covers: 5 %
     * of the ramp's step per texel (0.25) at most. */
    CHECK(worst_r < 0.05 * 0.25, "sharp: a ramp is off by %g", worst_r);
    /* Its share: 1 for small footprints, 0 for large, continuous. */
    CHECK(wp__ewa_sharp_share(1, 1) == 1 && wp__ewa_sharp_share(40, 1) == 0 &&
              wp__ewa_sharp_share(4, 4) == 0 && fabs(wp__ewa_sharp_share(2.5, 2.5) - 0.5) < 1e-6,
          "sharp share");
    free(rp.mem);

    /* Never negative, never above the brightest texel, around a sun of
     * 1000 on a sky of 0.01: the clamp holds the kernel's rings. */
    wp_plane sp;
    plane_of(&sp, 40, 40, sun_texels);
    double lo = INFINITY, hi = -INFINITY, ring = 0;
    for (int q = 0; q < 4000; q++) {
        double x = 10 + 25 * ((q * 37) % 4000) / 4000.0, y = 8 + 20 * ((q * 91) % 4000) / 4000.0;
        double th = 0.37 * q, s1 = 0.1 + 0.001 * (q % 3000), s2 = s1 * (0.2 + 0.8 * ((q * 7) % 10) / 9.0);
        float v[3];
        wp__ewa_sharp(&sp, x, y, s1, s2, fabs(cos(th)), sin(th) * (cos(th) < 0 ? -1 : 1), 0, v);
        lo = fmin(lo, v[0]), hi = fmax(hi, v[0]);
        /* unclamped, the first ring would go below 0 */
        if (hypot(x - 20, y - 20) > 3.5 && hypot(x - 30.5, y - 12.5) > 2.5)
            ring = fmax(ring, v[0]);
    }
    printf("sharp around a sun of 1000 on 0.01: %g … %g\n", lo, hi);
    CHECK(lo >= 0.01f - 1e-6 && hi <= 1000.0f, "sharp rings out of range: %g … %g", lo, hi);
    free(sp.mem);
}

/* sharp.c's highlight floor. A direction-encoded latlong, whose values
 * pass zero (so the support's contrast is unbounded there), never takes
 * the highlight tent: its floor, 8 × the mean |value|, is above every
 * texel, and the result is the plain clamped kernel's. Without the floor
 * (the contrast alone, as before it) the tent fires there. A sun above
 * the floor still takes it (sun_flux() measures its flux). */
static void highlight_floor(void)
{
    wp_proj ll;
    init(&ll, &wp_proj_latlong, 64);
    field dir = {1, 0};
    wp_image *lp[1];
    render(&ll, field_eval, &dir, 2, lp);
    wp_source *src = make_source(&ll, lp);
    float f = wp__ewa_sharp_floor(src);
    CHECK(f == wp__ewa_sharp_floor(src), "floor not kept: %g", f);
    /* mean |value| of the directions' components: about ½ */
    CHECK(f > 8 * 0.4 && f < 8 * 0.6, "directions' floor %g, not about 4", f);
    const wp_plane *p = &src->plane[0];
    int fired = 0, moved = 0;
    for (int q = 0; q < 4000; q++) {
        double x = 2 + (p->width - 4) * ((q * 37) % 4000) / 4000.0;
        double y = 2 + (p->height - 4) * ((q * 91) % 4000) / 4000.0;
        double th = 0.37 * q, s1 = 0.3 + 0.0006 * (q % 4000), s2 = s1 * (0.3 + 0.7 * ((q * 7) % 10) / 9.0);
        double ux = fabs(cos(th)), uy = sin(th) * (cos(th) < 0 ? -1 : 1);
        float a[3], b[3], c[3];
        wp__ewa_sharp(p, x, y, s1, s2, ux, uy, f, a);
        wp__ewa_sharp(p, x, y, s1, s2, ux, uy, FLT_MAX, b);
        wp__ewa_sharp(p, x, y, s1, s2, ux, uy, 0, c);
        moved += memcmp(a, b, sizeof a) != 0;
        fired += memcmp(c, b, sizeof c) != 0;
    }
    printf("directions: floor %g; with it %d of 4000 footprints take the tent, "
           "without it %d\n", f, moved, fired);
    CHECK(moved == 0, "%d direction footprints took the highlight tent", moved);
    CHECK(fired > 0, "the contrast alone never fired: the test sees nothing");
    wp_source_destroy(src);
    destroy(&ll, lp);
}

/* A black sphere with a sun of radius r (degrees) at dir. */
typedef struct sun_field {
    double dir[3], cosr;
} sun_field;

static void sun_eval(const void *user, const double d[3], float *out)
{
    const sun_field *s = user;
    double c = d[0] * s->dir[0] + d[1] * s->dir[1] + d[2] * s->dir[2];
    out[0] = out[1] = out[2] = c >= s->cosr ? 1000.0f : 0.0f;
    out[2] = 1;
}

/* The flux of suns through latlong → cube with EWA: the solid-angle
 * weighted mean of the output against the input's (the truth's is the
 * input's, as every pixel's footprint tiles the sphere). A sun on the
 * horizon of a few texels at about 1:1 (sharp.c's clamp cuts its rings
 * on a black sky), and one 2° from the pole, where the footprints are
 * 28:1 and more (the old eccentricity clamp added 2.5 % there). Also: no
 * output is negative. */
static void sun_flux(void)
{
    /* tol: the flux error allowed. The polar suns were +4.4 % and
     * +1.7 % with the minor axis lengthened to 1/16 of the major; they
     * read −0.11 % and +0.47 % with the minor axis kept, and +0.01 …
     * +0.02 % and −0.05 % with bent pixels split (resample.c, BEND).
     * On the horizon the clamp of sharp.c's rings added flux where a
     * ring of the sun would go below the black sky, +3.6 % for a sun of
     * 1.7 texels' radius and +0.6 % for one of 4.3; with the tent's area
     * weights near highlights (sharp.c) both are within 0.002 %. */
    struct { double lat, lon, r; int ll, cube; double tol; } cases[] = {
        {0, 30, 0.6, 512, 256, 0.0005},  /* 1024 × 512 → 256: 1:1 */
        {0, 30, 1.5, 512, 256, 0.0005},
        {88, 40, 0.6, 1024, 256, 0.001}, /* 2048 × 1024 → 256: the pole */
        {88, 40, 0.6, 512, 512, 0.001},
        {88, 40, 0.6, 1024, 128, 0.001},   /* 4:1 */
        {88.7, 40, 0.25, 1024, 128, 0.001}, /* the detail scene's polar sun */
    };
    for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++) {
        sun_field sf;
        double la = cases[k].lat * M_PI / 180, lo = cases[k].lon * M_PI / 180;
        sf.dir[0] = sin(lo) * cos(la), sf.dir[1] = sin(la), sf.dir[2] = cos(lo) * cos(la);
        sf.cosr = cos(cases[k].r * M_PI / 180);
        wp_proj ll, cube;
        init(&ll, &wp_proj_latlong, cases[k].ll);
        init(&cube, &wp_proj_cube, cases[k].cube);
        wp_image *lp[1], *cp[6];
        render(&ll, sun_eval, &sf, 4, lp);
        wp_source *ls = make_source(&ll, lp);
        convert(ls, &cube, WP_FILTER_EWA, NULL, cp);
        double m_in[3], m_out[3];
        weighted_mean(&ll, lp, m_in);
        weighted_mean(&cube, cp, m_out);
        float least = INFINITY;
        for (int f = 0; f < 6; f++)
            for (int y = 0; y < cube.height; y++)
                for (int x = 0; x < cube.width; x++)
                    least = fminf(least, wp_image_pixel(cp[f], x, y)[0]);
        double e = m_out[0] / m_in[0] - 1;
        printf("sun of %.1f° at latitude %g, latlong %d → cube %d: flux %+.4f %%, "
               "least %g\n", cases[k].r, cases[k].lat, 2 * cases[k].ll, cases[k].cube,
               100 * e, least);
        CHECK(fabs(e) < cases[k].tol, "sun at latitude %g (%.1f°): flux off by %+.3f %%",
              cases[k].lat, cases[k].r, 100 * e);
        CHECK(least >= 0, "negative output %g", least);
        wp_source_destroy(ls);
        destroy(&ll, lp);
        destroy(&cube, cp);
    }
}

/* The flux of small suns near a pole through minification both ways
 * (issue 22): latlong 2048 × 1024 → cube 128 (4:1) and cube 256 →
 * latlong 256 × 128 (4:1), suns of 0.5° (2.8 texels of the latlong, 1.4
 * of the cube) 1 to 8° from the north pole at several longitudes, on
 * black, so the solid-angle weighted mean is the sun's flux. Each pixel's
 * footprint there is a parallelogram of its centre's Jacobian while the
 * mapping bends across the pixel (a pixel ρ pixels from the pole: its
 * Jacobian changes by about 1/ρ of itself), and a latlong output's pole
 * rows are wedges whose solid angle grows across them: before the bent
 * pixels were split (resample.c, BEND) these read −5.1 … +6.3 % (latlong
 * → cube) and −6.8 … +27.8 % (cube → latlong; supersample 16, a mean
 * uniform over the pixel's coordinates, reads the same). Within 0.1 %
 * now, and no output negative. Not covered: a sun over the pole pixel
 * itself (within about one output pixel of the pole), where a latlong
 * input's point reconstruction already errs (latlong → cube +0.4 … 0.7 %
 * for EWA, +1.3 % for supersample 16). */
static void pole_flux(void)
{
    struct { bool to_cube; double colat, lon; } cases[] = {
        {true, 1, 10}, {true, 1.3, 0}, {true, 1.3, 33}, {true, 2.5, 8},
        {true, 4, 40}, {true, 8, 20},
        {false, 0.7, 0}, {false, 1.3, 17}, {false, 2, 33}, {false, 3, 10},
        {false, 5, 25},
    };
    for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++) {
        sun_field sf;
        double la = (90 - cases[k].colat) * M_PI / 180, lo = cases[k].lon * M_PI / 180;
        sf.dir[0] = sin(lo) * cos(la), sf.dir[1] = sin(la), sf.dir[2] = cos(lo) * cos(la);
        sf.cosr = cos(0.5 * M_PI / 180);
        wp_proj in, out;
        if (cases[k].to_cube) {
            init(&in, &wp_proj_latlong, 1024);
            init(&out, &wp_proj_cube, 128);
        } else {
            init(&in, &wp_proj_cube, 256);
            init(&out, &wp_proj_latlong, 128);
        }
        wp_image *ip[6], *op[6];
        render(&in, sun_eval, &sf, 4, ip);
        wp_source *src = make_source(&in, ip);
        convert(src, &out, WP_FILTER_EWA, NULL, op);
        double m_in[3], m_out[3];
        weighted_mean(&in, ip, m_in);
        weighted_mean(&out, op, m_out);
        float least = INFINITY;
        for (int f = 0; f < out.cls->planes; f++)
            for (int y = 0; y < out.height; y++)
                for (int x = 0; x < out.width; x++)
                    least = fminf(least, wp_image_pixel(op[f], x, y)[0]);
        double e = m_out[0] / m_in[0] - 1;
        printf("sun %g° from the pole at longitude %g, %s: flux %+.4f %%, least %g\n",
               cases[k].colat, cases[k].lon,
               cases[k].to_cube ? "latlong 2048 → cube 128" : "cube 256 → latlong 256",
               100 * e, least);
        CHECK(fabs(e) < 0.001, "sun %g° from the pole at longitude %g (%s): flux off by "
              "%+.3f %%", cases[k].colat, cases[k].lon,
              cases[k].to_cube ? "latlong → cube" : "cube → latlong", 100 * e);
        CHECK(least >= 0, "negative output %g", least);
        wp_source_destroy(src);
        destroy(&in, ip);
        destroy(&out, op);
    }
}

/* Largest |v − 0.5| over a cube's pixels (channel 0), and the mean. */
static double spread(const wp_proj *p, wp_image *const planes[], double *mean)
{
    double worst = 0, s = 0;
    long n = 0;
    for (int i = 0; i < 6; i++)
        for (int y = 0; y < p->height; y++)
            for (int x = 0; x < p->width; x++) {
                double v = wp_image_pixel(planes[i], x, y)[0];
                worst = fmax(worst, fabs(v - 0.5));
                s += v;
                n++;
            }
    *mean = s / (double)n;
    return worst;
}

static float checks_at(int x, int y)
{
    return (float)((x + y) & 1);
}

/* The largest |Σ ±w| / 2Σw of the filter's weights over a checkerboard of
 * 1-texel checks, over sub-texel positions and the narrowest footprints
 * the test below has (1.5 texels across, 1.5 … 6 along, four
 * orientations): the most a checkerboard's alternation can survive EWA,
 * reached where an output pixel spans under 2 texels. Wider footprints
 * leave less. */
static double checker_bound(void)
{
    wp_plane p;
    wp_error err;
    wp__plane_alloc(&p, 32, 32, 1, WP__EWA_BORDER, &err);
    for (int y = -p.border; y < p.height + p.border; y++)
        for (int x = -p.border; x < p.width + p.border; x++)
            p.origin[(ptrdiff_t)y * (ptrdiff_t)p.stride + x] =
                checks_at(x + 64, y + 64);
    double worst = 0;
    for (double along = 1.5; along <= 6; along *= 2)
        for (int r = 0; r < 4; r++) {
            double th = r * M_PI / 8, c = cos(th), sn = sin(th);
            double J[2][2] = {{along * c, -1.5 * sn}, {along * sn, 1.5 * c}};
            wp__ewa_box b;
            box_of((const double(*)[2])J, &b);
            for (int q = 0; q < 121; q++) {
                float o;
                wp__ewa_level(&p, 16 + (q % 11) / 10.0, 16 + (q / 11) / 10.0, &b, &o);
                worst = fmax(worst, fabs(o - 0.5));
            }
        }
    free(p.mem);
    return worst;
}

/* Checks of 1 texel in a 1024 × 512 latlong, shrunk 4:1 onto cube faces of
 * 64 (the map's own cube has faces of 256): flat grey within the bound
 * above (the faces' corner pixels span about 1.7 texels, so the bound is
 * reached there), where bilinear keeps the checks. (Checks of 3 texels are
 * no test of flatness: at the faces' corners a pixel spans less than a
 * check, and the true box average there is black or white.) */
static void checkerboard(void)
{
    double bound = checker_bound();
    wp_proj ll;
    init(&ll, &wp_proj_latlong, 512);
    wp_image *lp[1];
    wp_error err;
    wp_image_create(&lp[0], ll.width, ll.height, 3, &err);
    for (int y = 0; y < ll.height; y++)
        for (int x = 0; x < ll.width; x++) {
            float *o = wp_image_pixel(lp[0], x, y);
            o[0] = o[1] = o[2] = checks_at(x, y);
        }
    wp_source *src = make_source(&ll, lp);
    wp_proj cube;
    init(&cube, &wp_proj_cube, 64);
    wp_image *ce[6], *cb[6];
    convert(src, &cube, WP_FILTER_EWA, NULL, ce);
    convert(src, &cube, WP_FILTER_BILINEAR, NULL, cb);
    double me, mb;
    double se = spread(&cube, ce, &me), sb = spread(&cube, cb, &mb);
    printf("checks of 1: spread |v − ½| ewa %.4f (bound %.4f, mean %.4f), bilinear %.4f "
           "(mean %.4f)\n", se, bound, me, sb, mb);
    CHECK(se <= bound + 1e-3, "checks of 1 through EWA: spread %.3g > bound %.3g", se, bound);
    CHECK(fabs(me - 0.5) < 1e-3, "checks of 1 through EWA: mean %.4f", me);
    CHECK(sb > 0.3, "checks of 1 through bilinear: spread only %.3g (test cannot "
                    "discriminate)", sb);
    destroy(&cube, ce);
    destroy(&cube, cb);
    wp_source_destroy(src);
    wp_image_destroy(lp[0]);
}

/* The pixel across the edge of plane pl from (x, y), one pixel in
 * direction (dx, dy), found through the direction of its centre. */
static const float *across(const wp_proj *p, wp_image *const planes[], int pl,
                           int x, int y, int dx, int dy)
{
    double d[3], sx, sy;
    int sp;
    wp_proj_to_dir(p, pl, x + dx + 0.5, y + dy + 0.5, d, NULL);
    wp_proj_from_dir(p, d, &sp, &sx, &sy, NULL);
    int ix = (int)floor(sx), iy = (int)floor(sy);
    ix = ix < 0 ? 0 : (ix >= p->width ? p->width - 1 : ix);
    iy = iy < 0 ? 0 : (iy >= p->height ? p->height - 1 : iy);
    return wp_image_pixel(planes[sp], ix, iy);
}

static double vdiff(const float *a, const float *b)
{
    double m = 0;
    for (int c = 0; c < 3; c++)
        m = fmax(m, fabs((double)a[c] - b[c]));
    return m;
}

/* Interior neighbour differences (max, over pairs wholly inside a plane)
 * and differences across a cube's edges. */
static void cube_diffs(const wp_proj *p, wp_image *const planes[], double *inner,
                       double *edge)
{
    int n = p->width;
    *inner = *edge = 0;
    for (int f = 0; f < 6; f++)
        for (int y = 0; y < n; y++)
            for (int x = 0; x < n; x++) {
                const float *v = wp_image_pixel(planes[f], x, y);
                if (x + 1 < n)
                    *inner = fmax(*inner, vdiff(v, wp_image_pixel(planes[f], x + 1, y)));
                if (y + 1 < n)
                    *inner = fmax(*inner, vdiff(v, wp_image_pixel(planes[f], x, y + 1)));
                if (x == 0)
                    *edge = fmax(*edge, vdiff(v, across(p, planes, f, x, y, -1, 0)));
                if (x == n - 1)
                    *edge = fmax(*edge, vdiff(v, across(p, planes, f, x, y, 1, 0)));
                if (y == 0)
                    *edge = fmax(*edge, vdiff(v, across(p, planes, f, x, y, 0, -1)));
                if (y == n - 1)
                    *edge = fmax(*edge, vdiff(v, across(p, planes, f, x, y, 0, 1)));
            }
}

/* The same for a latlong: its seam column and across each pole. */
static double pole_diff;
static void latlong_diffs(const wp_proj *p, wp_image *const planes[], double *inner,
                          double *edge)
{
    int w = p->width, h = p->height;
    *inner = *edge = 0;
    pole_diff = 0;
    for (int y = 0; y < h; y++)
        for (int x = 0; x < w; x++) {
            const float *v = wp_image_pixel(planes[0], x, y);
            if (x + 1 < w)
                *inner = fmax(*inner, vdiff(v, wp_image_pixel(planes[0], x + 1, y)));
            if (y + 1 < h)
                *inner = fmax(*inner, vdiff(v, wp_image_pixel(planes[0], x, y + 1)));
            if (x == 0)
                *edge = fmax(*edge, vdiff(v, wp_image_pixel(planes[0], w - 1, y)));
            if (y == 0 || y == h - 1)
                pole_diff = fmax(pole_diff, vdiff(v, wp_image_pixel(planes[0], (x + w / 2) % w, y)));
        }
}

/* Largest error against the truth (the field supersampled straight into
 * the output) over pixels near the input's seams and elsewhere. */
static void seams(void)
{
    field f = {0, 3}, fine = {0, 9};
    wp_proj cin, lin;
    init(&cin, &wp_proj_cube, 96);
    init(&lin, &wp_proj_latlong, 192);
    wp_image *cp[6], *lp[1];
    render(&cin, field_eval, &f, 4, cp);
    render(&lin, field_eval, &f, 4, lp);
    wp_source *cs = make_source(&cin, cp), *ls = make_source(&lin, lp);
    wp_image *cp9[6], *lp9[1];
    render(&cin, field_eval, &fine, 4, cp9);
    render(&lin, field_eval, &fine, 4, lp9);
    wp_source *cs9 = make_source(&cin, cp9), *ls9 = make_source(&lin, lp9);
    const wp_source *srcs9[2] = {cs9, ls9};
    const wp_source *srcs[2] = {cs, ls};
    const char *names[2] = {"cube 96", "latlong 384×192"};
    double rot[2][3] = {{0, 0, 0}, {30, 20, 10}};
    int sizes[] = {96, 48, 24, 12, 6};
    for (int s = 0; s < 2; s++)
        for (int r = 0; r < 2; r++)
            for (size_t k = 0; k < sizeof sizes / sizeof sizes[0]; k++) {
                wp_proj oc, ol;
                init(&oc, &wp_proj_cube, sizes[k]);
                init(&ol, &wp_proj_latlong, sizes[k]);
                wp_image *oc_p[6], *ol_p[1];
                convert(srcs[s], &oc, WP_FILTER_EWA, rot[r], oc_p);
                convert(srcs[s], &ol, WP_FILTER_EWA, rot[r], ol_p);
                double ci, ce, li, le;
                cube_diffs(&oc, oc_p, &ci, &ce);
                latlong_diffs(&ol, ol_p, &li, &le);
                double lp = pole_diff;
                wp_image *bl_p[1];
                convert(srcs[s], &ol, WP_FILTER_BILINEAR, rot[r], bl_p);
                double bi, be;
                latlong_diffs(&ol, bl_p, &bi, &be);
                if (k == 0 || k == 3)
                    printf("seams %s rot %d → %d: cube edge %.4f inner %.4f; latlong seam "
                           "%.4f pole %.4f inner %.4f (bilinear: pole %.4f inner %.4f)\n",
                           names[s], r, sizes[k], ce, ci, le, lp, li, pole_diff, bi);
                destroy(&ol, bl_p);
                CHECK(ce <= ci, "%s (rotation %d) → cube %d: edge difference %.4g > "
                      "interior %.4g", names[s], r, sizes[k], ce, ci);
                /* A latlong of 12 × 6 has pixels of 30°: the field is not
                 * smooth at that scale. */
                if (sizes[k] >= 12) {
                    CHECK(le <= li, "%s (rotation %d) → latlong %d: seam difference %.4g "
                          "> interior %.4g", names[s], r, 2 * sizes[k], le, li);
                    /* Across a pole is one pixel height, as between vertical
                     * neighbours: equal differences would be expected of
                     * centre samples. But a pole row's pixels are wedges,
                     * split into sub-pixels weighted by solid angle
                     * (resample.c, BEND), and a wedge's solid-angle centre
                     * lies 2/3 of a row from the pole: across it two
                     * pixels are 4/3 rows apart, against about 0.9 between
                     * rows 0 and 1 (measured 1.30 … 1.33 of the interior;
                     * 1.05 with centre footprints). */
                    CHECK(lp <= 1.4 * li, "%s (rotation %d) → latlong %d: pole difference %.4g "
                          "> interior %.4g", names[s], r, 2 * sizes[k], lp, li);
                }
                destroy(&oc, oc_p);
                destroy(&ol, ol_p);
            }

    /* Against the truth, on a livelier field: pixels whose footprint
     * crosses an input seam are no worse than the others. Minify 4:1 so
     * that pyramid borders are read; rotate so that the input's seams
     * cross output planes. For the latlong, "near" is its seam column
     * below 60° of latitude (nearer the poles the footprints are wider,
     * hence blurrier, everywhere; the poles are checked above). */
    for (int s = 0; s < 2; s++) {
        wp_proj out;
        init(&out, &wp_proj_cube, 24);
        wp_image *op[6], *tp[6];
        double ypr[3] = {30, 20, 10};
        convert(srcs9[s], &out, WP_FILTER_EWA, ypr, op);
        render(&out, field_eval, &fine, 1, tp); /* unrotated truth: rotate below */
        double R[3][3];
        wp_rotation_from_ypr(R, ypr[0], ypr[1], ypr[2]);
        double near = 0, far = 0;
        for (int i = 0; i < 6; i++)
            for (int y = 0; y < out.height; y++)
                for (int x = 0; x < out.width; x++) {
                    double d[3], q[3], sx, sy;
                    int sp;
                    wp_proj_to_dir(&out, i, x + 0.5, y + 0.5, d, NULL);
                    for (int a = 0; a < 3; a++)
                        q[a] = R[a][0] * d[0] + R[a][1] * d[1] + R[a][2] * d[2];
                    float t[3];
                    field_eval(&fine, q, t);
                    const wp_proj *ip = s == 0 ? &cin : &lin;
                    wp_proj_from_dir(ip, q, &sp, &sx, &sy, NULL);
                    /* Within 12 input texels (a footprint) of a seam. */
                    double m = fmin(fmin(sx, ip->width - sx), fmin(sy, ip->height - sy));
                    if (s == 1) {
                        if (fabs(q[1]) > sin(M_PI / 3))
                            continue;
                        m = fmin(sx, ip->width - sx);
                    }
                    double e = vdiff(wp_image_pixel(op[i], x, y), t);
                    if (m < 12)
                        near = fmax(near, e);
                    else
                        far = fmax(far, e);
                }
        printf("seams %s → cube 24 rotated: error near input seams %.4f, elsewhere %.4f\n",
               names[s], near, far);
        CHECK(near <= 1.25 * far, "%s: error near seams %.4g vs %.4g elsewhere", names[s],
              near, far);
        destroy(&out, op);
        destroy(&out, tp);
    }
    wp_source_destroy(cs);
    wp_source_destroy(ls);
    wp_source_destroy(cs9);
    wp_source_destroy(ls9);
    destroy(&cin, cp);
    destroy(&lin, lp);
    destroy(&cin, cp9);
    destroy(&lin, lp9);
}

/* Direction-encoded maps keep their geometry through EWA, every pair.
 * Errors are judged in pixels of the coarser of input and output where
 * they happen: EWA averages over the output pixel's footprint, and the
 * mean direction over a footprint that the projections bend (a disc
 * map's rim, a latlong's poles) sits off its centre by a fraction of the
 * footprint. */
static void geometry(void)
{
    field dirs = {1, 0};
    for (const wp_proj_class *const *a = wp_proj_all(); *a; a++) {
        wp_proj in;
        init(&in, *a, 96);
        wp_image *ip[6];
        render(&in, field_eval, &dirs, 1, ip);
        wp_source *src = make_source(&in, ip);
        for (const wp_proj_class *const *b = wp_proj_all(); *b; b++) {
            wp_proj out;
            init(&out, *b, 40);
            wp_image *op[6];
            convert(src, &out, WP_FILTER_EWA, NULL, op);
            double worst = 0;
            int n = 0;
            for (int pl = 0; pl < out.cls->planes; pl++)
                for (int y = 0; y < out.height; y++)
                    for (int x = 0; x < out.width; x++) {
                        double d[3];
                        if (!wp_proj_to_dir(&out, pl, x + 0.5, y + 0.5, d, NULL))
                            continue;
                        if (in.cls->border == WP_BORDER_CLAMP && !in.cls->pieces && d[2] < -0.85)
                            continue;
                        /* The half cube and fisheyes leave the rest zero. */
                        if (!covered(&in, d))
                            continue;
                        const float *v = wp_image_pixel(op[pl], x, y);
                        double m = sqrt((double)v[0] * v[0] + (double)v[1] * v[1] +
                                        (double)v[2] * v[2]);
                        double c[3] = {v[0] / m - d[0], v[1] / m - d[1], v[2] / m - d[2]};
                        double e = 2 * asin(fmin(1.0, 0.5 * sqrt(c[0] * c[0] + c[1] * c[1] +
                                                                 c[2] * c[2])));
                        if (!(e == e))
                            e = M_PI;
                        double J[3][2];
                        wp_proj_to_dir(&out, pl, x + 0.5, y + 0.5, d, J);
                        double ox = sqrt(J[0][0] * J[0][0] + J[1][0] * J[1][0] + J[2][0] * J[2][0]);
                        double oy = sqrt(J[0][1] * J[0][1] + J[1][1] * J[1][1] + J[2][1] * J[2][1]);
                        worst = fmax(worst, e / fmax(input_px(&in, d), fmax(ox, oy)));
                        n++;
                    }
            /* Equal-area maps squeeze latitude toward their poles, where
             * footprints become long and are widened by the eccentricity
             * clamp: 0.5 there, 0.35 elsewhere. */
            /* The orthographic fisheye squeezes its rim the same way. */
            double tol = in.cls == &wp_proj_equalarea || out.cls == &wp_proj_orthographic
                             ? 0.5 : 0.35;
            /* The dual paraboloid's two discs meet at its equator, where
             * the default's spline16 taps reach a texel across the rim
             * (0.40 at worst, into the barrel; 0.50 into the horizon band,
             * whose lowest row runs along that rim). */
            if (in.cls == &wp_proj_dualparaboloid)
                tol = out.cls == &wp_proj_horizon ? 0.55 : 0.45;
            CHECK(worst <= tol && n > 0, "%s → %s (ewa): worst %.4f pixels",
                  (*a)->name, (*b)->name, worst);
            destroy(&out, op);
        }
        wp_source_destroy(src);
        destroy(&in, ip);
    }
}

/* The cone API: a constant, a step across the horizon, and the mean
 * direction of a direction-encoded map (on the axis, and shortened as the
 * cone's footprint says). */
static void cone(void)
{
    wp_proj ll;
    init(&ll, &wp_proj_latlong, 256);
    field step = {2, 0}, dirs = {1, 0};
    wp_image *sp[1], *dp[1];
    render(&ll, field_eval, &step, 8, sp);
    render(&ll, field_eval, &dirs, 1, dp);
    wp_source *ss = make_source(&ll, sp), *ds = make_source(&ll, dp);
    float v[3];
    double th = 10 * M_PI / 180;
    double horizon[3] = {0.6, 0, -0.8}, up[3] = {0, 1, 1}, down[3] = {1, -1, 0};
    CHECK(wp_source_sample_cone(ss, WP_FILTER_EWA, horizon, th, v), "cone covered");
    CHECK_NEAR(v[0], 0.5, 0.02, "step at the horizon");
    wp_source_sample_cone(ss, WP_FILTER_EWA, up, th, v);
    CHECK_NEAR(v[0], 1, 1e-3, "step 45° up, cone of 10°");
    wp_source_sample_cone(ss, WP_FILTER_EWA, down, th, v);
    CHECK_NEAR(v[0], 0, 1e-3, "step 45° down, cone of 10°");

    /* Mean direction of a direction-encoded map, on a latlong and on a
     * cube: along the axis; |mean| = E[cos φ] over the cone's footprint, a
     * square of side √3·tan θ on the tangent plane (σ = tan θ / 2). The
     * filter's weights add a texel's width to the square's edges, which
     * these point-sampled maps do not have, and sum few texels for the
     * smallest cones (2° is 3 … 5 texels across), so 1 − |mean| comes out
     * 1 … 1.6 × the ideal. One Jacobian cannot follow a latlong's bending
     * over a wide cone (the paper's argument for the cube), so there the
     * axis is only checked for cones up to 10°, and not for cones around a
     * pole (axis 1), which are no ellipse in a latlong at all. The mean
     * sits off the axis by up to about a tenth of the cone: the linearised
     * footprint is centred on the axis's image while the true conic is
     * not. */
    wp_proj cube;
    init(&cube, &wp_proj_cube, 128);
    wp_image *cp[6];
    render(&cube, field_eval, &dirs, 1, cp);
    wp_source *cds = make_source(&cube, cp);
    const wp_source *dsrc[2] = {ds, cds};
    double axes[][3] = {{0.3, 0.4, 0.866}, {0.02, 1, 0.01}, {-1, 0.1, 0}, {0.2, -0.9, 0.3},
                        {0.7, 0.7, 0.1}};
    double angles[] = {2, 10, 30};
    double lo = 1e9, hi = 0;
    for (int q = 0; q < 2; q++)
        for (size_t k = 0; k < sizeof axes / sizeof axes[0]; k++)
            for (size_t a = 0; a < sizeof angles / sizeof angles[0]; a++) {
                double t = angles[a] * M_PI / 180;
                wp_source_sample_cone(dsrc[q], WP_FILTER_EWA, axes[k], t, v);
                double n = sqrt(axes[k][0] * axes[k][0] + axes[k][1] * axes[k][1] +
                                axes[k][2] * axes[k][2]);
                double m = sqrt((double)v[0] * v[0] + (double)v[1] * v[1] +
                                (double)v[2] * v[2]);
                double dot = (v[0] * axes[k][0] + v[1] * axes[k][1] + v[2] * axes[k][2]) /
                             (n * m);
                double off = acos(fmin(1.0, dot));
                /* The footprint: a square of side √3·tan θ on the
                 * tangent plane (σ = tan θ / 2 along each side). */
                double sw = 0, sc = 0, hs = sqrt(3.0) * tan(t) / 2;
                for (int i = 0; i < 200; i++)
                    for (int j = 0; j < 200; j++) {
                        double ta = hs * ((i + 0.5) / 100 - 1), tb = hs * ((j + 0.5) / 100 - 1);
                        sw += 1;
                        sc += 1 / sqrt(1 + ta * ta + tb * tb);
                    }
                double ideal = 1 - sc / sw, got = 1 - m;
                if (q == 0 && k == 1)
                    continue;
                lo = fmin(lo, got / ideal);
                hi = fmax(hi, got / ideal);
                /* A 30° cone near a cube edge (axis 4, 45° from two
                 * faces' normals) is linearised in one face's plane,
                 * which is far from the sphere over such a footprint:
                 * its mean is 4.0° off there (3.4° with the former
                 * level choice of 2 … 4 texels across, which was worse
                 * at every other axis: 2.3° against 3.1° at axis 0). */
                if (q == 1 || angles[a] <= 10)
                    CHECK(off < (angles[a] <= 10 ? 0.12 : 0.15) * t, "%s cone %g° at axis %zu: mean %.3g° off the axis",
                          q ? "cube" : "latlong", angles[a], k, off * 180 / M_PI);
                CHECK(got > 0.8 * ideal && got < 1.6 * ideal,
                      "%s cone %g° at axis %zu: 1 − |mean| = %.3g, square footprint %.3g",
                      q ? "cube" : "latlong", angles[a], k, got, ideal);
            }
    printf("cone: 1 − |mean direction| is %.2f … %.2f × the ideal square footprint's\n", lo, hi);
    wp_source_destroy(cds);
    destroy(&cube, cp);
    /* A function source is evaluated at the axis. */
    wp_source *fs;
    wp_error err;
    wp_source_create_fn(&fs, 3, field_eval, &dirs, &err);
    wp_source_sample_cone(fs, WP_FILTER_EWA, up, th, v);
    CHECK(fabs(v[1] - M_SQRT1_2) < 1e-6, "function source cone: %g", v[1]);
    /* EWA without a pyramid is refused by the engine. */
    wp_source *np;
    wp_source_create(&np, &ll, dp, &err);
    wp_image *op[1];
    wp_image_create(&op[0], 8, 4, 3, &err);
    wp_proj small;
    init(&small, &wp_proj_latlong, 4);
    wp_resample_options o;
    wp_resample_options_init(&o);
    o.filter = WP_FILTER_EWA;
    CHECK(wp_resample(np, &small, op, &o, &err) == WP_ERR_USAGE, "EWA without a pyramid");
    CHECK(wp_filter_parse("ewa") == WP_FILTER_EWA &&
              !strcmp(wp_filter_name(WP_FILTER_EWA), "ewa"), "the filter's name");
    wp_image_destroy(op[0]);
    wp_source_destroy(np);
    wp_source_destroy(fs);
    wp_source_destroy(ss);
    wp_source_destroy(ds);
    wp_image_destroy(sp[0]);
    wp_image_destroy(dp[0]);
}

/* Identical output for 1 and 3 threads. */
static void threads(void)
{
    field f = {0, 5};
    wp_proj in, out;
    init(&in, &wp_proj_latlong, 128);
    init(&out, &wp_proj_cube, 37);
    wp_image *ip[1];
    render(&in, field_eval, &f, 1, ip);
    wp_source *src = make_source(&in, ip);
    wp_image *a[6], *b[6];
    wp_error err;
    for (int t = 1; t <= 3; t += 2) {
        wp_image **dst = t == 1 ? a : b;
        for (int i = 0; i < 6; i++)
            wp_image_create(&dst[i], 37, 37, 3, &err);
        wp_resample_options o;
        wp_resample_options_init(&o);
        o.filter = WP_FILTER_EWA;
        o.threads = t;
        wp_rotation_from_ypr(o.rotation, 10, 20, 30);
        wp_resample(src, &out, dst, &o, &err);
    }
    int same = 1;
    for (int i = 0; i < 6; i++)
        same &= !memcmp(a[i]->data, b[i]->data, 37 * 37 * 3 * sizeof(float));
    CHECK(same, "EWA: 3 threads give other pixels than 1");
    destroy(&out, a);
    destroy(&out, b);
    wp_source_destroy(src);
    wp_image_destroy(ip[0]);
}

int main(void)
{
    ellipse();
    symmetry();
    channels();
    pyramid();
    borders();
    constant();
    energy();
    kernels();
    highlight_floor();
    sun_flux();
    pole_flux();
    checkerboard();
    seams();
    geometry();
    cone();
    threads();
    return check_finish("ewa");
}
