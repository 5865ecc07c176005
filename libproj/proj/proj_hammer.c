/* proj_hammer.c — Hammer's equal-area map (the Hammer–Aitoff projection),
 * as FFmpeg v360's `hammer` frames it: the whole sphere in an ellipse that
 * fills a 2:1 frame, the front (+Z) at its centre, +X (longitude +π/2) to
 * the left. With z = √(1 + cos lat · cos(lon/2)):
 *
 *     X = 2√2 · cos lat · sin(lon/2) / z ∈ [−2√2, 2√2]
 *     Y = √2 · sin lat / z              ∈ [−√2, √2]
 *     x = W/2 · (1 − X/(2√2)),  y = H/2 · (1 − Y/√2)
 *
 * and the inverse (Snyder, "Map Projections — A Working Manual", p. 232)
 * with w = √(1 − (X/4)² − (Y/2)²): lon = 2·atan2(w·X, 2(2w² − 1)), lat =
 * asin(w·Y). Outside the ellipse there is no direction.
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
    double a = 1 - 2 * x / p->width, b = 1 - 2 * y / p->height; /* in the unit ellipse */
    if (!(a * a + b * b <= 1))
        return false;
    double X = 2 * M_SQRT2 * a, Y = M_SQRT2 * b;
    double w = sqrt(1 - X * X / 16 - Y * Y / 4);
    *lon = 2 * atan2(w * X, 2 * (2 * w * w - 1));
    *lat = asin(fmax(-1, fmin(1, w * Y)));
    return true;
}

static bool from_ll(const wp_proj *p, double lon, double lat, double *x, double *y)
{
    double cp = cos(lat), z = sqrt(1 + cp * cos(0.5 * lon));
    if (!(z > 0))
        return false;
    double a = cp * sin(0.5 * lon) / z, b = sin(lat) / z;
    *x = 0.5 * p->width * (1 - a);
    *y = 0.5 * p->height * (1 - b);
    return true;
}

static void jac(const wp_proj *p, double lon, double lat, double N[2][2])
{
    double cp = cos(lat), sp = sin(lat), ch = cos(0.5 * lon), sh = sin(0.5 * lon);
    double z2 = 1 + cp * ch, z = sqrt(z2), z3 = z2 * z;
    /* a = cp·sh/z, b = sp/z, with ∂z/∂lon = −cp·sh/(4z), ∂z/∂lat = −sp·ch/(2z). */
    double da_lon = 0.5 * cp * ch / z + cp * sh * cp * sh / (4 * z3);
    double da_lat = -sp * sh / z + cp * sh * sp * ch / (2 * z3);
    double db_lon = sp * cp * sh / (4 * z3);
    double db_lat = cp / z + sp * sp * ch / (2 * z3);
    double kx = -0.5 * p->width, ky = -0.5 * p->height;
    N[0][0] = kx * da_lon;
    N[0][1] = kx * da_lat;
    N[1][0] = ky * db_lon;
    N[1][1] = ky * db_lat;
}

static const wp__lonlat law = {to_ll, from_ll, jac};

const wp_proj_class wp_proj_hammer = {
    .name = "hammer",
    .description = "Hammer's equal-area map: the whole sphere in a 2:1 ellipse",
    .planes = 1,
    .border = WP_BORDER_CLAMP,
    .default_size = default_size,
    .to_dir = wp__lonlat_to_dir,
    .from_dir = wp__lonlat_from_dir,
    .law = &law,
};
