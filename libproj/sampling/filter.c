/* filter.c — nearest, bilinear, bicubic (Catmull-Rom) and the separable
 * interpolating kernels (Lanczos, Panorama Tools' splines), and the
 * filters' names.
 *
 * The kernels are data: a row of wp__kernels per filter, a function of
 * the distance in texels and its radius R (an integer), read with 2R taps
 * per axis whose weights are normalised to sum to 1 (so constants stay
 * constant where a truncated kernel's weights do not quite sum to 1).
 * Lanczos a is sinc(x)·sinc(x/a) on |x| < a; spline16/36/64 are Helmut
 * Dersch's piecewise cubics of Panorama Tools (nona's spline16, spline36,
 * spline64), interpolating, exact on linear ramps. EWA (ewa.c) uses the
 * same table for its reconstruction.
 *
 * Reads are clamped to the padded area, which the source filled with the
 * sphere's neighbouring pixels, so clamping only ever matters for
 * positions a border cannot reach (it keeps a wild position safe).
 */
#include "sampling/sampling.h"

#include <math.h>
#include <string.h>

static const char *const names[WP_FILTER_COUNT] = {
    "nearest", "bilinear", "bicubic", "supersample", "ewa",
    "lanczos", "lanczos3", "spline16", "spline36", "spline64",
};

const char *wp_filter_name(wp_filter f)
{
    return (unsigned)f < WP_FILTER_COUNT ? names[f] : "unknown";
}

int wp_filter_parse(const char *name)
{
    for (int i = 0; i < WP_FILTER_COUNT; i++)
        if (strcmp(name, names[i]) == 0)
            return i;
    return -1;
}

static inline int clampi(int v, int lo, int hi)
{
    return v < lo ? lo : (v > hi ? hi : v);
}

static inline const float *at(const wp_plane *p, int x, int y)
{
    return p->origin + (ptrdiff_t)y * (ptrdiff_t)p->stride +
           (ptrdiff_t)x * p->channels;
}

/* floor() of a position, safe for NaN and huge values. */
static inline int ifloor(double v, int lo, int hi)
{
    if (!(v >= lo))
        return lo;
    if (v > hi)
        return hi;
    int i = (int)v; /* truncation; v ≥ lo, so only negatives need a step */
    return i - (v < i);
}

void wp__filter_nearest(const wp_plane *p, double x, double y, float *out)
{
    int b = p->border;
    int ix = ifloor(x, -b, p->width + b - 1);
    int iy = ifloor(y, -b, p->height + b - 1);
    memcpy(out, at(p, ix, iy), sizeof(float) * (size_t)p->channels);
}

static inline float clamp01(double t)
{
    return t > 0.0 ? (t < 1.0 ? (float)t : 1.0f) : 0.0f;
}

/* The blend with a channel count the compiler knows, for the common ones:
 * the loop then unrolls into straight-line code. */
static inline void blend(const float *r0, const float *r1, int ch, float tx,
                         float ty, float *out)
{
    float w00 = (1 - tx) * (1 - ty), w10 = tx * (1 - ty);
    float w01 = (1 - tx) * ty, w11 = tx * ty;
    for (int c = 0; c < ch; c++)
        out[c] = w00 * r0[c] + w10 * r0[c + ch] + w01 * r1[c] + w11 * r1[c + ch];
}

static inline void bilinear(const wp_plane *p, int ch, double x, double y,
                            float *out)
{
    int b = p->border;
    double fx = x - 0.5, fy = y - 0.5;
    int ix = ifloor(fx, -b, p->width + b - 2);
    int iy = ifloor(fy, -b, p->height + b - 2);
    float tx = clamp01(fx - ix), ty = clamp01(fy - iy);
    const float *r0 = at(p, ix, iy), *r1 = r0 + p->stride;
    blend(r0, r1, ch, tx, ty, out);
}

void wp__filter_bilinear(const wp_plane *p, double x, double y, float *out)
{
    switch (p->channels) {
    case 3:
        bilinear(p, 3, x, y, out);
        break;
    case 4:
        bilinear(p, 4, x, y, out);
        break;
    default:
        bilinear(p, p->channels, x, y, out);
        break;
    }
}

/* The row loop, with the channel count as a constant the compiler sees:
 * first, in a loop that vectorises, every sample's top-left texel and
 * fractions (clamped as ifloor does: a NaN lands on the border's corner),
 * then the reads. The planes of a source share size and border. */
#define ROW_BATCH 256

static inline void bilinear_row(const wp_plane planes[], int ch, int n,
                                const int *pl, const double *x, const double *y,
                                const unsigned char *valid, float *out,
                                ptrdiff_t step)
{
    int b = planes[0].border;
    double lox = -b, loy = -b;
    int hix = planes[0].width + b - 2, hiy = planes[0].height + b - 2;
    double topx = hix + 1.0, topy = hiy + 1.0;
    int ix[ROW_BATCH], iy[ROW_BATCH];
    float tx[ROW_BATCH], ty[ROW_BATCH];
    for (int i0 = 0; i0 < n; i0 += ROW_BATCH) {
        int m = n - i0 < ROW_BATCH ? n - i0 : ROW_BATCH;
        for (int i = 0; i < m; i++) {
            double fx = x[i0 + i] - 0.5, fy = y[i0 + i] - 0.5;
            fx = fx > lox ? fx : lox; /* false for NaN */
            fy = fy > loy ? fy : loy;
            fx = fx < topx ? fx : topx;
            fy = fy < topy ? fy : topy;
            int jx = (int)(fx + b) - b, jy = (int)(fy + b) - b; /* ⌊⌋: fx + b ≥ 0 */
            jx = jx < hix ? jx : hix;
            jy = jy < hiy ? jy : hiy;
            ix[i] = jx;
            iy[i] = jy;
            tx[i] = (float)(fx - jx);
            ty[i] = (float)(fy - jy);
        }
        for (int i = 0; i < m; i++, out += step) {
            if (!valid[i0 + i]) {
                memset(out, 0, sizeof(float) * (size_t)ch);
                continue;
            }
            const wp_plane *p = &planes[pl[i0 + i]];
            const float *r0 = at(p, ix[i], iy[i]), *r1 = r0 + p->stride;
            blend(r0, r1, ch, tx[i], ty[i], out);
        }
    }
}

void wp__filter_row(const wp_plane planes[], wp_filter f, int n, const int *pl,
                    const double *x, const double *y, const unsigned char *valid,
                    float *out, ptrdiff_t step)
{
    int ch = planes[0].channels;
    if (f == WP_FILTER_BILINEAR || f == WP_FILTER_SUPERSAMPLE) {
        if (ch == 3)
            bilinear_row(planes, 3, n, pl, x, y, valid, out, step);
        else if (ch == 4)
            bilinear_row(planes, 4, n, pl, x, y, valid, out, step);
        else
            bilinear_row(planes, ch, n, pl, x, y, valid, out, step);
        return;
    }
    const wp__kernel *k = wp__kernel_of(f);
    for (int i = 0; i < n; i++, out += step) {
        if (!valid[i])
            memset(out, 0, sizeof(float) * (size_t)ch);
        else if (k)
            wp__filter_kernel(&planes[pl[i]], k, x[i], y[i], out);
        else if (f == WP_FILTER_NEAREST)
            wp__filter_nearest(&planes[pl[i]], x[i], y[i], out);
        else
            wp__filter_bicubic(&planes[pl[i]], x[i], y[i], out);
    }
}

static void catmull_rom(double t, float w[4])
{
    double t2 = t * t, t3 = t2 * t;
    w[0] = (float)(0.5 * (-t3 + 2 * t2 - t));
    w[1] = (float)(0.5 * (3 * t3 - 5 * t2 + 2));
    w[2] = (float)(0.5 * (-3 * t3 + 4 * t2 + t));
    w[3] = (float)(0.5 * (t3 - t2));
}

void wp__filter_bicubic(const wp_plane *p, double x, double y, float *out)
{
    int b = p->border, ch = p->channels;
    double fx = x - 0.5, fy = y - 0.5;
    int ix = ifloor(fx, -b + 1, p->width + b - 3);
    int iy = ifloor(fy, -b + 1, p->height + b - 3);
    float wx[4], wy[4];
    catmull_rom(fmin(fmax(fx - ix, 0.0), 1.0), wx);
    catmull_rom(fmin(fmax(fy - iy, 0.0), 1.0), wy);
    for (int c = 0; c < ch; c++)
        out[c] = 0;
    for (int j = 0; j < 4; j++) {
        const float *row = at(p, ix - 1, iy - 1 + j);
        for (int i = 0; i < 4; i++) {
            float w = wx[i] * wy[j];
            for (int c = 0; c < ch; c++)
                out[c] += w * row[i * ch + c];
        }
    }
}

static double sinc(double x)
{
    if (fabs(x) < 1e-9)
        return 1;
    double px = M_PI * x;
    return sin(px) / px;
}

static double lanczos2(double x)
{
    return fabs(x) < 2 ? sinc(x) * sinc(x / 2) : 0;
}

static double lanczos3(double x)
{
    return fabs(x) < 3 ? sinc(x) * sinc(x / 3) : 0;
}

/* Dersch's splines: a cubic c0 + c1·t + c2·t² + c3·t³ in t = |x| − k on
 * each unit interval [k, k + 1) of |x|. */
static const double spline16_poly[][4] = {
    {1, -1.0 / 5, -9.0 / 5, 1}, {0, -7.0 / 15, 4.0 / 5, -1.0 / 3}};
static const double spline36_poly[][4] = {
    {1, -3.0 / 209, -453.0 / 209, 13.0 / 11},
    {0, -156.0 / 209, 270.0 / 209, -6.0 / 11},
    {0, 26.0 / 209, -45.0 / 209, 1.0 / 11}};
static const double spline64_poly[][4] = {
    {1, -3.0 / 2911, -6387.0 / 2911, 49.0 / 41},
    {0, -2328.0 / 2911, 4032.0 / 2911, -24.0 / 41},
    {0, 582.0 / 2911, -1008.0 / 2911, 6.0 / 41},
    {0, -97.0 / 2911, 168.0 / 2911, -1.0 / 41}};

static inline double piecewise(const double (*c)[4], int radius, double x)
{
    x = fabs(x);
    int k = (int)x;
    if (k >= radius)
        return 0;
    double t = x - k;
    return ((c[k][3] * t + c[k][2]) * t + c[k][1]) * t + c[k][0];
}

static double spline16(double x) { return piecewise(spline16_poly, 2, x); }
static double spline36(double x) { return piecewise(spline36_poly, 3, x); }
static double spline64(double x) { return piecewise(spline64_poly, 4, x); }

static const wp__kernel kernels[] = {
    {WP_FILTER_LANCZOS, 2, lanczos2, NULL},
    {WP_FILTER_LANCZOS3, 3, lanczos3, NULL},
    {WP_FILTER_SPLINE16, 2, spline16, spline16_poly},
    {WP_FILTER_SPLINE36, 3, spline36, spline36_poly},
    {WP_FILTER_SPLINE64, 4, spline64, spline64_poly},
};

const wp__kernel *wp__kernel_of(wp_filter f)
{
    for (size_t i = 0; i < sizeof kernels / sizeof kernels[0]; i++)
        if (kernels[i].filter == f)
            return &kernels[i];
    return NULL;
}

/* The 2R normalised weights of one axis for position f (texel centres at
 * integers): w[i] for texel ⌊f⌋ − R + 1 + i. */
static void kernel_weights(const wp__kernel *k, double t, double *w)
{
    int n = 2 * k->radius;
    double sum = 0;
    for (int i = 0; i < n; i++)
        sum += w[i] = k->fn(t + k->radius - 1 - i);
    for (int i = 0; i < n; i++)
        w[i] /= sum;
}

void wp__filter_kernel(const wp_plane *p, const wp__kernel *k, double x, double y,
                       float *out)
{
    int b = p->border, ch = p->channels, R = k->radius, n = 2 * R;
    double fx = x - 0.5, fy = y - 0.5;
    int ix = ifloor(fx, -b + R - 1, p->width + b - R - 1);
    int iy = ifloor(fy, -b + R - 1, p->height + b - R - 1);
    double wx[2 * WP__KERNEL_MAX_RADIUS], wy[2 * WP__KERNEL_MAX_RADIUS];
    kernel_weights(k, fmin(fmax(fx - ix, 0.0), 1.0), wx);
    kernel_weights(k, fmin(fmax(fy - iy, 0.0), 1.0), wy);
    double acc[WP_MAX_CHANNELS], r[WP_MAX_CHANNELS];
    for (int c = 0; c < ch; c++)
        acc[c] = 0;
    for (int j = 0; j < n; j++) {
        const float *row = at(p, ix - R + 1, iy - R + 1 + j);
        for (int c = 0; c < ch; c++)
            r[c] = 0;
        for (int i = 0; i < n; i++)
            for (int c = 0; c < ch; c++)
                r[c] += wx[i] * row[i * ch + c];
        for (int c = 0; c < ch; c++)
            acc[c] += wy[j] * r[c];
    }
    for (int c = 0; c < ch; c++)
        out[c] = (float)acc[c];
}
