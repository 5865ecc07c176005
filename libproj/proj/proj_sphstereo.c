/* proj_sphstereo.c — the stereographic projection of the whole sphere, as
 * FFmpeg v360's `sg` draws it: from the point behind (−Z) onto the plane
 * through the centre, so the front (+Z) is the image's centre, −X its
 * right and +Y its top, the back at infinity. Conformal: shapes are kept,
 * sizes grow outward. Pitched down a quarter turn (--rotate 0,-90,0) it
 * is the "little planet": the nadir at the centre, the sky around it.
 *
 * With (u, v) = T·(2x/W − 1, 1 − 2y/H), r² = u² + v² and T = tan(fov/4)
 * (the frame's half width reaches fov/2 from the centre):
 *
 *     d = (−2u, 2v, 1 − r²) / (1 + r²),  u = −d_x/(1 + d_z), v = d_y/(1 + d_z)
 *
 * param[0]: the field of view across the frame in degrees (≤ 0: 180,
 * the frame's edges 90° from the centre; a little planet wants 300 or
 * so). Positions outside the frame,
 * and the point behind, have no direction or position; the solid angle
 * given is the default frame's (4/(1 + r²)² integrated over the square).
 */
#include "wp_proj.h"

#include <math.h>

static void default_size(int size, int *w, int *h)
{
    *w = size;
    *h = size;
}

static double half_width(const wp_proj *p)
{
    double fov = p->param[0] > 0 ? p->param[0] : 180;
    return tan(fmin(fov, 359) * M_PI / 720);
}

static bool to_dir(const wp_proj *p, int plane, double x, double y, double d[3],
                   double J[3][2])
{
    (void)plane;
    if (!(x >= 0 && x <= p->width && y >= 0 && y <= p->height))
        return false;
    double T = half_width(p), u = T * (2 * x / p->width - 1), v = T * (1 - 2 * y / p->height);
    double r2 = u * u + v * v, D = 1 + r2;
    d[0] = -2 * u / D;
    d[1] = 2 * v / D;
    d[2] = (1 - r2) / D;
    if (J) {
        double D2 = D * D, kx = 2 * T / p->width, ky = -2 * T / p->height;
        J[0][0] = (-2 * D + 4 * u * u) / D2 * kx;
        J[1][0] = -4 * u * v / D2 * kx;
        J[2][0] = -4 * u / D2 * kx;
        J[0][1] = 4 * u * v / D2 * ky;
        J[1][1] = (2 * D - 4 * v * v) / D2 * ky;
        J[2][1] = -4 * v / D2 * ky;
    }
    return true;
}

static bool from_dir(const wp_proj *p, const double d[3], int *plane, double *x,
                     double *y, double J[2][3])
{
    double len = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    if (!(len > 0))
        return false;
    double n[3] = {d[0] / len, d[1] / len, d[2] / len}, m = 1 + n[2];
    if (!(m > 1e-12))
        return false;
    double T = half_width(p), u = -n[0] / m, v = n[1] / m;
    *plane = 0;
    *x = 0.5 * p->width * (u / T + 1);
    *y = 0.5 * p->height * (1 - v / T);
    if (!(*x >= 0 && *x <= p->width && *y >= 0 && *y <= p->height))
        return false;
    if (J) {
        /* ∂(u, v)/∂n, then through n = d/|d|: (I − n nᵀ)/|d|. */
        double gu[3] = {-1 / m, 0, n[0] / (m * m)}, gv[3] = {0, 1 / m, -n[1] / (m * m)};
        double pu = gu[0] * n[0] + gu[2] * n[2], pv = gv[1] * n[1] + gv[2] * n[2];
        double kx = 0.5 * p->width / T, ky = -0.5 * p->height / T;
        for (int i = 0; i < 3; i++) {
            J[0][i] = kx * (gu[i] - pu * n[i]) / len;
            J[1][i] = ky * (gv[i] - pv * n[i]) / len;
        }
    }
    return true;
}

const wp_proj_class wp_proj_sphstereo = {
    .name = "sphstereo",
    .description = "stereographic whole-sphere map, front at the centre (little planet pitched down)",
    .planes = 1,
    .border = WP_BORDER_CLAMP,
    .solid_angle = 4 * M_PI * 0.55412642854, /* the default 180° frame */
    .default_size = default_size,
    .to_dir = to_dir,
    .from_dir = from_dir,
};
