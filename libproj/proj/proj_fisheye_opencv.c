/* proj_fisheye_opencv.c — OpenCV's fisheye camera model (cv::fisheye,
 * Kannala & Brandt, "A generic camera model and calibration method for
 * conventional, wide-angle, and fish-eye lenses", IEEE PAMI 2006): a
 * point at angle θ from the optical axis lands at
 *
 *     θd = θ · (1 + k1·θ² + k2·θ⁴ + k3·θ⁶ + k4·θ⁸)
 *     u  = fx · (x' + α·y') + cx,   v = fy · y' + cy
 *
 * where (x', y') = θd · (the point's direction across the image, x right
 * and y down) and α is the skew, K's [0][1] / fx. So the law is radial in
 * the plane scaled by fx, ρ = fx · θd(θ), and K's aspect and skew are the
 * affine part (fisheye.h): the pixel offset (u − cx, cy − v) is
 * M·(a, b) with M = [[1, −α], [0, fy/fx]]. OpenCV's pixel coordinates put
 * pixel centres on integers, ours at i + ½: the centre here is OpenCV's
 * cx + ½, cy + ½ (the lens file reader converts). The model projects
 * only points in front of the camera (θ = atan r), so the field is at
 * most 180°. The inverse of θd is Newton's from θ = θd.
 *
 * Without coefficients (count 0) the law is the equidistant one, as for
 * the polynomial lens. Parameters (wp_fisheye.h): [0], [1] centre x, y (pixels, ours); [3]
 * field of view (degrees; ≤ 0: 180); [4] north; [5] the count 7; [6] fx,
 * [7 … 10] k1 … k4, [11] fy, [12] K's [0][1] (the skew times fx).
 */
#include "proj/fisheye.h"

#include <math.h>

static double g(const wp_proj *p, double th, double *dg)
{
    if (p->param[WP_FISHEYE_NCOEF] <= 0) { /* no calibration: ρ ∝ θ */
        *dg = 1;
        return th;
    }
    const double *c = p->param + WP_FISHEYE_COEF;
    double t2 = th * th;
    double poly = 1 + t2 * (c[1] + t2 * (c[2] + t2 * (c[3] + t2 * c[4])));
    double dpoly = 1 + t2 * (3 * c[1] + t2 * (5 * c[2] + t2 * (7 * c[3] + t2 * 9 * c[4])));
    *dg = c[0] * dpoly;
    return c[0] * th * poly;
}

static double ginv(const wp_proj *p, double u, double *dth)
{
    if (p->param[WP_FISHEYE_NCOEF] <= 0) {
        *dth = 1;
        return u >= 0 ? u : NAN;
    }
    double fx = p->param[WP_FISHEYE_COEF];
    if (!(u >= 0) || !(fx > 0))
        return NAN;
    double dg, th = u / fx;
    for (int it = 0; it < 50; it++) {
        double r = g(p, th, &dg) - u;
        if (!(dg > 0))
            return NAN;
        double step = r / dg;
        th = fmax(th - step, 0);
        if (fabs(step) < 1e-15 * (1 + th))
            break;
    }
    g(p, th, &dg);
    if (!(dg > 0))
        return NAN;
    *dth = 1 / dg;
    return th;
}

static void affine(const wp_proj *p, double M[2][2])
{
    if (p->param[WP_FISHEYE_NCOEF] <= 0)
        return;
    const double *c = p->param + WP_FISHEYE_COEF;
    double fx = c[0], fy = c[5] > 0 ? c[5] : fx;
    M[0][0] = 1, M[0][1] = -c[6] / fx;
    M[1][0] = 0, M[1][1] = fy / fx;
}

static const wp__lens lens = {g, ginv, 180, true, affine};

const wp_proj_class wp_proj_opencv_fisheye = {
    .name = "opencv-fisheye",
    .description = "fisheye, OpenCV's model (Kannala-Brandt): camera matrix K, k1 ... k4",
    WP__LENS_CLASS_FIELDS(lens),
};
