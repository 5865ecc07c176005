/* proj_fisheye_equidistant.c — the equidistant (f-θ) fisheye lens: the distance from the
 * image circle's centre is proportional to the angle from the optical
 * axis, ρ = R·θ/θmax. Most sky cameras and dome masters are close to it.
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
    *dg = 1;
    return th;
}

static double ginv(const wp_proj *p, double u, double *dth)
{
    (void)p;
    *dth = 1;
    return u;
}

static const wp__lens lens = {g, ginv, 360, false, NULL};

const wp_proj_class wp_proj_equidistant = {
    .name = "equidistant",
    .description = "fisheye, equidistant (f-θ): radius ∝ angle from the axis",
    WP__LENS_CLASS_FIELDS(lens),
};
