/* proj_cylindricalea.c — the cylindrical equal-area projection (Lambert's,
 * the family of Hall's and Gall–Peters), framed as FFmpeg v360's
 * `cylindricalea`: longitude linear across the width over the horizontal
 * field of view, the sine of latitude linear down the height over the
 * vertical one, the front (+Z) at the centre, +X to the left.
 *
 *     x = W/2 · (1 − lon/(h/2)),  y = H/2 · (1 − sin lat / (v/180°))
 *
 * param[0] the horizontal field of view in degrees (≤ 0: 360), param[1]
 * v360's v_fov in degrees (≤ 0: 180), which v360 takes as the sine of the
 * top row's latitude times 180° (so 120 reaches 41.8°, not 60°), and so
 * do we. With both defaults it is the whole-sphere map of
 * proj_equalarea.c; the fields make the crops v360 writes. Outside them
 * there is no position.
 */
#include "proj/lonlat.h"
#include "wp_proj.h"

#include <math.h>

static void default_size(int size, int *w, int *h)
{
    *w = 2 * size;
    *h = size;
}

static void fields(const wp_proj *p, double *half_lon, double *sin_lat)
{
    double h = p->param[0] > 0 ? fmin(p->param[0], 360) : 360;
    double v = p->param[1] > 0 ? fmin(p->param[1], 180) : 180;
    *half_lon = h * M_PI / 360;
    *sin_lat = v / 180;
}

static bool to_ll(const wp_proj *p, double x, double y, double *lon, double *lat)
{
    double L, T;
    fields(p, &L, &T);
    double s = T * (1 - 2 * y / p->height);
    *lon = L * (1 - 2 * x / p->width);
    *lat = asin(fmax(-1, fmin(1, s)));
    return fabs(*lon) <= M_PI && y >= 0 && y <= p->height;
}

static bool from_ll(const wp_proj *p, double lon, double lat, double *x, double *y)
{
    double L, T;
    fields(p, &L, &T);
    double t = sin(lat) / T;
    *x = 0.5 * p->width * (1 - lon / L);
    *y = 0.5 * p->height * (1 - t);
    return fabs(lon) <= L && fabs(t) <= 1;
}

static void jac(const wp_proj *p, double lon, double lat, double N[2][2])
{
    (void)lon;
    double L, T;
    fields(p, &L, &T);
    N[0][0] = -0.5 * p->width / L;
    N[0][1] = N[1][0] = 0;
    /* Bounded away from zero at the poles, where the map's rows shrink to
     * a point, so that footprints stay finite. */
    N[1][1] = -0.5 * p->height / T * fmax(cos(lat), M_PI / (10.0 * p->height));
}

static const wp__lonlat law = {to_ll, from_ll, jac};

const wp_proj_class wp_proj_cylindricalea = {
    .name = "cylindricalea",
    .description = "cylindrical equal-area map, 360°×180° (--in-fov: across)",
    .planes = 1,
    .border = WP_BORDER_CLAMP,
    .default_size = default_size,
    .to_dir = wp__lonlat_to_dir,
    .from_dir = wp__lonlat_from_dir,
    .law = &law,
};
