/* proj_fisheye_orthographic.c — the orthographic fisheye lens: ρ = R·sin θ/sin θmax, a
 * hemisphere seen from far away; the field is at most 180°.
 *
 * Parameters (wp_fisheye.h): param[0], [1] centre x, y (pixels); [2] image
 * circle radius (pixels; ≤ 0: centred, half the shorter side); [3] field
 * of view (degrees; ≤ 0: 180); [4] north, the azimuth of the image's up
 * direction (degrees). The optical axis is the zenith (+Y); outside the
 * circle, and beyond the field, there is no direction.
 */
#include "proj/fisheye.h"

#include <math.h>

static double g(const wp_proj *p, double th, double *dg)
{
    (void)p;
    *dg = cos(th);
    return sin(th);
}

static double ginv(const wp_proj *p, double u, double *dth)
{
    (void)p;
    if (!(u >= 0 && u <= 1))
        return NAN;
    *dth = 1 / sqrt(fmax(1e-300, 1 - u * u));
    return asin(u);
}

static const wp__lens lens = {g, ginv, 180, false, NULL};

const wp_proj_class wp_proj_orthographic = {
    .name = "orthographic",
    .description = "fisheye, orthographic: radius ∝ sin θ (at most 180°)",
    WP__LENS_CLASS_FIELDS(lens),
};
