/* proj_fisheye_stereographic.c — the stereographic fisheye lens: ρ = R·tan(θ/2)/tan(θmax/2),
 * conformal (shapes are kept locally); the field is below 360°.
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
    double c = cos(0.5 * th);
    *dg = 0.5 / (c * c);
    return tan(0.5 * th);
}

static double ginv(const wp_proj *p, double u, double *dth)
{
    (void)p;
    if (!(u >= 0))
        return NAN;
    *dth = 2 / (1 + u * u);
    return 2 * atan(u);
}

static const wp__lens lens = {g, ginv, 359, false, NULL};

const wp_proj_class wp_proj_stereographic = {
    .name = "stereographic",
    .description = "fisheye, stereographic: radius ∝ tan(θ/2), conformal",
    WP__LENS_CLASS_FIELDS(lens),
};
