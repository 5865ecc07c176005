/* sharp.c — EWA's reconstruction where a footprint is small: at, below
 * and a little above one texel per output pixel, where the box-share
 * weights (ewa.c) reduce to the tent and blur what the input holds.
 *
 * What it computes. Let J = σ₁·u·vᵀ + σ₂·u⊥·v⊥ᵀ be the footprint's SVD
 * (ewa.c), σ in texels. A texel at offset t from the centre, with
 * coordinates q₁ = t·u, q₂ = t·u⊥ along the footprint's axes (in texels),
 * weighs K₁(q₁)·K₂(q₂), where along an axis of σ
 *     K(q) = (box of width w ∗ k)(q),   w = √(max(σ² − 1, 0)),
 * k a high-order interpolating kernel: Panorama Tools' spline16, the
 * piecewise cubic of filter.c (spline36 is 0.54 dB better at 1:1 on the
 * accuracy benchmark, latlong 4096 → cube 1024, 36.51 against 35.97 dB
 * tone-mapped and solid-angle weighted, and 0.25 dB from cube 1024 →
 * latlong 2048, at twice the cost: 6 × 6 texels for 4 × 4, where the
 * default already costs 2× bilinear in instructions;
 * tests/bench/results-accuracy.md). It is the
 * output pixel's box carried onto the input (σ wide) with the texel's
 * own width taken out (the input texel is a box average already, and
 * box(1) ∗ box(w) has the variance of box(σ)), then reconstructed with k:
 * at σ ≤ 1 (w = 0, magnification and 1:1) it is k itself along the
 * footprint's axes, so at 1:1 on aligned grids the filter interpolates
 * exactly, and as σ grows it tends to the pixel's box with edges as
 * sharp as k's, the box-share filter's shape. K is exact: k's integral is
 * a piecewise quartic, so box(w) ∗ k is a difference of it. The footprint
 * is an ellipse's axes rather than the image's (a cylindrical filter in
 * the sense of Heckbert's EWA: any orientation, any eccentricity), with
 * the weights normalised by their sum so that constants stay constant;
 * linear ramps too where the axes are the image's (k reproduces them),
 * and turned off them within a few hundredths of a texel's step
 * (test_ewa's kernels()).
 *
 * Ringing. k's negative lobes ring beside a step, and around an HDR sun
 * a ring goes far below the sky, even below zero. The result is clamped
 * per channel into the range of the central texels: those within one
 * texel of the box along both axes (|qᵢ| ≤ wᵢ/2 + 1), which at 1:1 are
 * the 2 × 2 (or 3 × 3) texels bilinear interpolation would blend. It
 * cannot then go outside its neighbours' values, so it is never negative
 * on a non-negative input. A clamp adds flux, though, where it cuts a
 * ring below the sky (+2 % of a sun's at 1:1 on the accuracy benchmark,
 * +3.6 % for a sun of 1.7 texels on a black sky), so near highlights the
 * kernel changes: where the support's brightest texel (by its channels'
 * mean) is over HDR_LO = 32 times its darkest, the result is blended
 * into, and from HDR_HI = 64 times on replaced by, the same footprint
 * weighted by the output pixel's whole box (σ wide, not w) convolved
 * with the tent: positive weights, so no ring and nothing to clamp, and
 * area sampling of a reconstruction whose integral is the input's, so
 * the flux is kept (the pixels' boxes tile the sphere): a sun at 1:1
 * keeps it within 0.002 % on a black sky (test_ewa's sun_flux), and the
 * detail scene's suns within 0.2 % of the input's (accuracy.sh). The
 * threshold is a ratio, not a level, because an image's scale is its
 * own (the benchmark's inputs hold the scene divided by 128): the
 * scene's checks are 2.2:1 and its lines 15:1 at most, so only the suns
 * and their rims take the tent. The tent blurs the sun's edge a little
 * (the tone-mapped PSNR at 1:1 moves by 0.02 dB, the linear one, which
 * the suns' edges dominate, by 2 dB).
 *
 * Cost. Where the footprint's covariance in the image's axes is nearly
 * diagonal (its off-diagonal term under ¼ texel², the walk blended in up
 * to ½) the weights are taken separable along the image's axes, with
 * the diagonal's widths: exact for an aligned or a round footprint
 * (at σ ≤ 1 any axes are the ellipse's, the box having no width), about
 * a third of the walk's cost, and at 1:1 no worse (35.19 dB against the
 * walk's 35.02 on latlong 4096 → cube 1024). Otherwise the support,
 * w/2 + R along each axis (R = k's radius), is walked row by row over
 * the two strips' intersection; a texel costs two piecewise-cubic or
 * four piecewise-quartic evaluations. ewa.c uses it only while σ₂ < 3
 * and σ₁ < 32 (blended into the box-share result over the last texel of
 * each range, so that the result is continuous), always at level 0.
 * Reads are clamped to the plane's border; a footprint that reaches
 * beyond it (only at a plane's edge, and only its outer lobes for σ ≤ 2)
 * loses those texels and is normalised by the weights it read.
 */
#include "sampling/sampling.h"

#include <math.h>
#include <string.h>

/* One axis: σ's box width w, and k's piecewise pieces. */
typedef struct axis {
    double w, hw, iw; /* w, w / 2, 1 / w */
    bool point;       /* w so small that K = k (to 1e-7) */
    double reach;     /* w / 2 + R: the support's half-width */
} axis;

/* The contrast at which highlights start to take the tent, and where
 * they take it alone (see wp__ewa_sharp). */
#define HDR_LO 32.0
#define HDR_HI 64.0

static const wp__kernel *kernel(void)
{
    return wp__kernel_of(WP_FILTER_SPLINE16);
}

/* ∫₀^x k for 0 ≤ x: the whole pieces' integrals (cum[j] = ∫₀^j k), then
 * the part of the last, c0·t + c1·t²/2 + c2·t³/3 + c3·t⁴/4. */
typedef struct prim {
    const double (*c)[4];
    double cum[WP__KERNEL_MAX_RADIUS + 1];
    int radius;
} prim;

static void prim_of(const wp__kernel *k, prim *P)
{
    P->c = k->poly, P->radius = k->radius, P->cum[0] = 0;
    for (int j = 0; j < k->radius; j++) {
        const double *c = k->poly[j];
        P->cum[j + 1] = P->cum[j] + c[0] + c[1] / 2 + c[2] / 3 + c[3] / 4;
    }
}

static inline double odd_integral(const prim *P, double x)
{
    double a = fabs(x);
    int j = (int)a;
    if (j >= P->radius)
        return x < 0 ? -P->cum[P->radius] : P->cum[P->radius];
    const double *c = P->c[j];
    double t = a - j;
    double v = P->cum[j] + t * (c[0] + t * (c[1] / 2 + t * (c[2] / 3 + t * c[3] / 4)));
    return x < 0 ? -v : v;
}

static inline double weight(const prim *P, const axis *a, double q)
{
    if (a->point) {
        double x = fabs(q);
        int j = (int)x;
        if (j >= P->radius)
            return 0;
        const double *c = P->c[j];
        double t = x - j;
        return ((c[3] * t + c[2]) * t + c[1]) * t + c[0];
    }
    return (odd_integral(P, q + a->hw) - odd_integral(P, q - a->hw)) * a->iw;
}

static void axis_of(int radius, double sigma, axis *a)
{
    double w2 = sigma * sigma - 1;
    a->w = w2 > 0 ? sqrt(w2) : 0;
    /* box(w) ∗ k = k + w²·k''/24 + …; k'' < 10 for these kernels */
    a->point = a->w < 1e-4;
    a->hw = 0.5 * a->w;
    a->iw = a->point ? 0 : 1 / a->w;
    a->reach = a->hw + radius;
}

float wp__ewa_sharp_share(double major, double minor)
{
    double a = fabs(minor) - (WP__SHARP_MINOR - 1), b = major - (WP__SHARP_MAJOR - 1);
    double t = a > b ? a : b;
    return t <= 0 ? 1.0f : (t >= 1 ? 0.0f : (float)(1 - t));
}

/* The walk over the support, with ch a constant where it is inlined. */
static inline void walk(const wp_plane *p, int ch, const prim *P, const axis *a1,
                        const axis *a2, double x, double y, double ux, double uy,
                        float *out, float range[2])
{
    int bd = p->border;
    double rx = fabs(ux) * a1->reach + fabs(uy) * a2->reach;
    double ry = fabs(uy) * a1->reach + fabs(ux) * a2->reach;
    /* Texel centres i + ½ within the box, clamped to the padded area. */
    int i0 = (int)ceil(x - 0.5 - rx), i1 = (int)floor(x - 0.5 + rx);
    int j0 = (int)ceil(y - 0.5 - ry), j1 = (int)floor(y - 0.5 + ry);
    i0 = i0 < -bd ? -bd : i0, j0 = j0 < -bd ? -bd : j0;
    i1 = i1 > p->width + bd - 1 ? p->width + bd - 1 : i1;
    j1 = j1 > p->height + bd - 1 ? p->height + bd - 1 : j1;
    double sum[WP_MAX_CHANNELS], ws = 0;
    float lo[WP_MAX_CHANNELS], hi[WP_MAX_CHANNELS];
    bool core = false;
    for (int c = 0; c < ch; c++)
        sum[c] = 0, lo[c] = INFINITY, hi[c] = -INFINITY;
    double c1 = a1->hw + 1, c2 = a2->hw + 1;
    for (int j = j0; j <= j1; j++) {
        double dy = j + 0.5 - y;
        /* The row's span: the two strips |q1| < reach1, |q2| < reach2
         * (ux ≥ 0) intersected, as texel columns. */
        double lo_x = -rx - 1, hi_x = rx + 1;
        if (ux > 1e-9) {
            double a = (-a1->reach - uy * dy) / ux, b = (a1->reach - uy * dy) / ux;
            lo_x = fmax(lo_x, a), hi_x = fmin(hi_x, b);
        }
        if (fabs(uy) > 1e-9) {
            double a = (ux * dy - a2->reach) / uy, b = (ux * dy + a2->reach) / uy;
            lo_x = fmax(lo_x, fmin(a, b)), hi_x = fmin(hi_x, fmax(a, b));
        }
        int s0 = (int)ceil(lo_x + x - 0.5), s1 = (int)floor(hi_x + x - 0.5);
        s0 = s0 < i0 ? i0 : s0, s1 = s1 > i1 ? i1 : s1;
        const float *row = p->origin + (ptrdiff_t)j * (ptrdiff_t)p->stride;
        for (int i = s0; i <= s1; i++) {
            double dx = i + 0.5 - x;
            double q1 = ux * dx + uy * dy, q2 = ux * dy - uy * dx;
            if (fabs(q1) >= a1->reach || fabs(q2) >= a2->reach)
                continue;
            double wt = weight(P, a1, q1) * weight(P, a2, q2);
            const float *t = row + (ptrdiff_t)i * ch;
            ws += wt;
            float m = 0;
            for (int c = 0; c < ch; c++)
                sum[c] += wt * t[c], m += t[c];
            range[0] = m < range[0] ? m : range[0];
            range[1] = m > range[1] ? m : range[1];
            if (fabs(q1) <= c1 && fabs(q2) <= c2) {
                core = true;
                for (int c = 0; c < ch; c++) {
                    lo[c] = t[c] < lo[c] ? t[c] : lo[c];
                    hi[c] = t[c] > hi[c] ? t[c] : hi[c];
                }
            }
        }
    }
    if (!(ws > 0) || !core) {
        wp__filter_bilinear(p, x, y, out);
        return;
    }
    for (int c = 0; c < ch; c++) {
        double v = sum[c] / ws;
        out[c] = (float)(v < lo[c] ? lo[c] : (v > hi[c] ? hi[c] : v));
    }
}

/* The footprint along the image's axes, the weights Kx(dx)·Ky(dy) (with
 * ch a constant where it is inlined): per column and per row, then the
 * reads. */
static inline void separable(const wp_plane *p, int ch, const prim *P, const axis *ax,
                             const axis *ay, double x, double y, float *out,
                             float range[2])
{
    enum { MAXN = 64 };
    int bd = p->border;
    int i0 = (int)ceil(x - 0.5 - ax->reach), i1 = (int)floor(x - 0.5 + ax->reach);
    int j0 = (int)ceil(y - 0.5 - ay->reach), j1 = (int)floor(y - 0.5 + ay->reach);
    i0 = i0 < -bd ? -bd : i0, j0 = j0 < -bd ? -bd : j0;
    i1 = i1 > p->width + bd - 1 ? p->width + bd - 1 : i1;
    j1 = j1 > p->height + bd - 1 ? p->height + bd - 1 : j1;
    i1 = i1 > i0 + MAXN - 1 ? i0 + MAXN - 1 : i1;
    j1 = j1 > j0 + MAXN - 1 ? j0 + MAXN - 1 : j1;
    double wx[MAXN], wy[MAXN], sx = 0, sy = 0;
    /* The central texels, |d| ≤ w/2 + 1 along each axis: a block. */
    int ci0 = i1 + 1, ci1 = i0 - 1, cj0 = j1 + 1, cj1 = j0 - 1;
    for (int i = i0; i <= i1; i++) {
        double d = i + 0.5 - x;
        sx += wx[i - i0] = weight(P, ax, d);
        if (fabs(d) <= ax->hw + 1)
            ci0 = i < ci0 ? i : ci0, ci1 = i;
    }
    for (int j = j0; j <= j1; j++) {
        double d = j + 0.5 - y;
        sy += wy[j - j0] = weight(P, ay, d);
        if (fabs(d) <= ay->hw + 1)
            cj0 = j < cj0 ? j : cj0, cj1 = j;
    }
    if (!(sx > 0) || !(sy > 0) || ci1 < ci0 || cj1 < cj0) {
        wp__filter_bilinear(p, x, y, out);
        return;
    }
    double acc[WP_MAX_CHANNELS], r[WP_MAX_CHANNELS];
    float lo[WP_MAX_CHANNELS], hi[WP_MAX_CHANNELS];
    for (int c = 0; c < ch; c++)
        acc[c] = 0, lo[c] = INFINITY, hi[c] = -INFINITY;
    for (int j = j0; j <= j1; j++) {
        const float *row = p->origin + (ptrdiff_t)j * (ptrdiff_t)p->stride + (ptrdiff_t)i0 * ch;
        for (int c = 0; c < ch; c++)
            r[c] = 0;
        for (int i = 0; i <= i1 - i0; i++) {
            float m = 0;
            for (int c = 0; c < ch; c++)
                r[c] += wx[i] * row[(ptrdiff_t)i * ch + c], m += row[(ptrdiff_t)i * ch + c];
            range[0] = m < range[0] ? m : range[0];
            range[1] = m > range[1] ? m : range[1];
        }
        for (int c = 0; c < ch; c++)
            acc[c] += wy[j - j0] * r[c];
    }
    for (int j = cj0; j <= cj1; j++) {
        const float *t = p->origin + (ptrdiff_t)j * (ptrdiff_t)p->stride + (ptrdiff_t)ci0 * ch;
        for (int i = 0; i <= ci1 - ci0; i++, t += ch)
            for (int c = 0; c < ch; c++) {
                lo[c] = t[c] < lo[c] ? t[c] : lo[c];
                hi[c] = t[c] > hi[c] ? t[c] : hi[c];
            }
    }
    double n = 1 / (sx * sy);
    for (int c = 0; c < ch; c++) {
        double v = acc[c] * n;
        out[c] = (float)(v < lo[c] ? lo[c] : (v > hi[c] ? hi[c] : v));
    }
}

/* The walk or the separable weights for ch channels: blended by t, the
 * share of the walk. */
static inline void sharp_ch(const wp_plane *p, int ch, const prim *P, const axis *a1,
                            const axis *a2, const axis *ax, const axis *ay, double t,
                            double x, double y, double ux, double uy, float *out,
                            float range[2])
{
    range[0] = INFINITY, range[1] = -INFINITY;
    if (t < 1)
        separable(p, ch, P, ax, ay, x, y, out, range);
    if (t > 0) {
        float tmp[WP_MAX_CHANNELS];
        walk(p, ch, P, a1, a2, x, y, ux, uy, t < 1 ? tmp : out, range);
        if (t < 1)
            for (int c = 0; c < ch; c++)
                out[c] = (float)((1 - t) * out[c] + t * tmp[c]);
    }
}

/* The footprint's result with kernel (P, radius) into out, and the range
 * of its texels' channel sums in range. */
static void footprint(const wp_plane *p, const prim *P, int radius, double x, double y,
                      double major, double minor, double ux, double uy, float *out,
                      float range[2])
{
    axis a1, a2, ax, ay;
    double s1 = major * major, s2 = minor * minor;
    axis_of(radius, major, &a1);
    axis_of(radius, fabs(minor), &a2);
    /* The footprint's covariance in the image's axes: where it is nearly
     * diagonal, its diagonal gives the axes' widths and the weights are
     * separable (exactly so for an aligned or round footprint), which
     * costs a small part of the walk; the walk takes over, blended, as
     * the off-diagonal term grows from SEP to 2·SEP texels². */
    const double SEP = 0.25;
    double sxy = fabs((s1 - s2) * ux * uy);
    double t = sxy <= SEP ? 0 : (sxy >= 2 * SEP ? 1 : (sxy - SEP) / SEP);
    axis_of(radius, sqrt(s1 * ux * ux + s2 * uy * uy), &ax);
    axis_of(radius, sqrt(s1 * uy * uy + s2 * ux * ux), &ay);
    switch (p->channels) {
    case 1: sharp_ch(p, 1, P, &a1, &a2, &ax, &ay, t, x, y, ux, uy, out, range); break;
    case 3: sharp_ch(p, 3, P, &a1, &a2, &ax, &ay, t, x, y, ux, uy, out, range); break;
    case 4: sharp_ch(p, 4, P, &a1, &a2, &ax, &ay, t, x, y, ux, uy, out, range); break;
    default: sharp_ch(p, p->channels, P, &a1, &a2, &ax, &ay, t, x, y, ux, uy, out, range); break;
    }
}

/* The tent, 1 − |x| on |x| < 1: the positive kernel near highlights. */
static const double tent_poly[1][4] = {{1, -1, 0, 0}};

void wp__ewa_sharp(const wp_plane *p, double x, double y, double major, double minor,
                   double ux, double uy, float *out)
{
    const wp__kernel *k = kernel();
    /* A position beyond the padded area is clamped to it (as ewa.c's
     * plan does), so that no texel index overflows. */
    double bd = p->border;
    x = x < -bd ? -bd : (x > p->width + bd ? p->width + bd : x);
    y = y < -bd ? -bd : (y > p->height + bd ? p->height + bd : y);
    prim P;
    prim_of(k, &P);
    float range[2];
    footprint(p, &P, k->radius, x, y, major, minor, ux, uy, out, range);
    /* Highlights: where the support's brightest texel (by its channels'
     * mean) is more than HDR_LO times its darkest, the kernel turns into
     * the tent's positive version, all of it from HDR_HI times on. */
    int ch = p->channels;
    double lo = range[0] / ch, hi = range[1] / ch;
    if (!(hi > 0))
        return;
    double c = hi / (lo > 1e-6 * hi ? lo : 1e-6 * hi);
    if (!(c > HDR_LO))
        return;
    double h = c >= HDR_HI ? 1 : (c - HDR_LO) / (HDR_HI - HDR_LO);
    prim T = {.c = tent_poly, .cum = {0, 0.5}, .radius = 1};
    float tmp[WP_MAX_CHANNELS], r2[2];
    footprint(p, &T, 1, x, y, hypot(major, 1), hypot(minor, 1), ux, uy, h < 1 ? tmp : out, r2);
    if (h < 1)
        for (int i = 0; i < ch; i++)
            out[i] = (float)((1 - h) * out[i] + h * tmp[i]);
}
