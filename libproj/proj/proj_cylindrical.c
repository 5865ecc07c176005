/* proj_cylindrical.c — the central cylindrical projection, as FFmpeg
 * v360's `cylindrical` frames it: longitude linear across the width over
 * the horizontal field of view, the tangent of latitude linear down the
 * height over the vertical one (a panoramic camera's rectilinear
 * verticals), the front (+Z) at the centre, +X to the left.
 *
 *     x = W/2 · (1 − lon/(hfov/2)),  y = H/2 · (1 − tan lat / tan(vfov/2))
 *
 * param[0] the horizontal field of view in degrees (≤ 0: 360), param[1]
 * the vertical one (≤ 0: 90, latitudes to ±45°). Outside the fields there
 * is no position; the solid angle given is the defaults' (4π·sin 45°).
 */
#include "proj/lonlat.h"
#include "wp_proj.h"

#include <math.h>

static void default_size(int size, int *w, int *h)
{
    *w = 2 * size;
    *h = size;
}

static void fields(const wp_proj *p, double *half_lon, double *tan_lat)
{
    double h = p->param[0] > 0 ? fmin(p->param[0], 360) : 360;
    double v = p->param[1] > 0 ? fmin(p->param[1], 179) : 90;
    *half_lon = h * M_PI / 360;
    *tan_lat = tan(v * M_PI / 360);
}

static bool to_ll(const wp_proj *p, double x, double y, double *lon, double *lat)
{
    double L, T;
    fields(p, &L, &T);
    *lon = L * (1 - 2 * x / p->width);
    *lat = atan(T * (1 - 2 * y / p->height));
    return fabs(*lon) <= M_PI && y >= 0 && y <= p->height;
}

static bool from_ll(const wp_proj *p, double lon, double lat, double *x, double *y)
{
    double L, T;
    fields(p, &L, &T);
    double t = tan(lat) / T;
    *x = 0.5 * p->width * (1 - lon / L);
    *y = 0.5 * p->height * (1 - t);
    return fabs(lon) <= L && fabs(t) <= 1;
}

static void jac(const wp_proj *p, double lon, double lat, double N[2][2])
{
    (void)lon;
    double L, T, c = cos(lat);
    fields(p, &L, &T);
    N[0][0] = -0.5 * p->width / L;
    N[0][1] = N[1][0] = 0;
    N[1][1] = -0.5 * p->height / (T * c * c);
}

static const wp__lonlat law = {to_ll, from_ll, jac};

const wp_proj_class wp_proj_cylindrical = {
    .name = "cylindrical",
    .description = "central cylindrical map: longitude across, tangent of latitude down",
    .planes = 1,
    .border = WP_BORDER_CLAMP,
    .solid_angle = 4 * M_PI * M_SQRT1_2, /* the default fields: latitudes to ±45° */
    .default_size = default_size,
    .to_dir = wp__lonlat_to_dir,
    .from_dir = wp__lonlat_from_dir,
    .law = &law,
};
