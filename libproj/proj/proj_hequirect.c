/* proj_hequirect.c — the half-equirectangular map (VR180, FFmpeg v360's
 * `hequirect`): the front hemisphere as a latitude-longitude map.
 *
 * x ∈ [0, W) runs from longitude +π/2 (left, +X) to −π/2 (right, −X), y ∈
 * [0, H) from latitude +π/2 to −π/2, with the area convention as for the
 * whole map, so the centre is the front (+Z); pixels are square in angle
 * when W = H. Directions behind (|longitude| > π/2) have no position, and
 * positions beyond the left and right edges no direction; past the top or
 * bottom edge the map continues over the pole, as a latlong's does.
 */
#include "proj/lonlat.h"
#include "wp_proj.h"

#include <math.h>

static void default_size(int size, int *w, int *h)
{
    *w = size;
    *h = size;
}

static bool to_ll(const wp_proj *p, double x, double y, double *lon, double *lat)
{
    *lon = M_PI * (0.5 - x / p->width);
    *lat = M_PI * (0.5 - y / p->height);
    return x >= 0 && x <= p->width;
}

static bool from_ll(const wp_proj *p, double lon, double lat, double *x, double *y)
{
    *x = p->width * (0.5 - lon / M_PI);
    *y = p->height * (0.5 - lat / M_PI);
    return fabs(lon) <= M_PI_2;
}

static void jac(const wp_proj *p, double lon, double lat, double N[2][2])
{
    (void)lon, (void)lat;
    N[0][0] = -p->width / M_PI;
    N[0][1] = N[1][0] = 0;
    N[1][1] = -p->height / M_PI;
}

static const wp__lonlat law = {to_ll, from_ll, jac};

const wp_proj_class wp_proj_hequirect = {
    .name = "hequirect",
    .description = "half-equirectangular map (VR180): the front hemisphere, 1:1",
    .planes = 1,
    .border = WP_BORDER_CLAMP,
    .solid_angle = 2 * M_PI,
    .default_size = default_size,
    .to_dir = wp__lonlat_to_dir,
    .from_dir = wp__lonlat_from_dir,
    .law = &law,
};
