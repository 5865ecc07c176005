/* proj_persp.c — the pinhole (rectilinear) perspective camera: the
 * paper's backgrounds, a perspective frame of a distant world.
 *
 * The camera looks along +Z with its right −X and its up +Y (the frame of
 * the cube's +Z face, so a square 90° view is exactly that face). Pixel
 * (x, y) is the point u = (x − W/2)/f, v = (H/2 − y)/f of the image plane
 * at distance 1, with f = (W/2)/tan(hfov/2) pixels, and shows the
 * direction q/|q| of q = (−u, v, 1). Pixels are square: the vertical field
 * follows from the horizontal one and the frame's proportions, or the
 * other way round when only the vertical one is given.
 *
 * Parameters: param[0] horizontal field of view in degrees (≤ 0: from
 * param[1], else 90); param[1] vertical field of view in degrees (used
 * when param[0] ≤ 0). The frame is the whole projection: positions
 * outside it have no direction, and only directions in front of the
 * camera that land inside it have a position (its border is clamped, as
 * for a fisheye's rim).
 */
#include "wp_proj.h"

#include <math.h>

enum { HFOV = 0, VFOV = 1 };

static void default_size(int size, int *w, int *h)
{
    *w = size;
    *h = size;
}

/* The focal length in pixels. */
static double focal(const wp_proj *p)
{
    double h = p->param[HFOV], v = p->param[VFOV];
    if (h <= 0 && v > 0)
        return 0.5 * p->height / tan(v * M_PI / 360);
    if (h <= 0)
        h = 90;
    return 0.5 * p->width / tan(h * M_PI / 360);
}

static bool to_dir(const wp_proj *p, int plane, double x, double y,
                   double d[3], double J[3][2])
{
    (void)plane;
    if (!(x >= 0 && x <= p->width && y >= 0 && y <= p->height))
        return false;
    double f = focal(p);
    double q[3] = {-(x - 0.5 * p->width) / f, (0.5 * p->height - y) / f, 1};
    double inv = 1 / sqrt(q[0] * q[0] + q[1] * q[1] + 1);
    for (int i = 0; i < 3; i++)
        d[i] = q[i] * inv;
    if (J) {
        /* ∂d = (I − d dᵀ) ∂q / |q| with ∂q/∂x = (−1/f, 0, 0) and
         * ∂q/∂y = (0, −1/f, 0). */
        double s = inv / f;
        for (int i = 0; i < 3; i++) {
            J[i][0] = ((i == 0 ? -1 : 0) + d[i] * d[0]) * s;
            J[i][1] = ((i == 1 ? -1 : 0) + d[i] * d[1]) * s;
        }
    }
    return true;
}

static bool from_dir(const wp_proj *p, const double d[3], int *plane,
                     double *x, double *y, double J[2][3])
{
    if (!(d[2] > 0))
        return false;
    double f = focal(p), iz = 1 / d[2];
    double u = -d[0] * iz, v = d[1] * iz;
    *plane = 0;
    *x = 0.5 * p->width + f * u;
    *y = 0.5 * p->height - f * v;
    if (!(*x >= 0 && *x <= p->width && *y >= 0 && *y <= p->height))
        return false;
    if (J) {
        J[0][0] = -f * iz;
        J[0][1] = 0;
        J[0][2] = f * d[0] * iz * iz;
        J[1][0] = 0;
        J[1][1] = -f * iz;
        J[1][2] = f * d[1] * iz * iz;
    }
    return true;
}

const wp_proj_class wp_proj_persp = {
    .name = "persp",
    .description = "pinhole perspective camera looking along +Z (square 90°: the +Z face)",
    .planes = 1,
    .border = WP_BORDER_CLAMP,
    .solid_angle = 4 * M_PI / 6, /* a square 90° view */
    .default_size = default_size,
    .to_dir = to_dir,
    .from_dir = from_dir,
};
