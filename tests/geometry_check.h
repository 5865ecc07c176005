/* geometry_check.h — PRIVATE to tests/: how the geometry tests judge a
 * direction-encoded map, shared by test_resample.c and test_ewa.c.
 */
#ifndef WP_TESTS_GEOMETRY_CHECK_H
#define WP_TESTS_GEOMETRY_CHECK_H

#include <math.h>
#include <stdbool.h>

#include "wp_proj.h"

/* Whether an input covers d with room for a filter: the half cube and the
 * fisheyes cover part of the sphere, and within a couple of pixels of
 * their edge (the horizon, the image circle) there is nothing to
 * interpolate with; maps whose one plane holds pieces that do not touch
 * on the sphere where they touch in the image (EAC's two rows, the
 * octahedral map's folds, a dual fisheye's two circles, the sinusoidal
 * and Hammer maps' outlines) have seams inside the plane that the
 * interpolating filters read across (their margins, where the format has
 * them, are 2 pixels): there the neighbours' directions jump. Nor where
 * the map's scale changes by more than a tenth within 2 pixels (a fold's
 * kink, Mercator's last rows, a paraboloid's rim): the tolerances are for
 * interpolating a smooth field. */
static inline bool covered(const wp_proj *in, const double d[3])
{
    double x, y, e[3], c[3], J[3][2];
    int pl;
    if (!wp_proj_from_dir(in, d, &pl, &x, &y, NULL))
        return false;
    if (in->cls->solid_angle <= 0 && in->cls->border != WP_BORDER_CLAMP)
        return true;
    if (!wp_proj_to_dir(in, pl, x, y, c, J))
        return false;
    double step = 0;
    for (int k = 0; k < 2; k++)
        step = fmax(step, sqrt(J[0][k] * J[0][k] + J[1][k] * J[1][k] + J[2][k] * J[2][k]));
    for (int k = 0; k < 4; k++) {
        double K[3][2], s2 = 0;
        if (!wp_proj_to_dir(in, pl, x + (k & 1 ? 2 : -2), y + (k & 2 ? 2 : -2), e, K))
            return false;
        for (int a = 0; a < 2; a++)
            s2 = fmax(s2, sqrt(K[0][a] * K[0][a] + K[1][a] * K[1][a] + K[2][a] * K[2][a]));
        if (fabs(s2 / step - 1) > 0.1)
            return false;
        double g = sqrt((c[0] - e[0]) * (c[0] - e[0]) + (c[1] - e[1]) * (c[1] - e[1]) +
                        (c[2] - e[2]) * (c[2] - e[2]));
        if (g > 8 * step) /* 2√2 pixels away: a jump, not the map's own stretch */
            return false;
    }
    return true;
}

/* The angular spacing of an input's pixels near direction d, in radians:
 * errors are judged in input pixels where they happen. */
static inline double input_px(const wp_proj *in, const double d[3])
{
    const wp_proj_class *c = in->cls;
    double w = in->width, h = in->height;
    double cl = sqrt(fmax(0.0, 1 - d[1] * d[1]));
    if (c == &wp_proj_latlong)
        return M_PI / h;
    if (c == &wp_proj_equalarea)
        return fmax(2 * M_PI / w * cl, fmin(2 / (h * fmax(cl, 1e-9)), 2 / sqrt(h)));
    if (c == &wp_proj_cube)
        return 2 / w;
    if (c == &wp_proj_angular)
        return 2 * M_PI / w;
    if (c != &wp_proj_mirrorball) {
        /* Any other projection (half cube, fisheyes): the coarser spacing
         * of its pixels at d, from from_dir's Jacobian (1/σ_min). */
        double x, y, K[2][3];
        int pl;
        if (!wp_proj_from_dir(in, d, &pl, &x, &y, K))
            return 1;
        double a = 0, b = 0, e = 0;
        for (int k = 0; k < 3; k++) {
            a += K[0][k] * K[0][k];
            b += K[0][k] * K[1][k];
            e += K[1][k] * K[1][k];
        }
        double lmin = 0.5 * (a + e) - sqrt(0.25 * (a - e) * (a - e) + b * b);
        return 1 / sqrt(fmax(lmin, 1e-18));
    }
    /* mirror ball: dθ/dr = 2 / cos(θ/2), with cos²(θ/2) = (1 + cos θ)/2 */
    return 2 / (0.5 * w * sqrt(fmax(1e-9, 0.5 * (1 + d[2]))));
}

#endif
