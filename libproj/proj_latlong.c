/* proj_latlong.c — the latitude-longitude map (OpenEXR's ENVMAP_LATLONG).
 *
 * x ∈ [0, W) runs from longitude +π to −π, y ∈ [0, H) from latitude +π/2
 * to −π/2 (area convention: the first pixel centre is half a pixel in).
 * Positions beyond the edges continue the map: past the left or right edge
 * around the seam, past the top or bottom edge over the pole (cos lat
 * becomes negative, which lands on the meridian opposite), which is what
 * fills a latlong's borders without a special case.
 */
#include "wp_proj.h"

#include <math.h>

static void default_size(int size, int *w, int *h)
{
    *w = 2 * size;
    *h = size;
}

static bool to_dir(const wp_proj *p, int plane, double x, double y,
                   double d[3], double J[3][2])
{
    (void)plane;
    double lon = M_PI * (1.0 - 2.0 * x / p->width);
    double lat = M_PI * (0.5 - y / p->height);
    double sl = sin(lon), cl = cos(lon), sp = sin(lat), cp = cos(lat);
    d[0] = sl * cp;
    d[1] = sp;
    d[2] = cl * cp;
    if (J) {
        double dlon = -2.0 * M_PI / p->width, dlat = -M_PI / p->height;
        J[0][0] = cl * cp * dlon;
        J[1][0] = 0;
        J[2][0] = -sl * cp * dlon;
        J[0][1] = -sl * sp * dlat;
        J[1][1] = cp * dlat;
        J[2][1] = -cl * sp * dlat;
    }
    return true;
}

static bool from_dir(const wp_proj *p, const double d[3], int *plane,
                     double *x, double *y, double J[2][3])
{
    double r2 = d[0] * d[0] + d[2] * d[2];
    double r = sqrt(r2);
    double lon = (r2 == 0) ? 0 : atan2(d[0], d[2]);
    double lat = atan2(d[1], r);
    *plane = 0;
    *x = 0.5 * p->width * (1.0 - lon / M_PI);
    *y = p->height * (0.5 - lat / M_PI);
    if (*x >= p->width) /* lon = −π exactly: the left edge's column */
        *x -= p->width;
    if (J) {
        /* Near the poles the longitude derivative grows without bound;
         * bound it at a tenth of a pixel's latitude so footprints stay
         * finite (they then cover the whole polar row, as they should). */
        double n2 = r2 + d[1] * d[1];
        double rr = fmax(r, sqrt(n2) * M_PI / (10.0 * p->height));
        double gx = -0.5 * p->width / M_PI, gy = -p->height / M_PI;
        J[0][0] = gx * d[2] / (rr * rr);
        J[0][1] = 0;
        J[0][2] = gx * -d[0] / (rr * rr);
        J[1][0] = gy * (-d[0] * d[1] / (rr * n2));
        J[1][1] = gy * (r / n2);
        J[1][2] = gy * (-d[2] * d[1] / (rr * n2));
    }
    return true;
}

const wp_proj_class wp_proj_latlong = {
    .name = "latlong",
    .description = "latitude-longitude (equirectangular) map, 2:1",
    .planes = 1,
    .border = WP_BORDER_GEOMETRIC,
    .default_size = default_size,
    .to_dir = to_dir,
    .from_dir = from_dir,
};
