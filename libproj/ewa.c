/* ewa.c — the elliptical weighted average filter (Greene & Heckbert 1986;
 * Heckbert, "Fundamentals of Texture Mapping and Image Warping", 1989),
 * run in a mip pyramid: the paper's "hybrid" filter. Semantics are in
 * wp_resample.h.
 *
 * What it computes. An output pixel's true value is the mean of the
 * scene over the pixel, a box in output coordinates q ∈ [−½, ½]², which
 * the Jacobian J carries onto the input as the parallelogram J·[−½, ½]²
 * (in texels). A texel holds the mean of the scene over its own box, so
 * the exact weight of a texel is the area its box shares with the
 * parallelogram (area sampling). In q the texel's box is the small
 * parallelogram M·[−½, ½]², M = J⁻¹; its extent along q.x has the
 * variance (M₀₀² + M₀₁²)/12 of a segment of width 2w_x = √(M₀₀² + M₀₁²),
 * and the overlap is taken as the product over the two axes of the
 * pixel's box convolved with such a segment: the trapezoid
 *     f(q) = clamp((½ + w − |q|) / 2w, 0, 1)
 * per axis. That is the exact overlap when J is axis-aligned (a texel
 * wholly inside the pixel weighs 1, one cut by an edge its share) and the
 * right variance otherwise; the weights' sum is the parallelogram's area,
 * and normalising by it makes the filter preserve constants exactly.
 * Unlike a Gaussian this matches the truth's box, so it needs no
 * reconstruction floor in minification: the sharp edge is the point.
 *
 * Clamps. J's singular values are made at least 1/16 of the major one
 * (the eccentricity clamp) and at least one texel (J' = U·max(Σ, 1)·Vᵀ):
 * in magnification the footprint is a texel, where the trapezoids are
 * the unit tent, and the filter is bilinear interpolation; it changes
 * continuously into the minifying box.
 *
 * Levels. The minor singular value b (texels per output pixel across the
 * footprint, after the eccentricity clamp) picks lod = log2(b / 2): level
 * ⌊lod⌋ sees 2 … 4 texels across the pixel. Because the weights model the
 * pixel's box, not a Gaussian of a level-dependent width, a level changes
 * only how sharp the footprint's edges are (a ramp of one texel of that
 * level), so one level suffices; only in the last quarter of each octave
 * (WP__EWA_BLEND) is the next level blended in (Williams) to make the
 * result continuous in lod. Level 0 is the source's own plane, border
 * WP__BORDER: a footprint there that would read beyond it (an elongated
 * one near a plane's edge) is taken from level 1 instead.
 *
 * Reach. At a level chosen by lod, b < 4 texels, so with the clamp the
 * major axis is below 64 and w ≤ 1/(2b) ≤ ¼; the parallelogram's corners
 * then lie within 64·√2·(½ + ¼) ≈ 68 texels of its centre (16·√2·(b₀ + 1)
 * for b₀ = WP__EWA_MINOR), inside WP__EWA_BORDER. Only at the coarsest
 * level, where lod runs out of levels, can a footprint be larger; it is
 * then cut at the border, which at that level (a few texels for the whole
 * sphere) changes nothing visible.
 *
 * Per level: the support |q.x| < ½ + w_x, |q.y| < ½ + w_y is walked row by
 * row over its exact extent in each row (two intervals in u intersected),
 * q stepped linearly along the row, weights and sums in float within a
 * row and in double across rows.
 */
#include "filter.h"

#include <math.h>
#include <string.h>

static inline const float *px(const wp_plane *p, int x, int y)
{
    return p->origin + (ptrdiff_t)y * (ptrdiff_t)p->stride +
           (ptrdiff_t)x * p->channels;
}

/* J = s1·u·vᵀ + s2·u⊥·v⊥ᵀ with unit u, v (u⊥ = (−u_y, u_x)), s1 ≥ |s2|
 * and s2 signed (negative for a mirroring J). False for a non-finite or
 * zero J. */
static bool svd2(const double J[2][2], double *s1, double *s2, double u[2],
                 double v[2])
{
    double a = J[0][0], b = J[0][1], c = J[1][0], d = J[1][1];
    double p = a * a + c * c, r = a * b + c * d, s = b * b + d * d; /* JᵀJ */
    if (!isfinite(p) || !isfinite(r) || !isfinite(s) || !isfinite(p + s))
        return false;
    double h = 0.5 * (p - s), e = sqrt(h * h + r * r);
    if (!isfinite(e))
        return false;
    double l1 = 0.5 * (p + s) + e;
    /* Unit eigenvector of l1: the better conditioned of the two rows. */
    double vx = 1, vy = 0;
    if (e > 0) {
        double p0 = r, p1 = l1 - p, q0 = l1 - s, q1 = r;
        if (p0 * p0 + p1 * p1 >= q0 * q0 + q1 * q1)
            vx = p0, vy = p1;
        else
            vx = q0, vy = q1;
        double n = sqrt(vx * vx + vy * vy);
        vx /= n, vy /= n;
    }
    double ux = a * vx + b * vy, uy = c * vx + d * vy;
    double n = sqrt(ux * ux + uy * uy);
    if (!(n > 0) || !isfinite(n))
        return false;
    ux /= n, uy /= n;
    if (ux < 0 || (ux == 0 && uy < 0))
        ux = -ux, uy = -uy, vx = -vx, vy = -vy;
    *s1 = n;
    *s2 = -uy * (b * vx - a * vy) + ux * (d * vx - c * vy);
    u[0] = ux, u[1] = uy, v[0] = vx, v[1] = vy;
    return true;
}

bool wp__ewa_setup_of(const wp_source *src, const double J[2][2],
                      wp__ewa_setup *s)
{
    double s1, s2, u[2], v[2];
    if (!J || !svd2(J, &s1, &s2, u, v))
        return false;
    double b = s1 * (1 / WP__EWA_MAX_ECC);
    b = fabs(s2) > b ? fabs(s2) : b;
    s->major = s1;
    s->minor = b;
    s->minor_signed = s2;
    s->ux = u[0], s->uy = u[1], s->vx = v[0], s->vy = v[1];
    int levels = src->pyramid ? src->pyramid->levels : 1;
    /* Level L = ⌊log2(b / b₀)⌋, and the next one blended in over the
     * last WP__EWA_BLEND of the octave, linearly in b (continuous, and no
     * logarithm per pixel). */
    int L = 0;
    double lo = WP__EWA_MINOR; /* b₀·2^L */
    while (L < levels - 1 && b >= 2 * lo)
        L++, lo *= 2;
    s->level[0] = s->level[1] = L;
    s->blend = 0;
    const double start = 1.6817928305074290; /* 2^(1 − WP__EWA_BLEND) */
    double r = b / lo;
    if (L < levels - 1 && r > start) {
        s->level[1] = L + 1;
        s->blend = (float)((r - start) * (1 / (2 - start)));
    }
    return true;
}

void wp__ewa_box_of(const wp__ewa_setup *s, double sc, wp__ewa_box *b)
{
    double t1 = s->major * sc, t2 = s->minor * sc;
    t1 = t1 > 1 ? t1 : 1;
    t2 = t2 > 1 ? t2 : 1;
    t2 = s->minor_signed < 0 ? -t2 : t2;
    double ux = s->ux, uy = s->uy, vx = s->vx, vy = s->vy;
    b->J[0][0] = t1 * ux * vx + t2 * uy * vy;
    b->J[0][1] = t1 * ux * vy - t2 * uy * vx;
    b->J[1][0] = t1 * uy * vx - t2 * ux * vy;
    b->J[1][1] = t1 * uy * vy + t2 * ux * vx;
    double i1 = 1 / t1, i2 = 1 / t2;
    b->M[0][0] = vx * ux * i1 + vy * uy * i2;
    b->M[0][1] = vx * uy * i1 - vy * ux * i2;
    b->M[1][0] = vy * ux * i1 - vx * uy * i2;
    b->M[1][1] = vy * uy * i1 + vx * ux * i2;
    double wx = 0.5 * sqrt(b->M[0][0] * b->M[0][0] + b->M[0][1] * b->M[0][1]);
    double wy = 0.5 * sqrt(b->M[1][0] * b->M[1][0] + b->M[1][1] * b->M[1][1]);
    b->hx = 0.5 + wx, b->kx = 0.5 / wx;
    b->hy = 0.5 + wy, b->ky = 0.5 / wy;
}

/* The footprint's half-extents in texels. */
static inline void reach(const wp__ewa_box *b, double *rx, double *ry)
{
    *rx = fabs(b->J[0][0]) * b->hx + fabs(b->J[0][1]) * b->hy;
    *ry = fabs(b->J[1][0]) * b->hx + fabs(b->J[1][1]) * b->hy;
}

/* One texel row: acc += Σ w·texel over n texels from row, q stepping by
 * (dx, dy) a texel. ch is a constant where this is inlined for the
 * common channel counts. */
static inline void row_sum(const float *restrict row, int n, int ch, float qx,
                           float qy, float dx, float dy, float hx, float hy,
                           float kx, float ky, double *restrict acc, double *wsum)
{
    float a[WP_MAX_CHANNELS], ws = 0;
    for (int c = 0; c < ch; c++)
        a[c] = 0;
    for (int i = 0; i < n; i++, row += ch, qx += dx, qy += dy) {
        float ex = (hx - fabsf(qx)) * kx, ey = (hy - fabsf(qy)) * ky;
        ex = ex < 1 ? ex : 1;
        ey = ey < 1 ? ey : 1;
        ex = ex > 0 ? ex : 0;
        ey = ey > 0 ? ey : 0;
        float w = ex * ey;
        ws += w;
        for (int c = 0; c < ch; c++)
            a[c] += w * row[c];
    }
    for (int c = 0; c < ch; c++)
        acc[c] += a[c];
    *wsum += ws;
}

/* floor and ceil for values well inside the int range. */
static inline int ifloor(double v)
{
    int i = (int)v;
    return i - (v < i);
}
static inline int iceil(double v)
{
    int i = (int)v;
    return i + (v > i);
}

/* The u with |m·u + c·v| < h, as l0 + l1·v < u < r0 + r1·v (for m = 0,
 * a strip parallel to the rows, ±big: the reach lets through only rows
 * it crosses, or their weights are 0). */
static inline void bounds(double m, double c, double h, double big, double l[2],
                          double r[2])
{
    if (m == 0) {
        l[0] = -big, l[1] = 0, r[0] = big, r[1] = 0;
        return;
    }
    double im = 1 / m, a0 = -h * im, b0 = h * im;
    l[0] = a0 < b0 ? a0 : b0, r[0] = a0 < b0 ? b0 : a0;
    l[1] = r[1] = -c * im;
}

void wp__ewa_level(const wp_plane *p, double x, double y, const wp__ewa_box *b,
                   float *out)
{
    int ch = p->channels, bd = p->border;
    /* Positions beyond the padded area are clamped to it (a border holds
     * every footprint of a position inside the plane; this keeps a wild
     * one safe). */
    x = x < -bd ? -bd : (x > p->width + bd ? p->width + bd : x);
    y = y < -bd ? -bd : (y > p->height + bd ? p->height + bd : y);
    double rx, ry;
    reach(b, &rx, &ry);
    int j0 = iceil(y - 0.5 - ry), j1 = ifloor(y - 0.5 + ry);
    j0 = j0 < -bd ? -bd : j0;
    j1 = j1 > p->height + bd - 1 ? p->height + bd - 1 : j1;
    int ilo = -bd, ihi = p->width + bd - 1;
    double acc[WP_MAX_CHANNELS];
    for (int c = 0; c < ch; c++)
        acc[c] = 0;
    double wsum = 0;
    const double(*M)[2] = (const double(*)[2])b->M;
    /* Each row's extent: the strips |q.x| < hx and |q.y| < hy intersected. */
    double xl[2], xr[2], yl[2], yr[2];
    bounds(M[0][0], M[0][1], b->hx, rx + 1, xl, xr);
    bounds(M[1][0], M[1][1], b->hy, rx + 1, yl, yr);
    float dx = (float)M[0][0], dy = (float)M[1][0];
    float hx = (float)b->hx, hy = (float)b->hy, kx = (float)b->kx, ky = (float)b->ky;
    double x0 = x - 0.5;
    for (int j = j0; j <= j1; j++) {
        double v = j + 0.5 - y;
        double lo = xl[0] + xl[1] * v, l2 = yl[0] + yl[1] * v;
        double hi = xr[0] + xr[1] * v, h2 = yr[0] + yr[1] * v;
        lo = lo > l2 ? lo : l2;
        hi = hi < h2 ? hi : h2;
        int i0 = iceil(x0 + lo), i1 = ifloor(x0 + hi);
        i0 = i0 < ilo ? ilo : i0;
        i1 = i1 > ihi ? ihi : i1;
        if (i0 > i1)
            continue;
        double u = i0 + 0.5 - x;
        float qx = (float)(M[0][0] * u + M[0][1] * v);
        float qy = (float)(M[1][0] * u + M[1][1] * v);
        const float *row = px(p, i0, j);
        int n = i1 - i0 + 1;
        switch (ch) {
        case 1:
            row_sum(row, n, 1, qx, qy, dx, dy, hx, hy, kx, ky, acc, &wsum);
            break;
        case 3:
            row_sum(row, n, 3, qx, qy, dx, dy, hx, hy, kx, ky, acc, &wsum);
            break;
        case 4:
            row_sum(row, n, 4, qx, qy, dx, dy, hx, hy, kx, ky, acc, &wsum);
            break;
        default:
            row_sum(row, n, ch, qx, qy, dx, dy, hx, hy, kx, ky, acc, &wsum);
            break;
        }
    }
    if (!(wsum > 0)) {
        wp__filter_bilinear(p, x, y, out);
        return;
    }
    double inv = 1.0 / wsum;
    for (int c = 0; c < ch; c++)
        out[c] = (float)(acc[c] * inv);
}

/* Whether the footprint at (x, y) stays inside plane p's padded area. */
static bool fits(const wp_plane *p, double x, double y, const wp__ewa_box *b)
{
    double rx, ry;
    reach(b, &rx, &ry);
    double bd = p->border;
    return x - rx >= -bd && x + rx <= p->width + bd && y - ry >= -bd &&
           y + ry <= p->height + bd;
}

/* The mean of a level's two scales. */
static inline double scale(const wp__pyramid *pyr, int L)
{
    return 0.5 * (pyr->sx[L] + pyr->sy[L]);
}

void wp__filter_ewa(const wp_source *src, int plane, double x, double y,
                    const double J[2][2], float *out)
{
    const wp__pyramid *pyr = src->pyramid;
    wp__ewa_setup s;
    if (!pyr || !isfinite(x) || !isfinite(y) || !wp__ewa_setup_of(src, J, &s)) {
        wp__filter_bilinear(&src->plane[plane], x, y, out);
        return;
    }
    wp__ewa_box b[2];
    wp__ewa_box_of(&s, scale(pyr, s.level[0]), &b[0]);
    if (s.level[0] == 0 && pyr->levels > 1 && !fits(&src->plane[plane], x, y, &b[0])) {
        s.level[0] = s.level[1] = 1;
        s.blend = 0;
        wp__ewa_box_of(&s, scale(pyr, 1), &b[0]);
    }
    int nl = s.blend > 0 ? 2 : 1;
    if (nl == 2)
        wp__ewa_box_of(&s, scale(pyr, s.level[1]), &b[1]);
    float tmp[WP_MAX_CHANNELS];
    for (int k = 0; k < nl; k++) {
        int L = s.level[k];
        const wp_plane *p = L == 0 ? &src->plane[plane] : &pyr->level[L][plane];
        wp__ewa_level(p, x * pyr->sx[L], y * pyr->sy[L], &b[k], k == 0 ? out : tmp);
    }
    if (nl == 2) {
        int ch = src->channels;
        float t = s.blend;
        for (int c = 0; c < ch; c++)
            out[c] = (1 - t) * out[c] + t * tmp[c];
    }
}

bool wp_source_sample_footprint(const wp_source *src, wp_filter filter,
                                const double dir[3], const double du[3],
                                const double dv[3], float *out)
{
    if (src->fn) {
        src->fn(src->fn_user, dir, out);
        return true;
    }
    int pl;
    double x, y, Jf[2][3];
    if (!wp_proj_from_dir(&src->proj, dir, &pl, &x, &y, Jf)) {
        memset(out, 0, sizeof(float) * (size_t)src->channels);
        return false;
    }
    /* du, dv are derivatives of the unit direction; Jf is for dir as
     * given, and scales as 1/|dir|. */
    double n = sqrt(dir[0] * dir[0] + dir[1] * dir[1] + dir[2] * dir[2]);
    double J[2][2];
    for (int i = 0; i < 2; i++) {
        J[i][0] = n * (Jf[i][0] * du[0] + Jf[i][1] * du[1] + Jf[i][2] * du[2]);
        J[i][1] = n * (Jf[i][0] * dv[0] + Jf[i][1] * dv[1] + Jf[i][2] * dv[2]);
    }
    wp_source_sample(src, filter, pl, x, y, (const double(*)[2])J, out);
    return true;
}

bool wp_source_sample_cone(const wp_source *src, wp_filter filter,
                           const double dir[3], double half_angle, float *out)
{
    double n = sqrt(dir[0] * dir[0] + dir[1] * dir[1] + dir[2] * dir[2]);
    double d[3] = {dir[0] / n, dir[1] / n, dir[2] / n};
    /* A unit tangent: d × the axis least aligned with d. */
    double ax[3] = {0, 0, 0};
    double a0 = fabs(d[0]), a1 = fabs(d[1]), a2 = fabs(d[2]);
    ax[a0 <= a1 && a0 <= a2 ? 0 : (a1 <= a2 ? 1 : 2)] = 1;
    double t1[3] = {d[1] * ax[2] - d[2] * ax[1], d[2] * ax[0] - d[0] * ax[2],
                    d[0] * ax[1] - d[1] * ax[0]};
    double l = sqrt(t1[0] * t1[0] + t1[1] * t1[1] + t1[2] * t1[2]);
    /* A footprint of pixel derivatives du, dv gets the covariance of the
     * pixel's box, |du|²/12; σ = tan(θ)/2 asks for |du| = √3·tan θ. */
    double r = sqrt(3.0) * tan(fmin(fmax(half_angle, 0.0), 85.0 * M_PI / 180.0));
    for (int i = 0; i < 3; i++)
        t1[i] /= l;
    double t2[3] = {d[1] * t1[2] - d[2] * t1[1], d[2] * t1[0] - d[0] * t1[2],
                    d[0] * t1[1] - d[1] * t1[0]};
    double du[3], dv[3];
    for (int i = 0; i < 3; i++) {
        du[i] = r * t1[i];
        dv[i] = r * t2[i];
    }
    return wp_source_sample_footprint(src, filter, d, du, dv, out);
}
