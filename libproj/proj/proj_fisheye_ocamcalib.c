/* proj_fisheye_ocamcalib.c — Scaramuzza's omnidirectional camera model
 * (OCamCalib: Scaramuzza, Martinelli & Siegwart, "A Toolbox for Easily
 * Calibrating Omnidirectional Cameras", IROS 2006), as its
 * calib_results.txt gives it: the direct polynomial pol (a0, a1, … with
 * a1 = 0), the centre (xc, yc) as row and column from 0, and the affine
 * terms c, d, e.
 *
 * A pixel (row, col) is first taken back through the affine part,
 * [row − xc; col − yc] = [c d; e 1]·[x; y], then the point (x, y, pol(ρ))
 * with ρ = √(x² + y²) is its direction in the camera's frame, whose
 * optical axis is −z (pol is negative near the centre). So the law is
 * radial: the angle from the axis is θ = atan2(ρ, −pol(ρ)), and the
 * inverse ρ(θ) is Newton's on it (calib_results.txt's inverse polynomial
 * is only an approximation of it, not needed). The frame x down (rows),
 * y right (columns), z out of the image is a rotation of ours, never a
 * mirror: our plane (a right, b up) is (y, −x), and the pixel offset
 * (col − yc, xc − row) is M·(a, b) with M = [[1, −e], [−d, c]]. Centres:
 * OCamCalib counts pixel centres from 0, ours at i + ½, so the centre
 * here is (yc + ½, xc + ½) (the lens file reader converts).
 *
 * Without coefficients (count 0) the law is the equidistant one, as for
 * the polynomial lens. Parameters (wp_fisheye.h): [0], [1] centre x, y (pixels, ours); [3]
 * field of view (degrees; ≤ 0: 180); [4] north; [5] the count 8; [6 … 10]
 * a0 … a4 (unused ones 0), [11] c, [12] d, [13] e.
 */
#include "proj/fisheye.h"

#include <math.h>

static double pol(const wp_proj *p, double r, double *d)
{
    const double *a = p->param + WP_FISHEYE_COEF;
    double v = 0, dv = 0;
    for (int i = 4; i >= 0; i--) {
        dv = dv * r + v;
        v = v * r + a[i];
    }
    *d = dv;
    return v;
}

/* θ(ρ) = atan2(ρ, −pol(ρ)) and its derivative. */
static double angle(const wp_proj *p, double r, double *dth)
{
    double dP, P = -pol(p, r, &dP);
    dP = -dP;
    *dth = (P - r * dP) / (r * r + P * P);
    return atan2(r, P);
}

static double ginv(const wp_proj *p, double u, double *dth)
{
    if (p->param[WP_FISHEYE_NCOEF] <= 0) {
        *dth = 1;
        return u >= 0 ? u : NAN;
    }
    if (!(u >= 0))
        return NAN;
    double th = angle(p, u, dth);
    return *dth > 0 ? th : NAN;
}

static double g(const wp_proj *p, double th, double *dg)
{
    if (p->param[WP_FISHEYE_NCOEF] <= 0) { /* no calibration: ρ ∝ θ */
        *dg = 1;
        return th;
    }
    double dth, a0 = -p->param[WP_FISHEYE_COEF];
    double r = a0 > 0 ? a0 * tan(fmin(th, 1.5)) : th; /* the pinhole's guess */
    if (!(r >= 0))
        r = 0;
    for (int it = 0; it < 60; it++) {
        double e = angle(p, r, &dth) - th;
        if (!(dth > 0))
            break;
        double step = e / dth;
        r = fmax(r - step, 0);
        if (fabs(step) < 1e-12 * (1 + r))
            break;
    }
    angle(p, r, &dth);
    *dg = dth > 0 ? 1 / dth : 0;
    return r;
}

static void affine(const wp_proj *p, double M[2][2])
{
    if (p->param[WP_FISHEYE_NCOEF] <= 0)
        return;
    const double *a = p->param + WP_FISHEYE_COEF;
    double c = a[5] != 0 ? a[5] : 1;
    M[0][0] = 1, M[0][1] = -a[7];
    M[1][0] = -a[6], M[1][1] = c;
}

static const wp__lens lens = {g, ginv, 360, true, affine};

const wp_proj_class wp_proj_ocamcalib = {
    .name = "ocamcalib",
    .description = "fisheye, Scaramuzza's OCamCalib model: polynomial, centre, affine c d e",
    WP__LENS_CLASS_FIELDS(lens),
};
