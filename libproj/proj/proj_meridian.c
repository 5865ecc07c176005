/* proj_meridian.c — the sky's north–south meridian, a keogram's column:
 * the upper hemisphere as a transverse latitude-longitude map whose axis
 * is east–west.
 *
 * y ∈ [0, H) runs along the meridian from the north horizon (top) through
 * the zenith to the south horizon (bottom), x ∈ [0, W) across it with
 * square pixels, west (+X) on the right, as the sky photograph shows it
 * with north up (east on the left):
 *
 *     a = π · (½ − y/H)   (the angle from the zenith toward north)
 *     b = π · (x − W/2) / H   (toward west)
 *     dir = (sin b, cos b · cos a, cos b · sin a)
 *
 * A keogram is made of one-pixel-wide (or a few pixels') renders of it,
 * side by side in time; W = H is the whole hemisphere. Directions below
 * the horizon, or beyond the plane's sides, have no position.
 */
#include "wp_proj.h"

#include <math.h>

static void default_size(int size, int *w, int *h)
{
    *w = size;
    *h = size;
}

static bool to_dir(const wp_proj *p, int plane, double x, double y, double d[3],
                   double J[3][2])
{
    (void)plane;
    double k = M_PI / p->height;
    double a = M_PI * (0.5 - y / p->height), b = k * (x - 0.5 * p->width);
    double sa = sin(a), ca = cos(a), sb = sin(b), cb = cos(b);
    d[0] = sb;
    d[1] = cb * ca;
    d[2] = cb * sa;
    if (J) {
        /* ∂/∂x = k ∂/∂b, ∂/∂y = −k ∂/∂a. */
        J[0][0] = k * cb, J[1][0] = -k * sb * ca, J[2][0] = -k * sb * sa;
        J[0][1] = 0, J[1][1] = k * cb * sa, J[2][1] = -k * cb * ca;
    }
    return y >= 0 && y <= p->height && fabs(b) <= M_PI_2;
}

static bool from_dir(const wp_proj *p, const double d[3], int *plane, double *x,
                     double *y, double J[2][3])
{
    *plane = 0;
    double r2 = d[1] * d[1] + d[2] * d[2], r = sqrt(r2), n2 = r2 + d[0] * d[0];
    if (!(n2 > 0) || d[1] < 0)
        return false;
    double k = p->height / M_PI;
    double a = r > 0 ? atan2(d[2], d[1]) : 0, b = atan2(d[0], r);
    *x = 0.5 * p->width + k * b;
    *y = p->height * (0.5 - a / M_PI);
    if (J) {
        /* ∂a/∂d = (0, −dz, dy)/r², r bounded below (a millionth of a
         * pixel's angle) at ±X, where a is undefined; ∂b/∂d = (r, −dx·dy/r,
         * −dx·dz/r)/|d|², bounded there (dy/r, dz/r are cos a, sin a). */
        double rr = fmax(r, sqrt(n2) * M_PI / (1e6 * p->height));
        double ca = r > 0 ? d[1] / r : 1, sa = r > 0 ? d[2] / r : 0;
        J[0][0] = k * r / n2;
        J[0][1] = -k * d[0] * ca / n2;
        J[0][2] = -k * d[0] * sa / n2;
        J[1][0] = 0;
        J[1][1] = k * d[2] / (rr * rr);
        J[1][2] = -k * d[1] / (rr * rr);
    }
    return *x >= 0 && *x <= p->width;
}

const wp_proj_class wp_proj_meridian = {
    .name = "meridian",
    .description = "the north-south meridian across the zenith (a keogram's column)",
    .planes = 1,
    .border = WP_BORDER_CLAMP,
    .solid_angle = 2 * M_PI, /* W = H: the upper hemisphere */
    .default_size = default_size,
    .to_dir = to_dir,
    .from_dir = from_dir,
};
