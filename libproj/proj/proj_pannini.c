/* proj_pannini.c — the Pannini (Panini) projection, as FFmpeg v360's
 * `pannini` defines it (its documentation and behaviour: the parameter d
 * is v360's h_fov, default 0): the sphere seen from a point at distance d
 * behind its centre, projected onto the cylinder's tangent plane
 * (Sharpless, Postle & German, "Pannini: a new projection for rendering
 * wide angle perspective images", 2010):
 *
 *     S = (d + 1)/(d + cos lon),  X = S · sin lon,  Y = S · tan lat
 *
 * d = 0 is the rectilinear view, d = 1 the stereographic-cylindrical
 * Pannini. The frame shows X, Y ∈ [−1, 1] (v360's framing: the front,
 * +Z, at the centre, +X on the left):
 *
 *     x = W/2 · (1 − X/kx),  y = H/2 · (1 − Y/ky)
 *
 * with kx = ky = 1, or, when param[1] gives a horizontal field of view f
 * in degrees, kx = S(f/2)·sin(f/2) and ky = kx·H/W (square pixels).
 * param[0] is d (≤ 0: v360's default, 360, nearly the orthographic
 * cylinder; a tiny positive d is the rectilinear view).
 * Only the front hemisphere has positions, as in v360. The inverse is
 * the quadratic in cos lon of the paper; the Jacobians come from lonlat.c.
 */
#include "proj/lonlat.h"
#include "wp_proj.h"

#include <math.h>

static void default_size(int size, int *w, int *h)
{
    *w = size;
    *h = size;
}

static double dist(const wp_proj *p)
{
    return p->param[0] > 0 ? p->param[0] : 360;
}

/* The frame's half extents in the plane (X, Y). */
static void frame(const wp_proj *p, double *kx, double *ky)
{
    double f = p->param[1];
    if (!(f > 0)) {
        *kx = *ky = 1;
        return;
    }
    double d = dist(p), h = fmin(f, 179) * M_PI / 360;
    *kx = (d + 1) / (d + cos(h)) * sin(h);
    *ky = *kx * p->height / p->width;
}

static bool to_ll(const wp_proj *p, double x, double y, double *lon, double *lat)
{
    double kx, ky, d = dist(p);
    frame(p, &kx, &ky);
    double X = kx * (1 - 2 * x / p->width), Y = ky * (1 - 2 * y / p->height);
    double k = X * X / ((d + 1) * (d + 1));
    double disc = k * k * d * d - (k + 1) * (k * d * d - 1);
    if (!(disc >= 0))
        return false;
    double c = (-k * d + sqrt(disc)) / (k + 1); /* cos lon */
    double S = (d + 1) / (d + c);
    *lon = atan2(X, S * c);
    *lat = atan2(Y, S);
    return c >= 0 && x >= 0 && x <= p->width && y >= 0 && y <= p->height;
}

static bool from_ll(const wp_proj *p, double lon, double lat, double *x, double *y)
{
    double kx, ky, d = dist(p), c = cos(lon);
    frame(p, &kx, &ky);
    if (!(c >= 0 && d + c > 0))
        return false;
    double S = (d + 1) / (d + c);
    *x = 0.5 * p->width * (1 - S * sin(lon) / kx);
    *y = 0.5 * p->height * (1 - S * tan(lat) / ky);
    return *x >= 0 && *x <= p->width && *y >= 0 && *y <= p->height;
}

static void jac(const wp_proj *p, double lon, double lat, double N[2][2])
{
    double kx, ky, d = dist(p), s = sin(lon), c = cos(lon), t = tan(lat);
    frame(p, &kx, &ky);
    double S = (d + 1) / (d + c), dS = S * s / (d + c), cl = cos(lat);
    N[0][0] = -0.5 * p->width / kx * (dS * s + S * c);
    N[0][1] = 0;
    N[1][0] = -0.5 * p->height / ky * dS * t;
    N[1][1] = -0.5 * p->height / ky * S / (cl * cl);
}

static const wp__lonlat law = {to_ll, from_ll, jac};

const wp_proj_class wp_proj_pannini = {
    .name = "pannini",
    .description = "Pannini view along +Z (v360's pannini; --pannini D, default 360)",
    .planes = 1,
    .border = WP_BORDER_CLAMP,
    .solid_angle = 4.238029996504009, /* the default d = 360: lon to ±85.9°, tan lat ≤ 1/S */
    .default_size = default_size,
    .to_dir = wp__lonlat_to_dir,
    .from_dir = wp__lonlat_from_dir,
    .law = &law,
};
