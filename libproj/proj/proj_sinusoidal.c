/* proj_sinusoidal.c — the sinusoidal (Sanson–Flamsteed) equal-area map,
 * as FFmpeg v360's `sinusoidal` frames it: latitude down the height as in
 * the latitude-longitude map, and each row's longitudes squeezed by cos
 * lat about the centre (the front, +Z), so the map is a 2:1 frame holding
 * the sphere between two sine curves; outside them there is no
 * direction.
 *
 *     x = W/2 · (1 − lon · cos lat / π),  y = H · (½ − lat/π)
 */
#include "proj/lonlat.h"
#include "wp_proj.h"

#include <math.h>

static void default_size(int size, int *w, int *h)
{
    *w = 2 * size;
    *h = size;
}

static bool to_ll(const wp_proj *p, double x, double y, double *lon, double *lat)
{
    *lat = M_PI * (0.5 - y / p->height);
    double c = cos(*lat), u = M_PI * (1 - 2 * x / p->width);
    *lon = c > 1e-12 ? u / c : 0;
    return c > 1e-12 && fabs(*lon) <= M_PI && fabs(*lat) <= M_PI_2;
}

static bool from_ll(const wp_proj *p, double lon, double lat, double *x, double *y)
{
    *x = 0.5 * p->width * (1 - lon * cos(lat) / M_PI);
    *y = p->height * (0.5 - lat / M_PI);
    return true;
}

static void jac(const wp_proj *p, double lon, double lat, double N[2][2])
{
    double k = -0.5 * p->width / M_PI;
    N[0][0] = k * cos(lat);
    N[0][1] = -k * lon * sin(lat);
    N[1][0] = 0;
    N[1][1] = -p->height / M_PI;
}

static const wp__lonlat law = {to_ll, from_ll, jac};

const wp_proj_class wp_proj_sinusoidal = {
    .name = "sinusoidal",
    .description = "sinusoidal equal-area map: the sphere between two sine curves, 2:1",
    .planes = 1,
    .border = WP_BORDER_CLAMP,
    .default_size = default_size,
    .to_dir = wp__lonlat_to_dir,
    .from_dir = wp__lonlat_from_dir,
    .law = &law,
};
