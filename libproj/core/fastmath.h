/* fastmath.h — PRIVATE to libproj: arctangent without libm, for the
 * projections' inner loops.
 *
 * wp__atan2 is branch-free, so a loop over a row of directions vectorises.
 * atan(a) on [0, 1] is a·P(a²) with P of degree 9, fitted to the smallest
 * largest absolute error (iteratively reweighted least squares on Chebyshev
 * nodes): under 1e-9 rad, a hundred-thousandth of a texel of a 65536-wide
 * latitude-longitude map (test_proj checks it against libm over the whole
 * range). Octants come from the operands' magnitudes and signs, as atan2
 * defines them: wp__atan2(±0, x < 0) = ±π, wp__atan2(y, 0) = ±π/2.
 */
#ifndef WP_FASTMATH_H
#define WP_FASTMATH_H

#include <float.h>
#include <math.h>

static inline double wp__atan2(double y, double x)
{
    double ax = fabs(x), ay = fabs(y);
    double mx = ax > ay ? ax : ay, mn = ax > ay ? ay : ax;
    double a = mn / (mx > DBL_MIN ? mx : DBL_MIN); /* 0 for (0, 0) */
    double t = a * a;
    double p = -0.001486888383442296;
    p = p * t + 0.009461323613268431;
    p = p * t - 0.02827953868890488;
    p = p * t + 0.05479777485561093;
    p = p * t - 0.08198825819159786;
    p = p * t + 0.10872152943800464;
    p = p * t - 0.1424587403668435;
    p = p * t + 0.1999626912050058;
    p = p * t - 0.33333170992698186;
    p = p * t + 0.9999999790570894;
    double r = a * p;
    r = ay > ax ? M_PI_2 - r : r;
    r = copysign(1.0, x) < 0 ? M_PI - r : r; /* signbit, vectorisable */
    return copysign(r, y);
}

/* Row loops that vectorise get a second, AVX2 copy (four doubles a
 * vector instead of two), picked once at load time where the processor
 * has it; the results are the same to rounding. */
/* floor and ceil for values well inside the int range (positions clamped
 * to a padded plane), without the library's calls. */
static inline int wp__ifloor(double v)
{
    int i = (int)v;
    return i - (v < i);
}
static inline int wp__iceil(double v)
{
    int i = (int)v;
    return i + (v > i);
}

#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && defined(__linux__)
#define WP__ROW_CLONES __attribute__((target_clones("avx2", "default")))
#else
#define WP__ROW_CLONES
#endif

#endif
