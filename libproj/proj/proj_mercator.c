/* proj_mercator.c — Mercator's conformal cylindrical map, as FFmpeg v360's
 * `mercator` frames it: longitude across the width as in the
 * latitude-longitude map (+π at the left edge, −π at the right), and the
 * Mercator ordinate ψ = atanh(sin lat) from +π (top) to −π (bottom), so
 * that a square image has square pixels everywhere and reaches latitude
 * atan(sinh π) ≈ ±85.05°. The caps beyond have no position; the solid
 * angle covered is 4π · tanh π.
 *
 *     x = W/2 · (1 − lon/π),  y = H/2 · (1 − ψ/π),  lat = atan(sinh ψ)
 *
 * with ∂ψ/∂lat = 1/cos lat.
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
    *lon = M_PI * (1 - 2 * x / p->width);
    *lat = atan(sinh(M_PI * (1 - 2 * y / p->height)));
    return y >= 0 && y <= p->height; /* beyond: the caps it leaves out */
}

static bool from_ll(const wp_proj *p, double lon, double lat, double *x, double *y)
{
    double psi = atanh(sin(lat));
    *x = 0.5 * p->width * (1 - lon / M_PI);
    *y = 0.5 * p->height * (1 - psi / M_PI);
    return fabs(psi) <= M_PI;
}

static void jac(const wp_proj *p, double lon, double lat, double N[2][2])
{
    (void)lon;
    N[0][0] = -0.5 * p->width / M_PI;
    N[0][1] = N[1][0] = 0;
    N[1][1] = -0.5 * p->height / M_PI / cos(lat);
}

static const wp__lonlat law = {to_ll, from_ll, jac};

const wp_proj_class wp_proj_mercator = {
    .name = "mercator",
    .description = "Mercator's conformal cylindrical map to ±85.05°, 1:1",
    .planes = 1,
    .border = WP_BORDER_CLAMP,
    .solid_angle = 4 * M_PI * 0.99627207622074994, /* tanh π */
    .default_size = default_size,
    .to_dir = wp__lonlat_to_dir,
    .from_dir = wp__lonlat_from_dir,
    .law = &law,
};
