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
 * mean) is a highlight, the result is blended into, and for a clear
 * one replaced by, the same footprint weighted by the output pixel's
 * whole box (σ wide, not w) convolved with the tent: positive weights,
 * so no ring and nothing to clamp, and area sampling of a reconstruction
 * whose integral is the input's, so the flux is kept (the pixels' boxes
 * tile the sphere): a sun at 1:1 keeps it within 0.002 % on a black sky
 * (test_ewa's sun_flux).
 *
 * Highlights. A texel is a highlight by two tests, both ramps (so the
 * result stays continuous): its level against the source's and its
 * contrast against the support's darkest texel. The level: above the
 * floor F = HDR_FLOOR · (the mean |value| of the source's level-0 texels,
 * all the planes it samples and all channels; wp__ewa_sharp_floor makes it once per source
 * and keeps it in the pyramid), all of it from 2F. The contrast: over
 * HDR_LO = 4 times the darkest, all of it from HDR_HI = 8 times. The
 * floor is what makes the contrast safe to ask so little of: alone, a
 * ratio fires in dark areas (0.001 beside 0.05) and wherever values pass
 * zero, as direction-encoded images' do, where the tent's wider support
 * moved a round trip through v360's split barrel by 0.8° (3.0° → 3.8°,
 * tests/cli/envconvert.sh); with it, no texel of such an image (at most
 * 1/√3 against a floor of about 4) and no texel of an LDR image that is
 * not 8 × brighter than its mean can fire, while a sun, hundreds of
 * times the mean, always does. The mean is kept from being a sun's
 * hostage by the suns' size: a sun of 0.5° adds 2·10⁻⁵ of its radiance
 * to it. The benchmark's scene (its inputs divided by 128; checks 2.2:1
 * and lines 15:1 at most, far below 8 × the mean) takes the tent only at
 * its suns, whose flux the lower contrast keeps better (latlong 4096 →
 * cube 1024, the edge sun +0.20 % with 32:1 … 64:1, +0.13 % with 8 … 16,
 * +0.10 % with 4 … 8; no PSNR moved in the second decimal). The tent
 * blurs the sun's edge a little (the tone-mapped PSNR at 1:1 moves by
 * 0.02 dB, the linear one, which the suns' edges dominate, by 2 dB).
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
 * The separable sums run in float, a texel row's floats a vector: the
 * rows' weighted sums and their largest value first (8 floats a vector
 * with AVX2 and FMA where the processor has them and the row holds at
 * most 8 texels of at most 4 channels, plain C otherwise), then the
 * columns' weights; the box's integrals come from 2R quartics per axis
 * (the taps share their offset within a piece). The highlight test's
 * exact range (channel means, per texel) is taken only where the largest
 * value read is over the floor, which no texel of most images is.
 * Reads are clamped to the plane's border; a footprint that reaches
 * beyond it (only at a plane's edge, and only its outer lobes for σ ≤ 2)
 * loses those texels and is normalised by the weights it read.
 */
#include "core/fastmath.h"
#include "sampling/sampling.h"

#include <math.h>
#include <pthread.h>
#include <stdint.h>
#include <string.h>

#if defined(__GNUC__)
#define ALWAYS_INLINE __attribute__((always_inline)) inline
#else
#define ALWAYS_INLINE inline
#endif


/* The contrast at which highlights start to take the tent, and where
 * they take it alone; and the source's mean level (mean |value|) times
 * which a highlight starts, all of it from twice that (see the opening
 * comment). */
#define HDR_LO 4.0
#define HDR_HI 8.0
#define HDR_FLOOR 8.0

/* A kernel's pieces as sharp.c evaluates them: on [j, j + 1) of |d|,
 * t = |d| − j, k = c0 + t·(c1 + t·(c2 + t·c3)) (c = c[j]) and its
 * integral ∫₀^{j+t} k = cum[j] + t·(q0 + t·(q1 + t·(q2 + t·q3))),
 * q[j][i] = c[j][i] / (i + 1). Made once (spline16 from filter.c's table,
 * and the tent 1 − |d|). */
typedef struct kern {
    int radius;
    double c[WP__KERNEL_MAX_RADIUS][4], q[WP__KERNEL_MAX_RADIUS][4];
    double cum[WP__KERNEL_MAX_RADIUS + 1];
} kern;

static kern spline16, tent;
static pthread_once_t kerns_once = PTHREAD_ONCE_INIT;

static void kern_of(const double (*c)[4], int radius, kern *K)
{
    K->radius = radius, K->cum[0] = 0;
    for (int j = 0; j < radius; j++) {
        for (int i = 0; i < 4; i++)
            K->c[j][i] = c[j][i], K->q[j][i] = c[j][i] / (i + 1);
        K->cum[j + 1] = K->cum[j] + K->q[j][0] + K->q[j][1] + K->q[j][2] + K->q[j][3];
    }
}

static void avx2_init(void);
static void kerns_init(void)
{
    avx2_init();
    const wp__kernel *k = wp__kernel_of(WP_FILTER_SPLINE16);
    kern_of(k->poly, k->radius, &spline16);
    static const double tent_poly[1][4] = {{1, -1, 0, 0}};
    kern_of(tent_poly, 1, &tent);
}

/* The piece of a ≥ 0 and the offset in it, the last piece at t = 1 from
 * the radius on (where both kernels are 0). Branch-free. */
static inline int piece(const kern *K, double a, double *t)
{
    int R = K->radius;
    a = a < R ? a : R;
    int j = (int)a;
    j = j < R - 1 ? j : R - 1;
    *t = a - j;
    return j;
}

/* k(a), a = |d|. */
static inline double value(const kern *K, double a)
{
    double t;
    const double *c = K->c[piece(K, a, &t)];
    return ((c[3] * t + c[2]) * t + c[1]) * t + c[0];
}

/* ∫₀^z k, odd in z (± ∫₀^R k from the radius on). */
static inline double integral(const kern *K, double z)
{
    double t;
    int j = piece(K, fabs(z), &t);
    const double *q = K->q[j];
    return copysign(K->cum[j] + t * (q[0] + t * (q[1] + t * (q[2] + t * q[3]))), z);
}

/* ∫₀^z k at z = z0, z0 + 1, …, z0 + n − 1 into I: the points share their
 * offset in a piece (t above ⌊z⌋, 1 − t below 0), so the pieces are
 * evaluated once each, 2R quartics, and the points read them from a
 * table: index f = ⌊z⌋ in −R − 1 … R (clamped; ±∫₀^R k beyond). */
static inline void integrals(const kern *K, double z0, int n, double *I)
{
    int R = K->radius;
    int f = wp__ifloor(z0);
    double t = z0 - f, u = 1 - t;
    double tab[2 * WP__KERNEL_MAX_RADIUS + 2];
    for (int j = 0; j < R; j++) {
        const double *q = K->q[j];
        tab[R + 1 + j] = K->cum[j] + t * (q[0] + t * (q[1] + t * (q[2] + t * q[3])));
        tab[R - j] = -(K->cum[j] + u * (q[0] + u * (q[1] + u * (q[2] + u * q[3]))));
    }
    tab[2 * R + 1] = K->cum[R], tab[0] = -K->cum[R];
    for (int i = 0; i < n; i++, f++) {
        int e = f < -R - 1 ? -R - 1 : (f > R ? R : f);
        I[i] = tab[e + R + 1];
    }
}

/* One axis: σ's box width w, and the support. */
typedef struct axis {
    double hw, iw; /* w / 2, 1 / w */
    bool point;    /* w so small that K = k (to 1e-7) */
    double reach;  /* w / 2 + R: the support's half-width */
} axis;

static inline double weight(const kern *K, const axis *a, double q)
{
    if (a->point)
        return value(K, fabs(q));
    return (integral(K, q + a->hw) - integral(K, q - a->hw)) * a->iw;
}

static void axis_of(int radius, double sigma, axis *a)
{
    double w2 = sigma * sigma - 1;
    double w = w2 > 0 ? sqrt(w2) : 0;
    /* box(w) ∗ k = k + w²·k''/24 + …; k'' < 10 for these kernels */
    a->point = w < 1e-4;
    a->hw = 0.5 * w;
    a->iw = a->point ? 0 : 1 / w;
    a->reach = a->hw + radius;
}

float wp__ewa_sharp_share(double major, double minor)
{
    double a = fabs(minor) - (WP__SHARP_MINOR - 1), b = major - (WP__SHARP_MAJOR - 1);
    double t = a > b ? a : b;
    return t <= 0 ? 1.0f : (t >= 1 ? 0.0f : (float)(1 - t));
}

/* The walk over the support, with ch a constant where it is inlined;
 * range gets its texels' channel sums' range. */
static ALWAYS_INLINE void walk(const wp_plane *p, int ch, const kern *K, const axis *a1,
                        const axis *a2, double x, double y, double ux, double uy,
                        float *out, float range[2])
{
    int bd = p->border;
    double rx = fabs(ux) * a1->reach + fabs(uy) * a2->reach;
    double ry = fabs(uy) * a1->reach + fabs(ux) * a2->reach;
    /* Texel centres i + ½ within the box, clamped to the padded area. */
    int i0 = wp__iceil(x - 0.5 - rx), i1 = wp__ifloor(x - 0.5 + rx);
    int j0 = wp__iceil(y - 0.5 - ry), j1 = wp__ifloor(y - 0.5 + ry);
    i0 = i0 < -bd ? -bd : i0, j0 = j0 < -bd ? -bd : j0;
    i1 = i1 > p->width + bd - 1 ? p->width + bd - 1 : i1;
    j1 = j1 > p->height + bd - 1 ? p->height + bd - 1 : j1;
    float sum[WP_MAX_CHANNELS], lo[WP_MAX_CHANNELS], hi[WP_MAX_CHANNELS];
    double ws = 0;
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
        int s0 = wp__iceil(lo_x + x - 0.5), s1 = wp__ifloor(hi_x + x - 0.5);
        s0 = s0 < i0 ? i0 : s0, s1 = s1 > i1 ? i1 : s1;
        const float *row = p->origin + (ptrdiff_t)j * (ptrdiff_t)p->stride;
        for (int i = s0; i <= s1; i++) {
            double dx = i + 0.5 - x;
            double q1 = ux * dx + uy * dy, q2 = ux * dy - uy * dx;
            if (fabs(q1) >= a1->reach || fabs(q2) >= a2->reach)
                continue;
            double wd = weight(K, a1, q1) * weight(K, a2, q2);
            float wt = (float)wd;
            const float *t = row + (ptrdiff_t)i * ch;
            ws += wd;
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
    float n = (float)(1 / ws);
    for (int c = 0; c < ch; c++) {
        float v = sum[c] * n;
        out[c] = v < lo[c] ? lo[c] : (v > hi[c] ? hi[c] : v);
    }
}

/* One axis of the separable weights: texels i0 … i0 + n − 1, their
 * weights normalised to sum 1, and the central ones c0 … c1 (indices
 * into w; c1 < c0 when there are none). False when the weights do not
 * sum to a positive number. */
enum { MAXN = 64 };
typedef struct taps {
    int i0, n, c0, c1;
    float w[MAXN];
} taps;

static ALWAYS_INLINE bool taps_of(const kern *K, const axis *a, double x, int lo, int hi,
                           taps *T)
{
    int i0 = wp__iceil(x - 0.5 - a->reach), i1 = wp__ifloor(x - 0.5 + a->reach);
    i0 = i0 < lo ? lo : i0;
    i1 = i1 > hi ? hi : i1;
    i1 = i1 > i0 + MAXN - 1 ? i0 + MAXN - 1 : i1;
    double w[MAXN], s = 0, d0 = i0 + 0.5 - x;
    T->i0 = i0, T->n = i1 - i0 + 1;
    /* the central texels: |d| ≤ w/2 + 1 */
    int c0 = wp__iceil(x - 0.5 - a->hw - 1) - i0, c1 = wp__ifloor(x - 0.5 + a->hw + 1) - i0;
    T->c0 = c0 > 0 ? c0 : 0, T->c1 = c1 < T->n - 1 ? c1 : T->n - 1;
    if (a->point)
        for (int i = 0; i < T->n; i++)
            s += w[i] = value(K, fabs(d0 + i));
    else {
        double up[MAXN], dn[MAXN];
        integrals(K, d0 + a->hw, T->n, up);
        integrals(K, d0 - a->hw, T->n, dn);
        for (int i = 0; i < T->n; i++)
            s += w[i] = (up[i] - dn[i]) * a->iw;
    }
    if (!(s > 0) || T->c1 < T->c0)
        return false;
    double is = 1 / s;
    for (int i = 0; i < T->n; i++)
        T->w[i] = (float)(w[i] * is);
    for (int i = T->n; i < 8; i++)
        T->w[i] = 0;
    return true;
}

const int32_t wp__texel_of_lane[4][4][8] = {
    {{0, 1, 2, 3, 4, 5, 6, 7}},
    {{0, 0, 1, 1, 2, 2, 3, 3}, {4, 4, 5, 5, 6, 6, 7, 7}},
    {{0, 0, 0, 1, 1, 1, 2, 2}, {2, 3, 3, 3, 4, 4, 4, 5}, {5, 5, 6, 6, 6, 7, 7, 7}},
    {{0, 0, 0, 0, 1, 1, 1, 1}, {2, 2, 2, 2, 3, 3, 3, 3},
     {4, 4, 4, 4, 5, 5, 5, 5}, {6, 6, 6, 6, 7, 7, 7, 7}},
};

#if defined(__GNUC__) && defined(__x86_64__)
#define SHARP_AVX2 1
#include <immintrin.h>
#define AVX2 __attribute__((target("avx2,fma")))


/* separable()'s sums for ch ≤ 4 channels and at most 8 × 8 taps: a row's
 * floats in nv ≤ 4 vectors (ch and nv constants where it is inlined),
 * the rows' weighted sums and largest values first, then the columns'
 * weights spread over the channels. */
AVX2 static inline __attribute__((always_inline)) void
sums_nv(const float *base, ptrdiff_t stride, int ch, int nv, const taps *tx,
        const taps *ty, float *acc, float *top)
{
    int nk = tx->n * ch;
    const __m256i lanes = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
    const __m256i last = _mm256_cmpgt_epi32(_mm256_set1_epi32(nk - 8 * (nv - 1)), lanes);
    __m256 r[4], m[4];
    for (int v = 0; v < nv; v++)
        r[v] = _mm256_setzero_ps(), m[v] = _mm256_set1_ps(-INFINITY);
    for (int j = 0; j < ty->n; j++) {
        const float *row = base + (ptrdiff_t)j * stride;
        __m256 wj = _mm256_set1_ps(ty->w[j]);
        for (int v = 0; v < nv; v++) {
            __m256 t = v < nv - 1 ? _mm256_loadu_ps(row + 8 * v)
                                  : _mm256_maskload_ps(row + 8 * v, last);
            r[v] = _mm256_fmadd_ps(wj, t, r[v]);
            m[v] = _mm256_max_ps(m[v], t);
        }
    }
    const __m256 wx = _mm256_loadu_ps(tx->w);
    float buf[32];
    __m256 mx = m[0];
    for (int v = 0; v < nv; v++) {
        __m256i idx = _mm256_loadu_si256((const __m256i *)wp__texel_of_lane[ch - 1][v]);
        _mm256_storeu_ps(buf + 8 * v, _mm256_mul_ps(r[v], _mm256_permutevar8x32_ps(wx, idx)));
        mx = _mm256_max_ps(mx, m[v]);
    }
    for (int c = 0; c < ch; c++)
        acc[c] = 0;
    for (int k = 0; k < 8 * nv; k++) /* 0 beyond the row's floats */
        acc[k % ch] += buf[k];
    __m128 h = _mm_max_ps(_mm256_castps256_ps128(mx), _mm256_extractf128_ps(mx, 1));
    h = _mm_max_ps(h, _mm_movehl_ps(h, h));
    h = _mm_max_ss(h, _mm_shuffle_ps(h, h, 1));
    *top = _mm_cvtss_f32(h);
}

AVX2 static void sums_avx2(const float *base, ptrdiff_t stride, int ch, const taps *tx,
                           const taps *ty, float *acc, float *top)
{
    int nv = (tx->n * ch + 7) >> 3;
#define SUMS(C, V) sums_nv(base, stride, C, V, tx, ty, acc, top)
    switch (ch) {
    case 1: SUMS(1, 1); break;
    case 2: nv == 1 ? SUMS(2, 1) : SUMS(2, 2); break;
    case 3: nv == 1 ? SUMS(3, 1) : (nv == 2 ? SUMS(3, 2) : SUMS(3, 3)); break;
    default:
        nv == 1 ? SUMS(4, 1) : (nv == 2 ? SUMS(4, 2) : (nv == 3 ? SUMS(4, 3) : SUMS(4, 4)));
        break;
    }
#undef SUMS
}
#else
#define SHARP_AVX2 0
#endif

/* Whether sums_avx2 runs here (asked once, at the first footprint). */
static bool avx2;
static void avx2_init(void)
{
#if SHARP_AVX2
    avx2 = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
#endif
}

/* separable()'s sums in plain C: the rows' weighted sums and largest
 * values over a row's floats, then the columns' weights. */
static ALWAYS_INLINE void sums_c(const float *base, ptrdiff_t stride, int ch, const taps *tx,
                          const taps *ty, float *acc, float *top)
{
    int nk = tx->n * ch;
    float r[MAXN * WP_MAX_CHANNELS], mx[MAXN * WP_MAX_CHANNELS];
    for (int k = 0; k < nk; k++)
        r[k] = 0, mx[k] = -INFINITY;
    for (int j = 0; j < ty->n; j++) {
        const float *row = base + (ptrdiff_t)j * stride;
        float wj = ty->w[j];
        for (int k = 0; k < nk; k++) {
            r[k] += wj * row[k];
            mx[k] = row[k] > mx[k] ? row[k] : mx[k];
        }
    }
    for (int c = 0; c < ch; c++)
        acc[c] = 0;
    float t = -INFINITY;
    for (int i = 0; i < tx->n; i++)
        for (int c = 0; c < ch; c++) {
            acc[c] += tx->w[i] * r[i * ch + c];
            t = mx[i * ch + c] > t ? mx[i * ch + c] : t;
        }
    *top = t;
}

/* The footprint along the image's axes, the weights Kx(dx)·Ky(dy) (with
 * ch a constant where it is inlined): the rows' weighted sums first, a
 * texel row's floats a vector (with their largest value beside them),
 * then the columns' weights; the central texels' range after. range
 * gets the texels' channel sums' range only where some value exceeds
 * gate (below it no highlight can fire). */
static ALWAYS_INLINE void separable(const wp_plane *p, int ch, const kern *K, const axis *ax,
                             const axis *ay, double x, double y, float gate, float *out,
                             float range[2])
{
    int bd = p->border;
    taps tx, ty;
    if (!taps_of(K, ax, x, -bd, p->width + bd - 1, &tx) ||
        !taps_of(K, ay, y, -bd, p->height + bd - 1, &ty)) {
        wp__filter_bilinear(p, x, y, out);
        return;
    }
    const float *base = p->origin + (ptrdiff_t)ty.i0 * (ptrdiff_t)p->stride +
                        (ptrdiff_t)tx.i0 * ch;
    float acc[WP_MAX_CHANNELS], lo[WP_MAX_CHANNELS], hi[WP_MAX_CHANNELS], top;
#if SHARP_AVX2
    if (avx2 && ch <= 4 && tx.n <= 8)
        sums_avx2(base, (ptrdiff_t)p->stride, ch, &tx, &ty, acc, &top);
    else
#endif
        sums_c(base, (ptrdiff_t)p->stride, ch, &tx, &ty, acc, &top);
    for (int c = 0; c < ch; c++)
        lo[c] = INFINITY, hi[c] = -INFINITY;
    for (int j = ty.c0; j <= ty.c1; j++) {
        const float *t = base + (ptrdiff_t)j * (ptrdiff_t)p->stride + (ptrdiff_t)tx.c0 * ch;
        for (int i = tx.c0; i <= tx.c1; i++, t += ch)
            for (int c = 0; c < ch; c++) {
                lo[c] = t[c] < lo[c] ? t[c] : lo[c];
                hi[c] = t[c] > hi[c] ? t[c] : hi[c];
            }
    }
    for (int c = 0; c < ch; c++)
        out[c] = acc[c] < lo[c] ? lo[c] : (acc[c] > hi[c] ? hi[c] : acc[c]);
    if (!(top > gate))
        return;
    for (int j = 0; j < ty.n; j++) {
        const float *t = base + (ptrdiff_t)j * (ptrdiff_t)p->stride;
        for (int i = 0; i < tx.n; i++, t += ch) {
            float m = 0;
            for (int c = 0; c < ch; c++)
                m += t[c];
            range[0] = m < range[0] ? m : range[0];
            range[1] = m > range[1] ? m : range[1];
        }
    }
}

/* The walk or the separable weights for ch channels: blended by t, the
 * share of the walk. */
static ALWAYS_INLINE void sharp_ch(const wp_plane *p, int ch, const kern *K, const axis *a1,
                            const axis *a2, const axis *ax, const axis *ay, double t,
                            double x, double y, double ux, double uy, float gate,
                            float *out, float range[2])
{
    range[0] = INFINITY, range[1] = -INFINITY;
    if (t < 1)
        separable(p, ch, K, ax, ay, x, y, gate, out, range);
    if (t > 0) {
        float tmp[WP_MAX_CHANNELS];
        walk(p, ch, K, a1, a2, x, y, ux, uy, t < 1 ? tmp : out, range);
        if (t < 1)
            for (int c = 0; c < ch; c++)
                out[c] = (float)((1 - t) * out[c] + t * tmp[c]);
    }
}

/* The footprint's result with kernel K into out, and (where a value
 * exceeds gate, and wherever the walk runs) the range of its texels'
 * channel sums in range. */
static void footprint(const wp_plane *p, const kern *K, double x, double y, double major,
                      double minor, double ux, double uy, float gate, float *out,
                      float range[2])
{
    axis a1 = {0}, a2 = {0}, ax = {0}, ay = {0};
    int radius = K->radius;
    double s1 = major * major, s2 = minor * minor;

    /* The footprint's covariance in the image's axes: where it is nearly
     * diagonal, its diagonal gives the axes' widths and the weights are
     * separable (exactly so for an aligned or round footprint), which
     * costs a small part of the walk; the walk takes over, blended, as
     * the off-diagonal term grows from SEP to 2·SEP texels². */
    const double SEP = 0.25;
    double sxy = fabs((s1 - s2) * ux * uy);
    double t = sxy <= SEP ? 0 : (sxy >= 2 * SEP ? 1 : (sxy - SEP) / SEP);
    if (t < 1) {
        axis_of(radius, sqrt(s1 * ux * ux + s2 * uy * uy), &ax);
        axis_of(radius, sqrt(s1 * uy * uy + s2 * ux * ux), &ay);
    }
    if (t > 0) {
        axis_of(radius, major, &a1);
        axis_of(radius, fabs(minor), &a2);
    }
    switch (p->channels) {
    case 1: sharp_ch(p, 1, K, &a1, &a2, &ax, &ay, t, x, y, ux, uy, gate, out, range); break;
    case 3: sharp_ch(p, 3, K, &a1, &a2, &ax, &ay, t, x, y, ux, uy, gate, out, range); break;
    case 4: sharp_ch(p, 4, K, &a1, &a2, &ax, &ay, t, x, y, ux, uy, gate, out, range); break;
    default:
        sharp_ch(p, p->channels, K, &a1, &a2, &ax, &ay, t, x, y, ux, uy, gate, out, range);
        break;
    }
}

void wp__ewa_sharp(const wp_plane *p, double x, double y, double major, double minor,
                   double ux, double uy, float hdr_floor, float *out)
{
    pthread_once(&kerns_once, kerns_init);
    /* A position beyond the padded area is clamped to it (as ewa.c's
     * plan does), so that no texel index overflows. */
    double bd = p->border;
    x = x < -bd ? -bd : (x > p->width + bd ? p->width + bd : x);
    y = y < -bd ? -bd : (y > p->height + bd ? p->height + bd : y);
    float range[2];
    float gate = hdr_floor > 0 ? hdr_floor : 0;
    footprint(p, &spline16, x, y, major, minor, ux, uy, gate, out, range);
    /* Highlights: where the support's brightest texel (by its channels'
     * mean) is above the floor and more than HDR_LO times its darkest,
     * the kernel turns into the tent's positive version, all of it from
     * HDR_HI times and twice the floor on. */
    int ch = p->channels;
    double lo = range[0] / ch, hi = range[1] / ch;
    if (!(hi > gate) || !(hi > 0))
        return;
    double c = hi / (lo > 1e-6 * hi ? lo : 1e-6 * hi);
    if (!(c > HDR_LO))
        return;
    double h = c >= HDR_HI ? 1 : (c - HDR_LO) / (HDR_HI - HDR_LO);
    if (gate > 0 && hi < 2 * gate)
        h *= hi / gate - 1;
    float tmp[WP_MAX_CHANNELS], r2[2];
    footprint(p, &tent, x, y, hypot(major, 1), hypot(minor, 1), ux, uy, INFINITY,
              h < 1 ? tmp : out, r2);
    if (h < 1)
        for (int i = 0; i < ch; i++)
            out[i] = (float)((1 - h) * out[i] + h * tmp[i]);
}

float wp__ewa_sharp_floor(const wp_source *src)
{
    wp__pyramid *pyr = src->pyramid;
    uint64_t bits = pyr ? atomic_load_explicit(&pyr->sharp_floor, memory_order_acquire) : 0;
    float f;
    if (bits) {
        uint32_t b = (uint32_t)bits;
        memcpy(&f, &b, sizeof f);
        return f;
    }
    /* The mean |value| of level 0's texels, non-finite ones left out;
     * rows in eight lanes (so that the loop vectorises), in a fixed order. */
    double sum = 0, count = 0;
    for (int pl = 0; pl < src->view_planes; pl++) {
        const wp_plane *p = &src->vplane[pl];
        int n = p->width * p->channels;
        for (int y = 0; y < p->height; y++) {
            const float *row = p->origin + (ptrdiff_t)y * (ptrdiff_t)p->stride;
            float s[8] = {0};
            int k = 0;
            for (; k + 8 <= n; k += 8)
                for (int l = 0; l < 8; l++) {
                    float v = fabsf(row[k + l]);
                    s[l] += v < INFINITY ? v : 0;
                }
            for (; k < n; k++) {
                float v = fabsf(row[k]);
                s[0] += v < INFINITY ? v : 0;
            }
            sum += ((double)s[0] + s[1] + s[2] + s[3]) + ((double)s[4] + s[5] + s[6] + s[7]);
        }
        count += (double)n * p->height;
    }
    f = count > 0 ? (float)(HDR_FLOOR * sum / count) : 0;
    if (pyr) {
        uint32_t b;
        memcpy(&b, &f, sizeof b);
        atomic_store_explicit(&pyr->sharp_floor, (uint64_t)1 << 32 | b, memory_order_release);
    }
    return f;
}
