/* filter.c — nearest, bilinear and bicubic (Catmull-Rom) reconstruction,
 * and the filters' names.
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
    for (int i = 0; i < n; i++, out += step) {
        if (!valid[i])
            memset(out, 0, sizeof(float) * (size_t)ch);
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
