/* proj_fisheye_equisolid.c — the equisolid-angle fisheye lens: ρ = R·sin(θ/2)/sin(θmax/2),
 * so equal solid angles cover equal image areas (many photographic
 * fisheyes).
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
    *dg = 0.5 * cos(0.5 * th);
    return sin(0.5 * th);
}

static double ginv(const wp_proj *p, double u, double *dth)
{
    (void)p;
    if (!(u >= 0 && u <= 1))
        return NAN;
    *dth = 2 / sqrt(fmax(1e-300, 1 - u * u));
    return 2 * asin(u);
}

static const wp__lens lens = {g, ginv, 360, false, NULL};

const wp_proj_class wp_proj_equisolid = {
    .name = "equisolid",
    .description = "fisheye, equisolid angle: radius ∝ sin(θ/2), equal areas",
    WP__LENS_CLASS_FIELDS(lens),
};
