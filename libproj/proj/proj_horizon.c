/* proj_horizon.c — the horizon panorama of a sky camera: a band of the
 * latitude-longitude map between two altitudes.
 *
 * x ∈ [0, W) runs from longitude +π (left) to −π (right) as in the whole
 * map, so north (+Z) is at the centre, west (+X) a quarter in from the
 * left and east (−X) a quarter in from the right, as one sees the horizon
 * turning on the spot; y ∈ [0, H) runs from the upper altitude (top) to
 * the lower one (bottom), linearly (area convention throughout):
 *
 *     lon = π · (1 − 2x/W),   alt = top − (top − bottom) · y/H
 *
 * param[0], param[1] the lower and upper altitudes in degrees, used when
 * param[2] is nonzero (else 0° and 45°). Directions outside the band have
 * no position, positions above or below it no direction. Pixels are
 * square in angle when W/H = 360 / (top − bottom): 8 for the default
 * band, which default_size makes.
 */
#include "proj/lonlat.h"
#include "wp_proj.h"

#include <math.h>

static void default_size(int size, int *w, int *h)
{
    *w = 8 * size;
    *h = size;
}

static void band(const wp_proj *p, double *bottom, double *top)
{
    bool given = p->param[2] != 0;
    *bottom = (given ? p->param[0] : 0) * M_PI / 180;
    *top = (given ? p->param[1] : 45) * M_PI / 180;
}

static bool to_ll(const wp_proj *p, double x, double y, double *lon, double *lat)
{
    double b, t;
    band(p, &b, &t);
    *lon = M_PI * (1 - 2 * x / p->width);
    *lat = t - (t - b) * y / p->height;
    return y >= 0 && y <= p->height;
}

static bool from_ll(const wp_proj *p, double lon, double lat, double *x, double *y)
{
    double b, t;
    band(p, &b, &t);
    double px = 0.5 * p->width * (1 - lon / M_PI);
    *x = px >= p->width ? px - p->width : px; /* −π: the left edge's column */
    *y = p->height * (t - lat) / (t - b);
    return lat >= b && lat <= t;
}

static void jac(const wp_proj *p, double lon, double lat, double N[2][2])
{
    (void)lon, (void)lat;
    double b, t;
    band(p, &b, &t);
    N[0][0] = -0.5 * p->width / M_PI;
    N[0][1] = N[1][0] = 0;
    N[1][1] = -p->height / (t - b);
}

static const wp__lonlat law = {to_ll, from_ll, jac};

const wp_proj_class wp_proj_horizon = {
    .name = "horizon",
    .description = "horizon panorama: a latitude-longitude band between two altitudes",
    .planes = 1,
    .border = WP_BORDER_GEOMETRIC, /* across the seam; clamped above and below */
    .solid_angle = M_PI * M_SQRT2, /* the default band: 2π · (sin 45° − sin 0°) */
    .default_size = default_size,
    .to_dir = wp__lonlat_to_dir,
    .from_dir = wp__lonlat_from_dir,
    .law = &law,
};
