/* proj_barrelsplit.c — Facebook's split barrel (transform360's
 * "barrel_split", the 3:2 variant of proj_barrel.c's barrel), as FFmpeg
 * v360's `barrelsplit` lays it out. transform360 defines the parts (the
 * ±45° latitude band as a latitude-longitude map, the polar caps as cube
 * faces); their placement and orientation here are derived from v360's
 * behaviour and checked against it pixel for pixel by
 * tests/test_proj_ffmpeg.c.
 *
 * With u = x/W, v = y/H: the left two thirds hold the band in two
 * halves, the front half of the world (longitudes within ±90°, +X on the
 * left) on top and the back half below it,
 *
 *     lon = −(3u/2 − ½)·π,  lat = −(v − ¼)·π   (below: lon + π, −(v − ¾)·π)
 *
 * and the right third holds the two caps as four half faces stacked top
 * to bottom, each the cube-face point q with s = 3u − 2 ∈ [0, 1]:
 *
 *     v ∈ [0, ¼)   top,    front half   q = (½ − s,  ½,  2v)
 *     v ∈ [¼, ½)   bottom, front half   q = (½ − s, −½,  1 − 2v)
 *     v ∈ [½, ¾)   top,    back half    q = (s − ½,  ½,  1 − 2v)
 *     v ∈ [¾, 1]   bottom, back half    q = (s − ½, −½,  2v − 2)
 *
 * Directions within 45° of the equator go to the band, the others to a
 * cap. The band's Jacobians come from lonlat.c, the caps' from face.c.
 * v360's optional padding (in_pad, out_pad) is not modelled: its default
 * is none.
 *
 * Sources sample the layout as six pieces (pieces.h): the band's two
 * halves and the four half faces, each continuing its own map past its
 * edges. param[0] is the pieces' own: 0 (the half of the band by v), or
 * 1 + the half a piece continues.
 */
#include "proj/face.h"
#include "proj/lonlat.h"
#include "proj/pieces.h"
#include "wp_proj.h"

#include <math.h>

static void default_size(int size, int *w, int *h)
{
    *w = (3 * size + 1) / 2;
    *h = size;
}

static bool to_ll(const wp_proj *p, double x, double y, double *lon, double *lat)
{
    double u = x / p->width, v = y / p->height;
    double back = p->param[0] > 0 ? p->param[0] - 1 : v >= 0.5 ? 1 : 0;
    *lon = -(1.5 * u - 0.5) * M_PI + back * M_PI;
    *lat = -(v - 0.25 - 0.5 * back) * M_PI;
    return true;
}

static bool from_ll(const wp_proj *p, double lon, double lat, double *x, double *y)
{
    bool back = fabs(lon) > M_PI_2;
    double l = back ? (lon > 0 ? lon - M_PI : lon + M_PI) : lon;
    *x = p->width * (0.5 - l / M_PI) / 1.5;
    *y = p->height * ((back ? 0.75 : 0.25) - lat / M_PI);
    return fabs(lat) <= M_PI_4;
}

static void jac(const wp_proj *p, double lon, double lat, double N[2][2])
{
    (void)lon, (void)lat;
    N[0][0] = -p->width / (1.5 * M_PI);
    N[0][1] = N[1][0] = 0;
    N[1][1] = -p->height / M_PI;
}

static const wp__lonlat law = {to_ll, from_ll, jac};

/* The piece at (x, y): 0, 1 the band's halves, 2 + the cap's cell. */
static int piece_of(const wp_proj *p, double x, double y)
{
    double u = x / p->width, v = y / p->height;
    if (u < 2.0 / 3)
        return v < 0.5 ? 0 : 1;
    return v < 0.25 ? 2 : v < 0.5 ? 3 : v < 0.75 ? 4 : 5;
}

/* Piece k's map at (x, y), continued past the piece. */
static bool piece_dir(const wp_proj *p, int k, double x, double y, double d[3],
                      double J[3][2])
{
    if (k < 2) {
        wp_proj band = *p;
        band.param[0] = 1 + k;
        return wp__lonlat_to_dir(&band, 0, x, y, d, J);
    }
    double u = x / p->width, v = y / p->height;
    int cell = k - 2;
    double s = 3 * u - 2, sx = cell < 2 ? -1 : 1, sz = cell == 0 || cell == 3 ? 2 : -2;
    static const double z0[4] = {0, 1, 1, -2};
    double q[3] = {sx * (s - 0.5), cell % 2 ? -0.5 : 0.5, z0[cell] + sz * v};
    double qu[3] = {3 * sx, 0, 0}, qv[3] = {0, 0, sz};
    wp__face_dir(q, qu, qv, 0, 0, 1.0 / p->width, 1.0 / p->height, d, J);
    return true;
}

static bool to_dir(const wp_proj *p, int plane, double x, double y, double d[3],
                   double J[3][2])
{
    (void)plane;
    if (!(x >= 0 && x <= p->width && y >= 0 && y <= p->height))
        return false;
    return piece_dir(p, piece_of(p, x, y), x, y, d, J);
}

static bool from_dir(const wp_proj *p, const double d[3], int *plane, double *x,
                     double *y, double J[2][3])
{
    double n2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
    if (!(n2 > 0))
        return false;
    if (d[1] * d[1] <= 0.5 * n2) /* within 45° of the equator */
        return wp__lonlat_from_dir(p, d, plane, x, y, J);
    static const double U[3] = {1, 0, 0}, V[3] = {0, 0, 1};
    const double F[3] = {0, d[1] > 0 ? 1 : -1, 0};
    double a, b, G[2][3];
    if (!wp__face_coords(F, U, V, d, &a, &b, J ? G : NULL))
        return false;
    /* q = (a/2, ±½, b/2); the front half of each cap for b ≥ 0. */
    bool top = d[1] > 0, front = b >= 0;
    double su = front ? -1 : 1, s = 0.5 + su * 0.5 * a, v, sv;
    if (top && front)
        v = 0.25 * b, sv = 0.25;
    else if (top)
        v = 0.5 * (1 - 0.5 * b), sv = -0.25;
    else if (front)
        v = 0.5 * (1 - 0.5 * b), sv = -0.25;
    else
        v = 0.5 * (0.5 * b + 2), sv = 0.25;
    *plane = 0;
    *x = p->width * (s + 2) / 3;
    *y = p->height * v;
    for (int i = 0; J && i < 3; i++) {
        J[0][i] = p->width * su * G[0][i] / 6;
        J[1][i] = p->height * sv * G[1][i];
    }
    return true;
}

static const wp__piecewise piecewise = {&wp_proj_barrelsplit, piece_dir, piece_of};

static const wp_proj_class piece_class = {
    .name = "barrelsplit-pieces",
    .description = "the split barrel's band halves and half faces (sources only)",
    .planes = 6,
    .border = WP_BORDER_GEOMETRIC,
    .to_dir = wp__pieces_to_dir,
    .from_dir = wp__pieces_from_dir,
    .law = &piecewise,
};

static void pieces(const wp_proj *p, wp_proj *q, wp_piece pc[6])
{
    double W = p->width, H = p->height;
    for (int k = 0; k < 6; k++) {
        double a = k < 2 ? 0 : 2 * W / 3, b = k < 2 ? 2 * W / 3 : W;
        double c = k < 2 ? 0.5 * H * k : 0.25 * H * (k - 2);
        double e = c + (k < 2 ? 0.5 * H : 0.25 * H);
        int x0 = wp__span_start(a), y0 = wp__span_start(c);
        pc[k] = (wp_piece){.dx = x0, .dy = y0, .w = wp__span_start(b) - x0,
                           .h = wp__span_start(e) - y0};
    }
    wp__pieces_make(&piece_class, p, pc, q);
}

const wp_proj_class wp_proj_barrelsplit = {
    .name = "barrelsplit",
    .description = "Facebook's split barrel: the ±45° band in two halves and the caps, 3:2",
    .planes = 1,
    .border = WP_BORDER_CLAMP,
    .default_size = default_size,
    .to_dir = to_dir,
    .from_dir = from_dir,
    .law = &law,
    .pieces = pieces,
};
