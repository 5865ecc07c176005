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
 * Clamps. J's singular values are made at least one texel of the level
 * read (J' = U·max(Σ, 1)·Vᵀ); the minor one is not lengthened towards
 * the major, however eccentric the footprint (near a latlong's poles
 * they reach 28:1 and more): lengthening it spread a sun 2° from the
 * pole over pixels that do not see it, +2.5 % of its flux. The cost stays
 * bounded because the level is chosen as if the minor axis were 1/16 of
 * the major (below), which keeps the major axis under 128 texels of the
 * level read: where the footprint is that eccentric, the level's texels
 * are the probes along it. Small footprints (minor axis under 3 texels,
 * major under 32) are not weighted by the box-share trapezoids but by
 * sharp.c's reconstruction, the pixel's box convolved with a high-order
 * kernel, blended into these over one texel of either axis: at 1:1 and
 * in magnification the trapezoids are the unit tent, bilinear, which
 * blurs what the input holds.
 *
 * Levels. The minor singular value b (texels per output pixel across the
 * footprint, raised to 1/16 of the major) picks lod = log2(b / 4): level
 * ⌊lod⌋ sees 4 … 8 texels across the pixel (with 2 … 4 the level's own
 * 2 × 2 box blurred what the weights keep: 1–2 dB lost at 4:1 on the
 * accuracy benchmark, at no saving). Because the weights model the
 * pixel's box, not a Gaussian of a level-dependent width, a level changes
 * only how sharp the footprint's edges are (a ramp of one texel of that
 * level), so one level suffices; only in the last quarter of each octave
 * (WP__EWA_BLEND) is the next level blended in (Williams) to make the
 * result continuous in lod. Level 0 is the source's own plane, border
 * WP__BORDER: a footprint there that would read beyond it (an elongated
 * one near a plane's edge) is taken from level 1 instead.
 *
 * Reach. At a level chosen by lod, b < 8 texels, so the major axis is
 * below 128; with the minor axis down to one texel, a texel's width in
 * the pixel's coordinates is up to a whole pixel, and the support
 * reaches about 116 texels from the centre (sampling.h), inside
 * WP__EWA_BORDER. Only
 * at the coarsest level, where lod runs out of levels, and at levels
 * smaller than that border (whose border is their own size, pyramid.c),
 * can a footprint reach beyond; it is then cut at the border and
 * normalised by the weights it read, which for a footprint covering a
 * large part of the sphere changes nothing visible.
 *
 * Cost. A row of output pixels is set up together, in loops over arrays
 * that vectorise (the SVD, the level, each level's footprint and its
 * walk's numbers, packed as floats and ints). Per level the support
 * |q.x| < ½ + w_x, |q.y| < ½ + w_y is walked row by row, in float and
 * relative to the texel holding the centre: over the footprint's
 * bounding box (the same columns in every row, q stepped by M's
 * columns), or, for a footprint that is long and slanted (its box at
 * least twice its support, wider than 8 texels), over each row's exact
 * extent (the two strips' intervals intersected). On x86-64 processors
 * with AVX2 and FMA (asked at run time, once a batch) the walk takes 8
 * texels a vector for 1 to 4 channels: their q.x and q.y, the weights,
 * spread over the channels' interleave by a permute, the texels read
 * with masked loads never beyond the span; a box at most 4 texels wide
 * (most of them) two rows a vector. The pixels' loop is one function per
 * channel count with the walks inlined. Elsewhere, and for more
 * channels, it is plain C of the same weights. Sums are in float.
 */
#include "core/fastmath.h"
#include "sampling/sampling.h"

#include <float.h>
#include <math.h>
#include <stdint.h>
#include <string.h>

/* ALWAYS_INLINE for a function whose loop must stay with its caller's,
 * FLATTEN for one that inlines all it calls here (so that a loop's
 * constants, the channel count and AVX2 or not, reach the walks). */
#if defined(__GNUC__)
#define ALWAYS_INLINE __attribute__((always_inline)) inline
#define FLATTEN __attribute__((flatten))
#else
#define ALWAYS_INLINE inline
#define FLATTEN
#endif

#if defined(__GNUC__) && defined(__x86_64__)
#define EWA_AVX2 1
#include <immintrin.h>
#else
#define EWA_AVX2 0
#endif

/* J = s1·u·vᵀ + s2·u⊥·v⊥ᵀ with unit u, v (u⊥ = (−u_y, u_x)), s1 ≥ |s2|
 * and s2 signed (negative for a mirroring J); o = {s1, s2, ux, uy, vx,
 * vy}, s1 = 0 for a non-finite or zero J. Branch-free, so that a loop of
 * it vectorises. */
static inline void svd2(double a, double b, double c, double d, double o[6])
{
    double p = a * a + c * c, r = a * b + c * d, s = b * b + d * d; /* JᵀJ */
    double h = 0.5 * (p - s), e = sqrt(h * h + r * r);
    double l1 = 0.5 * (p + s) + e;
    /* Unit eigenvector of l1: the better conditioned of the two rows
     * ((1, 0) when JᵀJ is a multiple of I). */
    double p0 = r, p1 = l1 - p, q0 = l1 - s, q1 = r;
    double np = p0 * p0 + p1 * p1, nq = q0 * q0 + q1 * q1;
    bool first = np >= nq;
    double vx = first ? p0 : q0, vy = first ? p1 : q1, nv = first ? np : nq;
    double iv = 1 / sqrt(nv > 0 ? nv : 1);
    vx = nv > 0 ? vx * iv : 1;
    vy = nv > 0 ? vy * iv : 0;
    double ux = a * vx + b * vy, uy = c * vx + d * vy;
    double n = sqrt(ux * ux + uy * uy);
    bool ok = n > 0 && n <= DBL_MAX && fabs(p + s) <= DBL_MAX && fabs(e) <= DBL_MAX;
    double in = 1 / (ok ? n : 1);
    ux *= in, uy *= in;
    double f = ux < 0 || (ux == 0 && uy < 0) ? -1 : 1;
    ux *= f, uy *= f, vx *= f, vy *= f;
    o[0] = ok ? n : 0;
    o[1] = -uy * (b * vx - a * vy) + ux * (d * vx - c * vy);
    o[2] = ux, o[3] = uy, o[4] = vx, o[5] = vy;
}

/* The footprint at a level: a setup's axes scaled by sc and clamped to a
 * texel (see wp__ewa_box): o = {J00, J01, J10, J11, M00, M01, M10, M11,
 * hx, hy, kx, ky, rx, ry, area}, rx and ry the footprint's half-extents
 * in texels and area its support's (in texels²). Branch-free too. */
enum { BOX_N = 15 };
static inline void box(double major, double minor, double minor_signed, double ux,
                       double uy, double vx, double vy, double sc, double o[BOX_N])
{
    double t1 = major * sc, t2 = minor * sc;
    t1 = t1 > 1 ? t1 : 1;
    t2 = t2 > 1 ? t2 : 1;
    double area = t1 * t2;
    t2 = minor_signed < 0 ? -t2 : t2;
    double J00 = t1 * ux * vx + t2 * uy * vy, J01 = t1 * ux * vy - t2 * uy * vx;
    double J10 = t1 * uy * vx - t2 * ux * vy, J11 = t1 * uy * vy + t2 * ux * vx;
    double i1 = 1 / t1, i2 = 1 / t2;
    double M00 = vx * ux * i1 + vy * uy * i2, M01 = vx * uy * i1 - vy * ux * i2;
    double M10 = vy * ux * i1 - vx * uy * i2, M11 = vy * uy * i1 + vx * ux * i2;
    double wx = 0.5 * sqrt(M00 * M00 + M01 * M01);
    double wy = 0.5 * sqrt(M10 * M10 + M11 * M11);
    double hx = 0.5 + wx, hy = 0.5 + wy;
    o[0] = J00, o[1] = J01, o[2] = J10, o[3] = J11;
    o[4] = M00, o[5] = M01, o[6] = M10, o[7] = M11;
    o[8] = hx, o[9] = hy, o[10] = 0.5 / wx, o[11] = 0.5 / wy;
    o[12] = fabs(J00) * hx + fabs(J01) * hy;
    o[13] = fabs(J10) * hx + fabs(J11) * hy;
    o[14] = 4 * hx * hy * area;
}

/* Level L = ⌊log2(b / b₀)⌋ of at most `levels`, and the next one blended
 * in over the last WP__EWA_BLEND of the octave, linearly in b
 * (continuous, and no logarithm per pixel: the exponent's bits). */
static inline int level_of(double b, int levels, float *blend)
{
    double q = b * (1 / WP__EWA_MINOR);
    uint64_t bits;
    memcpy(&bits, &q, sizeof bits);
    int L = q >= 1 ? (int)(bits >> 52) - 1023 : 0;
    L = L < levels - 1 ? L : levels - 1;
    L = L > 0 ? L : 0;
    const double start = 1.6817928305074290; /* 2^(1 − WP__EWA_BLEND) */
    double r = q / (double)(1ull << L);
    *blend = L < levels - 1 && r > start ? (float)((r - start) * (1 / (2 - start))) : 0;
    return L;
}

bool wp__ewa_setup_of(const wp_source *src, const double J[2][2],
                      wp__ewa_setup *s)
{
    double o[6];
    if (!J)
        return false;
    svd2(J[0][0], J[0][1], J[1][0], J[1][1], o);
    if (!(o[0] > 0))
        return false;
    double b = o[0] * (1 / WP__EWA_MAX_ECC);
    s->major = o[0];
    s->minor = fabs(o[1]) > b ? fabs(o[1]) : b;
    s->minor_signed = o[1];
    s->ux = o[2], s->uy = o[3], s->vx = o[4], s->vy = o[5];
    int levels = src->pyramid ? src->pyramid->levels : 1;
    int L = level_of(s->minor, levels, &s->blend);
    s->level[0] = L;
    s->level[1] = s->blend > 0 ? L + 1 : L;
    return true;
}

void wp__ewa_box_of(const wp__ewa_setup *s, double sc, wp__ewa_box *b)
{
    double o[BOX_N];
    box(s->major, fabs(s->minor_signed), s->minor_signed, s->ux, s->uy, s->vx, s->vy, sc, o);
    memcpy(b->J, o, sizeof b->J);
    memcpy(b->M, o + 4, sizeof b->M);
    b->hx = o[8], b->hy = o[9], b->kx = o[10], b->ky = o[11];
}


/* A level's walk, in float and relative to the texel (xi, yi) holding
 * the centre, so that no coordinate is large. Rows dj0 … dj1 (v = dj + ½
 * − fy), texels di (u = di + ½ − fx) of the box di0 … di0 + nx − 1, or
 * with spans those with lo(v) ≤ di ≤ hi(v) inside it, lo(v) = max(lx −
 * sx·v, ly − sy·v), hi(v) = min(hx − sx·v, hy − sy·v). A texel weighs
 * clamp(hkx − |q.x|·kx, 0, 1)·clamp(hky − |q.y|·ky, 0, 1), q = M·(u, v). */
typedef struct walk {
    const float *base; /* texel (xi, yi) */
    ptrdiff_t stride;
    int dj0, dj1, di0, nx;
    bool spans;
    float u0, v0; /* u of di0, v of dj0 */
    float m00, m01, m10, m11, hkx, kx, hky, ky;
    float lx, hx, sx, ly, hy, sy, lo_min, hi_max; /* spans only */
} walk;

/* A strip |m·u + c·v| < h as bounds on di = u − u0 and its slope in v;
 * one nearly parallel to the rows is left to the other strip (the rows
 * it does not cross get weights of 0). Branch-free. */
static inline void strip(double m, double c, double h, double u0, double big,
                         double o[3])
{
    bool flat = fabs(m) * big <= h;
    double im = 1 / (flat ? 1 : m), a = fabs(h * im);
    o[0] = flat ? -big : -a - u0;
    o[1] = flat ? big : a - u0;
    o[2] = flat ? 0 : c * im;
}

/* The walk's plan for footprint o (box's values o[0], o[os], …) at
 * (x, y) in a plane of w × h texels and border bd, as numbers (so that a
 * loop of it vectorises): q = {xi, yi, di0, nx, dj0, dj1, u0, v0, spans,
 * lx, hx, sx, ly, hy, sy, fits}; nx ≤ 0 or dj1 < dj0 when it covers no
 * texel, fits 1 when the footprint stays inside the padded area. */
enum { PLAN_N = 16 };
static inline void plan(double x, double y, double w, double h, double bd,
                        const double *o, ptrdiff_t os, double q[PLAN_N])
{
    double rx = o[12 * os], ry = o[13 * os];
    q[15] = x - rx >= -bd && x + rx <= w + bd && y - ry >= -bd && y + ry <= h + bd;
    /* Positions beyond the padded area are clamped to it (a border holds
     * every footprint of a position inside the plane; this keeps a wild
     * one safe). */
    x = x < -bd ? -bd : (x > w + bd ? w + bd : x);
    y = y < -bd ? -bd : (y > h + bd ? h + bd : y);
    double xi = floor(x), yi = floor(y);
    double fx = x - xi, fy = y - yi;
    double di0 = ceil(fx - 0.5 - rx), di1 = floor(fx - 0.5 + rx);
    double dj0 = ceil(fy - 0.5 - ry), dj1 = floor(fy - 0.5 + ry);
    di0 = di0 < -bd - xi ? -bd - xi : di0;
    di1 = di1 > w + bd - 1 - xi ? w + bd - 1 - xi : di1;
    dj0 = dj0 < -bd - yi ? -bd - yi : dj0;
    dj1 = dj1 > h + bd - 1 - yi ? h + bd - 1 - yi : dj1;
    q[0] = xi, q[1] = yi, q[2] = di0, q[3] = di1 - di0 + 1, q[4] = dj0, q[5] = dj1;
    q[6] = di0 + 0.5 - fx, q[7] = dj0 + 0.5 - fy;
    q[8] = q[3] > 8 && q[3] * (dj1 - dj0 + 1) > 2 * o[14 * os];
    strip(o[4 * os], o[5 * os], o[8 * os], 0.5 - fx, rx + 2, q + 9);
    strip(o[6 * os], o[7 * os], o[9 * os], 0.5 - fx, rx + 2, q + 12);
}

/* A footprint o and its plan q as the walk's numbers, in float and int
 * arrays f[0], f[s], … and n[0], n[s], … (so that the setup loops write
 * them in vectors and a walk only loads them): f = {u0, v0, m00, m01,
 * m10, m11, kx, hkx, ky, hky, lx, hx, sx, ly, hy, sy}, n = {xi, yi, di0,
 * nx, dj0, dj1, spans, fits}. */
enum { PACK_F = 16, PACK_N = 8 };
static inline void pack(const double *o, const double *q, float *f, int32_t *n,
                        ptrdiff_t s)
{
    f[0] = (float)q[6], f[s] = (float)q[7];
    f[2 * s] = (float)o[4], f[3 * s] = (float)o[5];
    f[4 * s] = (float)o[6], f[5 * s] = (float)o[7];
    f[6 * s] = (float)o[10], f[7 * s] = (float)(o[8] * o[10]);
    f[8 * s] = (float)o[11], f[9 * s] = (float)(o[9] * o[11]);
    for (int j = 0; j < 6; j++)
        f[(10 + j) * s] = (float)q[9 + j];
    for (int j = 0; j < 6; j++)
        n[j * s] = (int32_t)q[j];
    n[6 * s] = (int32_t)q[8], n[7 * s] = (int32_t)q[15];
}

/* The walk over plane p of a packed footprint (f, n, s); false when it
 * covers no texel. */
static inline bool walk_of(const wp_plane *p, const float *f, const int32_t *n,
                           ptrdiff_t s, walk *w)
{
    w->nx = n[3 * s];
    w->dj0 = n[4 * s], w->dj1 = n[5 * s];
    if (w->nx <= 0 || w->dj1 < w->dj0)
        return false;
    int ch = p->channels;
    w->base = p->origin + (ptrdiff_t)n[s] * (ptrdiff_t)p->stride + (ptrdiff_t)n[0] * ch;
    w->stride = (ptrdiff_t)p->stride;
    w->di0 = n[2 * s];
    w->u0 = f[0], w->v0 = f[s];
    w->m00 = f[2 * s], w->m01 = f[3 * s], w->m10 = f[4 * s], w->m11 = f[5 * s];
    w->kx = f[6 * s], w->hkx = f[7 * s], w->ky = f[8 * s], w->hky = f[9 * s];
    w->spans = n[6 * s] != 0;
    if (w->spans) {
        w->lx = f[10 * s], w->hx = f[11 * s], w->sx = f[12 * s];
        w->ly = f[13 * s], w->hy = f[14 * s], w->sy = f[15 * s];
        w->lo_min = (float)w->di0, w->hi_max = (float)(w->di0 + w->nx - 1);
    }
    return true;
}

/* Row dj's texels: with spans, *di0 … *di1 and the first one's q;
 * without, the box's. Returns the row's first texel. */
static inline const float *row_of(const walk *w, int ch, int dj, float v, int *di0,
                                  int *di1, float *qx, float *qy)
{
    float u = w->u0;
    *di0 = w->di0, *di1 = w->di0 + w->nx - 1;
    if (w->spans) {
        float lo = w->lx - w->sx * v, l2 = w->ly - w->sy * v;
        float hi = w->hx - w->sx * v, h2 = w->hy - w->sy * v;
        lo = lo > l2 ? lo : l2;
        hi = hi < h2 ? hi : h2;
        lo = lo > w->lo_min ? lo : w->lo_min;
        hi = hi < w->hi_max ? hi : w->hi_max;
        *di0 = (int)ceilf(lo), *di1 = (int)floorf(hi);
        u += (float)(*di0 - w->di0);
    }
    *qx = w->m00 * u + w->m01 * v;
    *qy = w->m10 * u + w->m11 * v;
    return w->base + dj * w->stride + (ptrdiff_t)*di0 * ch;
}

/* The walk in plain C, any channel count: sum[c] = Σ weight·texel,
 * returns Σ weight. ch is a constant where this is inlined. */
static inline float walk_c(const walk *w, int ch, float *restrict sum)
{
    float ws = 0;
    for (int c = 0; c < ch; c++)
        sum[c] = 0;
    float v = w->v0;
    for (int dj = w->dj0; dj <= w->dj1; dj++, v += 1) {
        int i0, i1;
        float qx, qy;
        const float *row = row_of(w, ch, dj, v, &i0, &i1, &qx, &qy);
        for (int i = i0; i <= i1; i++, row += ch, qx += w->m00, qy += w->m10) {
            float ex = w->hkx - fabsf(qx) * w->kx, ey = w->hky - fabsf(qy) * w->ky;
            ex = ex < 1 ? ex : 1;
            ey = ey < 1 ? ey : 1;
            ex = ex > 0 ? ex : 0;
            ey = ey > 0 ? ey : 0;
            float wt = ex * ey;
            ws += wt;
            for (int c = 0; c < ch; c++)
                sum[c] += wt * row[c];
        }
    }
    return ws;
}

static float walk_any(const walk *w, int ch, float *sum)
{
    return walk_c(w, ch, sum);
}

#if EWA_AVX2
#define AVX2 __attribute__((target("avx2,fma")))


typedef struct vk { /* a walk's constants as vectors */
    __m256 kx, hkx, ky, hky, absm, zero, one;
    __m256i idx[4];
} vk;

/* The first m ≤ 8 texels from row (q of the first in qx, qy lane 0 …):
 * acc += weight·texel, ws += weight. The masks of m: wm for the weights,
 * dm[k] for the k-th vector of texels. */
typedef struct masks {
    __m256 wm;
    __m256i dm[4];
} masks;

AVX2 static inline void masks_of(int ch, int m, masks *M)
{
    const __m256i iota = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
    __m256i n = _mm256_set1_epi32(m), nc = _mm256_set1_epi32(m * ch);
    M->wm = _mm256_castsi256_ps(_mm256_cmpgt_epi32(n, iota));
    for (int k = 0; k < ch; k++)
        M->dm[k] = _mm256_cmpgt_epi32(nc, _mm256_add_epi32(iota, _mm256_set1_epi32(8 * k)));
}

AVX2 static inline void texels8(const vk *K, int ch, const float *row, __m256 qx,
                                __m256 qy, const masks *M, __m256 *acc, __m256 *ws)
{
    __m256 ex = _mm256_fnmadd_ps(_mm256_and_ps(qx, K->absm), K->kx, K->hkx);
    __m256 ey = _mm256_fnmadd_ps(_mm256_and_ps(qy, K->absm), K->ky, K->hky);
    ex = _mm256_min_ps(_mm256_max_ps(ex, K->zero), K->one);
    ey = _mm256_min_ps(_mm256_max_ps(ey, K->zero), K->one);
    __m256 wt = _mm256_mul_ps(ex, ey);
    if (M)
        wt = _mm256_and_ps(wt, M->wm);
    *ws = _mm256_add_ps(*ws, wt);
    for (int k = 0; k < ch; k++) {
        __m256 t = M ? _mm256_maskload_ps(row + 8 * k, M->dm[k]) : _mm256_loadu_ps(row + 8 * k);
        acc[k] = _mm256_fmadd_ps(_mm256_permutevar8x32_ps(wt, K->idx[k]), t, acc[k]);
    }
}

/* The sums of the 8 texels' lanes, per channel, into sum[0 … ch − 1];
 * returns the sum of the weights ws. Float f of the 8·ch in acc is
 * channel f mod ch, so lanes are added in vectors while they hold one
 * channel each (ch·k apart), then shifted into place. */
AVX2 static inline float sums(const __m256 *acc, __m256 ws, int ch, float *sum)
{
    __m128 s, w = _mm_add_ps(_mm256_castps256_ps128(ws), _mm256_extractf128_ps(ws, 1));
    w = _mm_add_ps(w, _mm_movehl_ps(w, w));
    w = _mm_add_ss(w, _mm_movehdup_ps(w));
    if (ch == 3) {
        /* Floats 0–7 + 12–19 and 8–11 + 20–23, then the four triples
         * of those 12 (a, b, c: floats 0–3, 4–7, 8–11). */
        __m256 v = _mm256_add_ps(acc[0], _mm256_permute2f128_ps(acc[1], acc[2], 0x21));
        __m128 a = _mm256_castps256_ps128(v), b = _mm256_extractf128_ps(v, 1);
        __m128 c = _mm_add_ps(_mm256_castps256_ps128(acc[1]),
                              _mm256_extractf128_ps(acc[2], 1));
        __m128i ai = _mm_castps_si128(a), bi = _mm_castps_si128(b),
                ci = _mm_castps_si128(c);
        s = _mm_add_ps(_mm_add_ps(a, _mm_castsi128_ps(_mm_alignr_epi8(bi, ai, 12))),
                       _mm_add_ps(_mm_castsi128_ps(_mm_alignr_epi8(ci, bi, 8)),
                                  _mm_castsi128_ps(_mm_srli_si128(ci, 4))));
    } else {
        /* ch = 1, 2, 4: every vector's lane l is channel l mod ch. */
        __m256 v = acc[0];
        for (int k = 1; k < ch; k++)
            v = _mm256_add_ps(v, acc[k]);
        s = _mm_add_ps(_mm256_castps256_ps128(v), _mm256_extractf128_ps(v, 1));
        if (ch < 4)
            s = _mm_add_ps(s, _mm_movehl_ps(s, s));
        if (ch < 2)
            s = _mm_add_ss(s, _mm_movehdup_ps(s));
    }
    float t[4];
    _mm_storeu_ps(t, s);
    for (int c = 0; c < ch; c++)
        sum[c] = t[c];
    return _mm_cvtss_f32(w);
}

/* A box at most 4 texels wide, two rows a vector: lanes 0–3 are row
 * dj's texels, 4–7 row dj + 1's, so the vectors of texels are the
 * rows' 128-bit quarters (4·ch floats a row) side by side and the
 * weights spread over them as over 8 texels of one row. A last row
 * alone pairs with itself, its copy's weights masked to 0. */
AVX2 static inline void pairs_avx2(const walk *w, int ch, const vk *K, __m256 *acc,
                                   __m256 *ws)
{
    const __m256 col = _mm256_setr_ps(0, 1, 2, 3, 0, 1, 2, 3);
    const __m256 row = _mm256_setr_ps(0, 0, 0, 0, 1, 1, 1, 1);
    float qx, qy;
    int i0, i1;
    const float *r = row_of(w, ch, w->dj0, w->v0, &i0, &i1, &qx, &qy);
    __m256 X = _mm256_fmadd_ps(row, _mm256_set1_ps(w->m01),
                               _mm256_fmadd_ps(col, _mm256_set1_ps(w->m00),
                                               _mm256_set1_ps(qx)));
    __m256 Y = _mm256_fmadd_ps(row, _mm256_set1_ps(w->m11),
                               _mm256_fmadd_ps(col, _mm256_set1_ps(w->m10),
                                               _mm256_set1_ps(qy)));
    const __m256 sx = _mm256_set1_ps(2 * w->m01), sy = _mm256_set1_ps(2 * w->m11);
    const __m128i iota = _mm_setr_epi32(0, 1, 2, 3);
    __m128i nc = _mm_set1_epi32(w->nx * ch), cm[4];
    for (int k = 0; k < ch; k++)
        cm[k] = _mm_cmpgt_epi32(nc, _mm_add_epi32(iota, _mm_set1_epi32(4 * k)));
    __m256 wm = _mm256_cmp_ps(col, _mm256_set1_ps((float)w->nx), _CMP_LT_OQ);
    __m256 wm1 = _mm256_and_ps(wm, _mm256_cmp_ps(row, K->one, _CMP_LT_OQ));
    for (int dj = w->dj0; dj <= w->dj1; dj += 2) {
        bool one = dj == w->dj1;
        const float *r1 = one ? r : r + w->stride;
        __m256 ex = _mm256_fnmadd_ps(_mm256_and_ps(X, K->absm), K->kx, K->hkx);
        __m256 ey = _mm256_fnmadd_ps(_mm256_and_ps(Y, K->absm), K->ky, K->hky);
        ex = _mm256_min_ps(_mm256_max_ps(ex, K->zero), K->one);
        ey = _mm256_min_ps(_mm256_max_ps(ey, K->zero), K->one);
        __m256 wt = _mm256_and_ps(_mm256_mul_ps(ex, ey), one ? wm1 : wm);
        *ws = _mm256_add_ps(*ws, wt);
        for (int k = 0; k < ch; k++) {
            int a = 2 * k, b = 2 * k + 1; /* quarters: row dj's 0 … ch − 1, then dj + 1's */
            __m128 lo = _mm_maskload_ps((a < ch ? r : r1) + 4 * (a % ch), cm[a % ch]);
            __m128 hi = _mm_maskload_ps((b < ch ? r : r1) + 4 * (b % ch), cm[b % ch]);
            __m256 t = _mm256_insertf128_ps(_mm256_castps128_ps256(lo), hi, 1);
            acc[k] = _mm256_fmadd_ps(_mm256_permutevar8x32_ps(wt, K->idx[k]), t, acc[k]);
        }
        r += 2 * w->stride;
        X = _mm256_add_ps(X, sx);
        Y = _mm256_add_ps(Y, sy);
    }
}

/* The walk 8 texels at a time, for ch ≤ 4 (a constant where inlined). */
AVX2 static inline float walk_avx2(const walk *w, int ch, float *restrict sum)
{
    vk K;
    K.kx = _mm256_set1_ps(w->kx), K.hkx = _mm256_set1_ps(w->hkx);
    K.ky = _mm256_set1_ps(w->ky), K.hky = _mm256_set1_ps(w->hky);
    K.absm = _mm256_castsi256_ps(_mm256_set1_epi32(0x7fffffff));
    K.zero = _mm256_setzero_ps(), K.one = _mm256_set1_ps(1);
    const __m256 iota = _mm256_setr_ps(0, 1, 2, 3, 4, 5, 6, 7);
    const __m256 dqx = _mm256_mul_ps(iota, _mm256_set1_ps(w->m00));
    const __m256 dqy = _mm256_mul_ps(iota, _mm256_set1_ps(w->m10));
    const __m256 sx = _mm256_set1_ps(8 * w->m00), sy = _mm256_set1_ps(8 * w->m10);
    __m256 acc[4], ws = K.zero;
    for (int k = 0; k < ch; k++) {
        K.idx[k] = _mm256_loadu_si256((const __m256i *)wp__texel_of_lane[ch - 1][k]);
        acc[k] = K.zero;
    }
    float v = w->v0;
    if (!w->spans && w->nx <= 4) {
        pairs_avx2(w, ch, &K, acc, &ws);
    } else if (!w->spans) {
        /* The box: the same columns, masks and steps in every row. */
        int nv = (w->nx + 7) / 8;
        masks M;
        masks_of(ch, w->nx - 8 * (nv - 1), &M);
        float qx, qy;
        int i0, i1;
        const float *row = row_of(w, ch, w->dj0, v, &i0, &i1, &qx, &qy);
        __m256 QX = _mm256_add_ps(_mm256_set1_ps(qx), dqx);
        __m256 QY = _mm256_add_ps(_mm256_set1_ps(qy), dqy);
        const __m256 rx = _mm256_set1_ps(w->m01), ry = _mm256_set1_ps(w->m11);
        for (int dj = w->dj0; dj <= w->dj1; dj++) {
            __m256 X = QX, Y = QY;
            const float *r = row;
            for (int k = 1; k < nv; k++, r += 8 * ch) {
                texels8(&K, ch, r, X, Y, NULL, acc, &ws);
                X = _mm256_add_ps(X, sx);
                Y = _mm256_add_ps(Y, sy);
            }
            texels8(&K, ch, r, X, Y, &M, acc, &ws);
            row += w->stride;
            QX = _mm256_add_ps(QX, rx);
            QY = _mm256_add_ps(QY, ry);
        }
    } else {
        for (int dj = w->dj0; dj <= w->dj1; dj++, v += 1) {
            int i0, i1;
            float qx, qy;
            const float *row = row_of(w, ch, dj, v, &i0, &i1, &qx, &qy);
            __m256 X = _mm256_add_ps(_mm256_set1_ps(qx), dqx);
            __m256 Y = _mm256_add_ps(_mm256_set1_ps(qy), dqy);
            int n = i1 - i0 + 1;
            for (; n > 8; n -= 8, row += 8 * ch) {
                texels8(&K, ch, row, X, Y, NULL, acc, &ws);
                X = _mm256_add_ps(X, sx);
                Y = _mm256_add_ps(Y, sy);
            }
            if (n > 0) {
                masks M;
                masks_of(ch, n, &M);
                texels8(&K, ch, row, X, Y, &M, acc, &ws);
            }
        }
    }
    return sums(acc, ws, ch, sum);
}

#endif

/* Whether the AVX2 walk runs here. */
static inline bool use_avx2(int ch)
{
#if EWA_AVX2
    return ch <= 4 && __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
#else
    (void)ch;
    return false;
#endif
}

/* EWA over one level: plane p's packed footprint (f, n, s) at (x, y),
 * with ch (p's channel count) and avx2 constants where it is inlined:
 * into a loop compiled for AVX2 when avx2 is true. */
static inline void level_in(const wp_plane *p, double x, double y, const float *f,
                            const int32_t *n, ptrdiff_t s, float *out, int ch,
                            bool avx2)
{
    float sum[WP_MAX_CHANNELS], ws = 0;
    walk w;
    if (walk_of(p, f, n, s, &w)) {
#if EWA_AVX2
        if (avx2)
            ws = walk_avx2(&w, ch, sum);
        else
#endif
            ws = ch <= 4 ? walk_c(&w, ch, sum) : walk_any(&w, ch, sum);
    }
    (void)avx2;
    if (!(ws > 0)) {
        wp__filter_bilinear(p, x, y, out);
        return;
    }
    float inv = 1 / ws;
    for (int c = 0; c < ch; c++)
        out[c] = sum[c] * inv;
}

#if EWA_AVX2
AVX2 FLATTEN static void level_avx2(const wp_plane *p, double x, double y, const float *f,
                            const int32_t *n, ptrdiff_t s, float *out)
{
    switch (p->channels) {
    case 1: level_in(p, x, y, f, n, s, out, 1, true); break;
    case 2: level_in(p, x, y, f, n, s, out, 2, true); break;
    case 3: level_in(p, x, y, f, n, s, out, 3, true); break;
    default: level_in(p, x, y, f, n, s, out, 4, true); break;
    }
}
#endif

/* The same, any channel count, on any processor. */
FLATTEN static void level(const wp_plane *p, double x, double y, const float *f,
                  const int32_t *n, ptrdiff_t s, float *out)
{
    int ch = p->channels;
#if EWA_AVX2
    if (use_avx2(ch)) {
        level_avx2(p, x, y, f, n, s, out);
        return;
    }
#endif
    switch (ch) {
    case 1: level_in(p, x, y, f, n, s, out, 1, false); break;
    case 3: level_in(p, x, y, f, n, s, out, 3, false); break;
    case 4: level_in(p, x, y, f, n, s, out, 4, false); break;
    default: level_in(p, x, y, f, n, s, out, ch, false); break;
    }
}

void wp__ewa_level(const wp_plane *p, double x, double y, const wp__ewa_box *b,
                   float *out)
{
    double o[BOX_N], q[PLAN_N];
    memcpy(o, b->J, sizeof b->J);
    memcpy(o + 4, b->M, sizeof b->M);
    o[8] = b->hx, o[9] = b->hy, o[10] = b->kx, o[11] = b->ky;
    o[12] = fabs(o[0]) * o[8] + fabs(o[1]) * o[9];
    o[13] = fabs(o[2]) * o[8] + fabs(o[3]) * o[9];
    o[14] = 4 * o[8] * o[9] * fabs(o[0] * o[3] - o[1] * o[2]);
    plan(x, y, p->width, p->height, p->border, o, 1, q);
    float f[PACK_F];
    int32_t n[PACK_N];
    pack(o, q, f, n, 1);
    level(p, x, y, f, n, 1, out);
}

/* The mean of a level's two scales. */
static inline double scale(const wp__pyramid *pyr, int L)
{
    return 0.5 * (pyr->sx[L] + pyr->sy[L]);
}

/* A batch of pixels' setups, as arrays: per pixel the SVD and minor
 * axis; per pixel and pass (the level, and the next one blended in) the
 * level's scale, position and plane size, the footprint and its walk's
 * plan. */
enum { BATCH = 64 };
typedef struct batch {
    double svd[6][BATCH], minor[BATCH];
    double sc[2][BATCH], x[2][BATCH], y[2][BATCH], w[2][BATCH], h[2][BATCH],
        bd[2][BATCH];
    float wf[2][PACK_F][BATCH];
    int32_t wn[2][PACK_N][BATCH];
    const wp_plane *p[2][BATCH];
    float blend[BATCH];
    bool fin[BATCH]; /* a finite position and footprint */
    float sharp[BATCH]; /* sharp.c's share of the result */
    float hdr_floor;    /* sharp.c's highlight floor for the source */
} batch;

WP__ROW_CLONES static void svd_rows(batch *B, int n, const double (*J)[2][2])
{
    for (int i = 0; i < n; i++) {
        double o[6];
        svd2(J[i][0][0], J[i][0][1], J[i][1][0], J[i][1][1], o);
        for (int k = 0; k < 6; k++)
            B->svd[k][i] = o[k];
        double b = o[0] * (1 / WP__EWA_MAX_ECC), a = fabs(o[1]);
        B->minor[i] = a > b ? a : b;
    }
}

/* Footprint and plan of pixel i's pass k, packed into (f, n, s). */
static ALWAYS_INLINE void foot(batch *B, int k, int i, float *f, int32_t *n, ptrdiff_t s)
{
    double bo[BOX_N], pq[PLAN_N];
    box(B->svd[0][i], fabs(B->svd[1][i]), B->svd[1][i], B->svd[2][i], B->svd[3][i],
        B->svd[4][i], B->svd[5][i], B->sc[k][i], bo);
    plan(B->x[k][i], B->y[k][i], B->w[k][i], B->h[k][i], B->bd[k][i], bo, 1, pq);
    pack(bo, pq, f, n, s);
}

/* (k a constant for the vectoriser.) */
static inline void foot_rows(batch *B, int n, int k)
{
    for (int i = 0; i < n; i++)
        foot(B, k, i, &B->wf[k][0][i], &B->wn[k][0][i], BATCH);
}
WP__ROW_CLONES static void foot_rows0(batch *B, int n)
{
    foot_rows(B, n, 0);
}
WP__ROW_CLONES static void foot_rows1(batch *B, int n)
{
    foot_rows(B, n, 1);
}

/* Pixel i's pass k at level L of plane pl. */
static inline void pass(batch *B, const wp_source *src, int k, int i, int L, int pl,
                        double x, double y)
{
    const wp__pyramid *pyr = src->pyramid;
    const wp_plane *p = L == 0 ? &src->vplane[pl] : &pyr->level[L][pl];
    B->p[k][i] = p;
    B->sc[k][i] = scale(pyr, L);
    B->x[k][i] = x * pyr->sx[L], B->y[k][i] = y * pyr->sy[L];
    B->w[k][i] = p->width, B->h[k][i] = p->height, B->bd[k][i] = p->border;
}

/* Pixel i's pass 1 the same as its pass 0. */
static inline void pass_copy(batch *B, int i)
{
    B->p[1][i] = B->p[0][i], B->sc[1][i] = B->sc[0][i];
    B->x[1][i] = B->x[0][i], B->y[1][i] = B->y[0][i];
    B->w[1][i] = B->w[0][i], B->h[1][i] = B->h[0][i], B->bd[1][i] = B->bd[0][i];
}

/* Pixel i of the batch by the box-share weights: its levels walked and
 * blended, into o. */
static inline void box_pixel(const wp_source *src, batch *B, int i, int pl, double x,
                             double y, float *o, int ch, bool avx2)
{
    const wp__pyramid *pyr = src->pyramid;
    if (B->p[0][i] == &src->vplane[pl] && pyr->levels > 1 && !B->wn[0][7][i]) {
        /* Level 0's border is narrow: such a footprint is read
         * from level 1, alone. */
        float f1[PACK_F];
        int32_t n1[PACK_N];
        pass(B, src, 0, i, 1, pl, x, y);
        foot(B, 0, i, f1, n1, 1);
        level_in(B->p[0][i], B->x[0][i], B->y[0][i], f1, n1, 1, o, ch, avx2);
        return;
    }
    level_in(B->p[0][i], B->x[0][i], B->y[0][i], &B->wf[0][0][i], &B->wn[0][0][i],
             BATCH, o, ch, avx2);
    float t = B->blend[i];
    if (t > 0) {
        float tmp[WP_MAX_CHANNELS];
        level_in(B->p[1][i], B->x[1][i], B->y[1][i], &B->wf[1][0][i],
                 &B->wn[1][0][i], BATCH, tmp, ch, avx2);
        for (int c = 0; c < ch; c++)
            o[c] = (1 - t) * o[c] + t * tmp[c];
    }
}

/* The batch's pixels i0 … i0 + m − 1 (set up): their levels walked and
 * blended. ch and avx2 are constants where this is inlined (see
 * level_in). */
static inline void pixels(const wp_source *src, batch *B, int i0, int m, const int *pl,
                          const double *x, const double *y, const unsigned char *ok,
                          float *out, ptrdiff_t ostep, int ch, bool avx2)
{
    for (int i = 0; i < m; i++) {
        int k = i0 + i;
        float *o = out + (ptrdiff_t)k * ostep;
        if (ok && !ok[k]) {
            memset(o, 0, sizeof(float) * (size_t)ch);
            continue;
        }
        if (!B->fin[i]) {
            wp__filter_bilinear(&src->vplane[pl[k]], x[k], y[k], o);
            continue;
        }
        /* Small footprints take sharp.c's reconstruction, blended with
         * the box-share weights over one texel of σ. */
        float sh = B->sharp[i];
        float tmp[WP_MAX_CHANNELS];
        if (sh > 0) {
            wp__ewa_sharp(&src->vplane[pl[k]], x[k], y[k], B->svd[0][i], B->svd[1][i],
                          B->svd[2][i], B->svd[3][i], B->hdr_floor, sh < 1 ? tmp : o);
            if (sh == 1)
                continue;
        }
        box_pixel(src, B, i, pl[k], x[k], y[k], o, ch, avx2);
        if (sh > 0)
            for (int c = 0; c < ch; c++)
                o[c] = sh * tmp[c] + (1 - sh) * o[c];
    }
}

FLATTEN static void pixels_c(const wp_source *src, batch *B, int i0, int m, const int *pl,
                     const double *x, const double *y, const unsigned char *ok,
                     float *out, ptrdiff_t ostep)
{
    switch (src->channels) {
    case 1: pixels(src, B, i0, m, pl, x, y, ok, out, ostep, 1, false); break;
    case 3: pixels(src, B, i0, m, pl, x, y, ok, out, ostep, 3, false); break;
    case 4: pixels(src, B, i0, m, pl, x, y, ok, out, ostep, 4, false); break;
    default: pixels(src, B, i0, m, pl, x, y, ok, out, ostep, src->channels, false); break;
    }
}

#if EWA_AVX2
AVX2 FLATTEN static void pixels_avx2(const wp_source *src, batch *B, int i0, int m,
                             const int *pl, const double *x, const double *y,
                             const unsigned char *ok, float *out, ptrdiff_t ostep)
{
    switch (src->channels) {
    case 1: pixels(src, B, i0, m, pl, x, y, ok, out, ostep, 1, true); break;
    case 2: pixels(src, B, i0, m, pl, x, y, ok, out, ostep, 2, true); break;
    case 3: pixels(src, B, i0, m, pl, x, y, ok, out, ostep, 3, true); break;
    default: pixels(src, B, i0, m, pl, x, y, ok, out, ostep, 4, true); break;
    }
}
#else
#define pixels_avx2 pixels_c
#endif

void wp__ewa_row(const wp_source *src, int n, const int *pl, const double *x,
                 const double *y, const double (*J)[2][2], const unsigned char *ok,
                 float *out, ptrdiff_t ostep)
{
    const wp__pyramid *pyr = src->pyramid;
    int ch = src->channels;
    if (!pyr) {
        for (int i = 0; i < n; i++)
            wp__filter_bilinear(&src->vplane[pl[i]], x[i], y[i], out + (ptrdiff_t)i * ostep);
        return;
    }
    batch B;
    B.hdr_floor = wp__ewa_sharp_floor(src);
    for (int i0 = 0; i0 < n; i0 += BATCH) {
        int m = n - i0 < BATCH ? n - i0 : BATCH;
        svd_rows(&B, m, J + i0);
        /* The second pass only where a level is blended in: for all
         * pixels in a loop that vectorises (the others' a copy of their
         * first), or for few of them alone. */
        int blended[BATCH], nb = 0, nbox = 0;
        for (int i = 0; i < m; i++) {
            int k = i0 + i;
            /* A pixel not read (ok[k] 0) may hold any plane number. */
            bool read = !ok || ok[k];
            B.fin[i] = read && isfinite(x[k]) && isfinite(y[k]) && B.svd[0][i] > 0;
            B.sharp[i] = B.fin[i] ? wp__ewa_sharp_share(B.svd[0][i], B.svd[1][i]) : 0;
            nbox += B.sharp[i] < 1;
        }
        /* A batch that sharp.c takes whole (most, at 1:1 and in
         * magnification) needs no levels, footprints or plans. */
        if (nbox > 0) {
            for (int i = 0; i < m; i++) {
                int k = i0 + i, L = level_of(B.minor[i], pyr->levels, &B.blend[i]);
                int pk = B.fin[i] ? pl[k] : 0;
                double xk = B.fin[i] ? x[k] : 0, yk = B.fin[i] ? y[k] : 0;
                pass(&B, src, 0, i, L, pk, xk, yk);
                if (B.blend[i] > 0) {
                    pass(&B, src, 1, i, L + 1, pk, xk, yk);
                    blended[nb++] = i;
                }
            }
            foot_rows0(&B, m);
            if (4 * nb > m) {
                for (int i = 0; i < m; i++)
                    if (!(B.blend[i] > 0))
                        pass_copy(&B, i);
                foot_rows1(&B, m);
            } else {
                for (int j = 0; j < nb; j++) {
                    int i = blended[j];
                    foot(&B, 1, i, &B.wf[1][0][i], &B.wn[1][0][i], BATCH);
                }
            }
        }
        if (use_avx2(ch))
            pixels_avx2(src, &B, i0, m, pl, x, y, ok, out, ostep);
        else
            pixels_c(src, &B, i0, m, pl, x, y, ok, out, ostep);
    }
}

void wp__filter_ewa(const wp_source *src, int plane, double x, double y,
                    const double J[2][2], float *out)
{
    if (!J) {
        wp__filter_bilinear(&src->vplane[plane], x, y, out);
        return;
    }
    double Jc[1][2][2];
    memcpy(Jc[0], J, sizeof Jc[0]);
    wp__ewa_row(src, 1, &plane, &x, &y, (const double(*)[2][2])Jc, NULL, out, 0);
}
