/* proj_fisheye_polynomial.c — a calibrated fisheye lens: the distance
 * from the image circle's centre as a polynomial of the angle from the
 * optical axis, ρ = c1·θ + c2·θ² + … + cn·θⁿ (θ in radians, ρ in pixels),
 * as lens calibrations give it. The inverse is found by Newton's method
 * from the linear term's guess; wp_fisheye_set refuses a polynomial that
 * does not grow over the whole field, so the root is unique.
 *
 * Parameters (wp_fisheye.h): param[0], [1] centre x, y (pixels); [2] image
 * circle radius (pixels), used only without coefficients (≤ 0: centred,
 * half the shorter side); [3] field of view (degrees; ≤ 0: 180); [4]
 * north, the azimuth of the image's up direction (degrees); [5] the number
 * n of coefficients (0: the equidistant law, ρ ∝ θ); [6 … 5+n] c1 … cn.
 * The optical axis is the zenith (+Y); outside the circle, and beyond the
 * field, there is no direction.
 */
#include "proj/fisheye.h"

#include <math.h>

static double g(const wp_proj *p, double th, double *dg)
{
    int n = (int)p->param[WP_FISHEYE_NCOEF];
    if (n <= 0) {
        *dg = 1;
        return th;
    }
    const double *c = p->param + WP_FISHEYE_COEF;
    double v = 0, d = 0;
    for (int i = n; i >= 1; i--) { /* Horner on ρ/θ = c1 + c2 θ + … */
        d = d * th + v;
        v = v * th + c[i - 1];
    }
    /* ρ = θ·v(θ), ρ' = v + θ·v' */
    *dg = v + th * d;
    return th * v;
}

static double ginv(const wp_proj *p, double u, double *dth)
{
    if (!(u >= 0))
        return NAN;
    double dg, c1 = p->param[WP_FISHEYE_NCOEF] > 0 ? p->param[WP_FISHEYE_COEF] : 1;
    double th = c1 > 0 ? u / c1 : u;
    for (int it = 0; it < 50; it++) {
        double r = g(p, th, &dg) - u;
        if (!(dg > 0))
            return NAN;
        double step = r / dg;
        th -= step;
        if (th < 0)
            th = 0;
        if (fabs(step) < 1e-15 * (1 + th))
            break;
    }
    g(p, th, &dg);
    if (!(dg > 0))
        return NAN;
    *dth = 1 / dg;
    return th;
}

static const wp__lens lens = {g, ginv, 360, true, NULL};

const wp_proj_class wp_proj_polynomial = {
    .name = "polynomial",
    .description = "fisheye, calibrated: radius a polynomial of the angle (coefficients)",
    WP__LENS_CLASS_FIELDS(lens),
};
