/* proj_latlong.c — the latitude-longitude map (OpenEXR's ENVMAP_LATLONG).
 *
 * x ∈ [0, W) runs from longitude +π to −π, y ∈ [0, H) from latitude +π/2
 * to −π/2 (area convention: the first pixel centre is half a pixel in).
 * Positions beyond the edges continue the map: past the left or right edge
 * around the seam, past the top or bottom edge over the pole (cos lat
 * becomes negative, which lands on the meridian opposite), which is what
 * fills a latlong's borders without a special case.
 *
 * The row forms serve the engine's inner loop: along a row the latitude
 * is fixed, and the longitude's sine and cosine step by a rotation, exact
 * again every ROW_RESTART pixels (the drift in between is ~1e-15); the
 * inverse uses the branch-free arctangent of fastmath.h. The scalar forms
 * share the rows' loops (with one element; to_dir with libm's sine and
 * cosine), Jacobians included.
 */
#include "core/fastmath.h"
#include "wp_proj.h"

#include <string.h>

static void default_size(int size, int *w, int *h)
{
    *w = 2 * size;
    *h = size;
}

#define ROW_RESTART 32

/* The row's directions from the longitudes' sines and cosines (in dx and
 * dz on entry), and with jac their Jacobians ∂dir/∂(x, y), one array per
 * entry so that it vectorises. */
static inline void dirs_row(const wp_proj *p, double sp, double cp, int n,
                            double *restrict dx, double *restrict dy,
                            double *restrict dz, bool jac, double *restrict jx0, double *restrict jx1,
                            double *restrict jx2, double *restrict jy0,
                            double *restrict jy1, double *restrict jy2)
{
    double dlon = -2.0 * M_PI / p->width, dlat = -M_PI / p->height;
    for (int i = 0; i < n; i++) {
        double sl = dx[i], cl = dz[i];
        dx[i] = sl * cp;
        dy[i] = sp;
        dz[i] = cl * cp;
        if (!jac)
            continue;
        jx0[i] = cl * cp * dlon;
        jx1[i] = 0;
        jx2[i] = -sl * cp * dlon;
        jy0[i] = -sl * sp * dlat;
        jy1[i] = cp * dlat;
        jy2[i] = -cl * sp * dlat;
    }
}

static bool to_dir(const wp_proj *p, int plane, double x, double y,
                   double d[3], double J[3][2])
{
    (void)plane;
    double lon = M_PI * (1.0 - 2.0 * x / p->width);
    double lat = M_PI * (0.5 - y / p->height);
    double sp = sin(lat), cp = cos(lat);
    d[0] = sin(lon);
    d[2] = cos(lon);
    if (J)
        dirs_row(p, sp, cp, 1, &d[0], &d[1], &d[2], true, &J[0][0], &J[1][0], &J[2][0],
                 &J[0][1], &J[1][1], &J[2][1]);
    else
        dirs_row(p, sp, cp, 1, &d[0], &d[1], &d[2], false, NULL, NULL, NULL, NULL, NULL,
                 NULL);
    return true;
}

WP__ROW_CLONES static void to_dir_row(const wp_proj *p, int plane, double x0, double step,
                       double y, int n, double *dx, double *dy, double *dz,
                       unsigned char *valid, const wp_jac_row *J)
{
    (void)plane;
    double lat = M_PI * (0.5 - y / p->height);
    double sp = sin(lat), cp = cos(lat);
    double k = -2.0 * M_PI / p->width, dl = k * step;
    double sd = sin(dl), cd = cos(dl);
    for (int i0 = 0; i0 < n; i0 += ROW_RESTART) {
        double lon = M_PI + k * (x0 + i0 * step);
        double sl = sin(lon), cl = cos(lon);
        int i1 = i0 + ROW_RESTART < n ? i0 + ROW_RESTART : n;
        for (int i = i0; i < i1; i++) {
            dx[i] = sl;
            dz[i] = cl;
            double s2 = sl * cd + cl * sd;
            cl = cl * cd - sl * sd;
            sl = s2;
        }
    }
    if (J)
        dirs_row(p, sp, cp, n, dx, dy, dz, true, J->v[0][0], J->v[0][1],
                 J->v[0][2], J->v[1][0], J->v[1][1], J->v[1][2]);
    else
        dirs_row(p, sp, cp, n, dx, dy, dz, false, NULL, NULL, NULL, NULL, NULL,
                 NULL);
    memset(valid, 1, (size_t)(n > 0 ? n : 0)); /* apart: see positions_row */
}

/* The position of a direction; the core of from_dir and from_dir_row. */
static inline void position(double w, double h, double d0, double d1, double d2,
                            double *x, double *y)
{
    double r = sqrt(d0 * d0 + d2 * d2);
    double lon = wp__atan2(d0, d2);
    lon = r > 0 ? lon : 0; /* any would do at a pole; this is +0 */
    double lat = wp__atan2(d1, r);
    double px = 0.5 * w * (1.0 - lon * (1 / M_PI));
    *x = px >= w ? px - w : px; /* lon = −π exactly: the left edge's column */
    *y = h * (0.5 - lat * (1 / M_PI));
}

/* A row of positions, and with jac their Jacobians ∂(x, y)/∂dir in the
 * same loop, one array per entry so that it vectorises. Near the poles the
 * longitude derivative grows without bound; bound it at a tenth of a
 * pixel's latitude so footprints stay finite (they then cover the whole
 * polar row, as they should). */
static inline void positions_row(double w, double h, int n, const double *restrict dx,
                                 const double *restrict dy, const double *restrict dz,
                                 double *restrict x, double *restrict y, bool jac,
                                 double *restrict jx0, double *restrict jx1,
                                 double *restrict jx2, double *restrict jy0,
                                 double *restrict jy1, double *restrict jy2)
{
    double gx = -0.5 * w / M_PI, gy = -h / M_PI;
    for (int i = 0; i < n; i++) {
        double d0 = dx[i], d1 = dy[i], d2 = dz[i];
        double px, py;
        position(w, h, d0, d1, d2, &px, &py);
        x[i] = px;
        y[i] = py;
        if (!jac)
            continue;
        double r2 = d0 * d0 + d2 * d2;
        double r = sqrt(r2);
        double n2 = r2 + d1 * d1;
        double lo = sqrt(n2) * M_PI / (10.0 * h);
        double rr = r > lo ? r : lo; /* fmax, but inline */
        double kx = gx / (rr * rr), ky = gy / (rr * n2);
        jx0[i] = kx * d2;
        jx1[i] = 0;
        jx2[i] = -kx * d0;
        jy0[i] = -ky * d0 * d1;
        jy1[i] = gy * (r / n2);
        jy2[i] = -ky * d2 * d1;
    }
}

WP__ROW_CLONES static void from_dir_row(const wp_proj *p, int n, const double *dx,
                         const double *dy, const double *dz, int *plane,
                         double *x, double *y, unsigned char *valid,
                         const wp_jac_row *J)
{
    if (n <= 0)
        return;
    double w = p->width, h = p->height;
    if (J)
        positions_row(w, h, n, dx, dy, dz, x, y, true, J->v[0][0], J->v[0][1],
                      J->v[0][2], J->v[1][0], J->v[1][1], J->v[1][2]);
    else
        positions_row(w, h, n, dx, dy, dz, x, y, false, NULL, NULL, NULL, NULL, NULL,
                      NULL);
    memset(plane, 0, sizeof(int) * (size_t)n);
    memset(valid, 1, (size_t)n);
}

static bool from_dir(const wp_proj *p, const double d[3], int *plane,
                     double *x, double *y, double J[2][3])
{
    *plane = 0;
    if (J)
        positions_row(p->width, p->height, 1, &d[0], &d[1], &d[2], x, y, true,
                      &J[0][0], &J[0][1], &J[0][2], &J[1][0], &J[1][1], &J[1][2]);
    else
        positions_row(p->width, p->height, 1, &d[0], &d[1], &d[2], x, y, false, NULL,
                      NULL, NULL, NULL, NULL, NULL);
    return true;
}

const wp_proj_class wp_proj_latlong = {
    .name = "latlong",
    .description = "latitude-longitude (equirectangular) map, 2:1",
    .planes = 1,
    .border = WP_BORDER_WRAP_POLES,
    .default_size = default_size,
    .to_dir = to_dir,
    .from_dir = from_dir,
    .to_dir_row = to_dir_row,
    .from_dir_row = from_dir_row,
};
