/* proj_barrel.c — Facebook's barrel layout (transform360's "barrel", as
 * FFmpeg v360's `barrel`/`fb` lays it out): the band of latitudes within
 * ±45° as a latitude-longitude strip filling the left four fifths of a
 * 5:2 frame, and the two polar caps as perspective faces stacked in the
 * last fifth, the top (+Y) over the bottom (−Y). Everything is drawn
 * 1% smaller than its cell (v360's scale 0.99), so each part's edge has
 * a thin margin of its own continuation for filters to read.
 *
 *     strip:  x = ew/2 · (1 − s·lon/π),  y = H/2 · (1 − s·lat/(π/4)),  ew = 4W/5
 *     caps:   the face F + a·U + b·V at x = 4W/5 + (1 + s·a)·W/10,
 *             y = (row + (1 + s·b)/2)·H/2, with
 *             top:    F = +Y, U (right) = −X, V (down) = +Z
 *             bottom: F = −Y, U = −X, V = −Z
 *
 * with s = 0.99; directions within 45° of the equator go to the strip,
 * the others to a cap. The strip's Jacobians come from lonlat.c, the
 * caps' from face.c.
 *
 * Sources sample the layout as six pieces (pieces.h): the strip in four
 * columns of a fifth of the frame, each continuing the strip's
 * longitudes and latitudes past its edges, and the two caps, each
 * continuing its face.
 */
#include "proj/face.h"
#include "proj/lonlat.h"
#include "proj/pieces.h"
#include "wp_proj.h"

#include <math.h>

#define SCALE 0.99

static void default_size(int size, int *w, int *h)
{
    *w = 5 * size;
    *h = 2 * size;
}

static bool to_ll(const wp_proj *p, double x, double y, double *lon, double *lat)
{
    double ew = 0.8 * p->width;
    *lon = M_PI * (1 - 2 * x / ew) / SCALE;
    *lat = M_PI_4 * (1 - 2 * y / p->height) / SCALE;
    return true;
}

static bool from_ll(const wp_proj *p, double lon, double lat, double *x, double *y)
{
    double ew = 0.8 * p->width;
    *x = 0.5 * ew * (1 - SCALE * lon / M_PI);
    *y = 0.5 * p->height * (1 - SCALE * lat / M_PI_4);
    return true;
}

static void jac(const wp_proj *p, double lon, double lat, double N[2][2])
{
    (void)lon, (void)lat;
    N[0][0] = -0.4 * p->width * SCALE / M_PI;
    N[0][1] = N[1][0] = 0;
    N[1][1] = -0.5 * p->height * SCALE / M_PI_4;
}

static const wp__lonlat law = {to_ll, from_ll, jac};

static const double cap[2][3][3] = {
    {{0, 1, 0}, {-1, 0, 0}, {0, 0, 1}},   /* top: F, U, V */
    {{0, -1, 0}, {-1, 0, 0}, {0, 0, -1}}, /* bottom */
};

static double dot(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

/* Piece k's map at (x, y), continued past the piece: the strip (k < 4)
 * or cap k − 4. */
static bool piece_dir(const wp_proj *p, int k, double x, double y, double d[3],
                      double J[3][2])
{
    double x0 = 0.8 * p->width, cw = 0.2 * p->width, ch = 0.5 * p->height;
    if (k < 4)
        return wp__lonlat_to_dir(p, 0, x, y, d, J);
    int row = k - 4;
    double a = (2 * (x - x0) / cw - 1) / SCALE, b = (2 * (y - row * ch) / ch - 1) / SCALE;
    wp__face_dir(cap[row][0], cap[row][1], cap[row][2], a, b, 2 / (cw * SCALE),
                 2 / (ch * SCALE), d, J);
    return true;
}

static int piece_of(const wp_proj *p, double x, double y)
{
    if (x < 0.8 * p->width) {
        int k = (int)(x / (0.2 * p->width));
        return k < 0 ? 0 : (k > 3 ? 3 : k);
    }
    return y < 0.5 * p->height ? 4 : 5;
}

static bool to_dir(const wp_proj *p, int plane, double x, double y, double d[3],
                   double J[3][2])
{
    (void)plane;
    return piece_dir(p, piece_of(p, x, y), x, y, d, J);
}

static bool from_dir(const wp_proj *p, const double d[3], int *plane, double *x,
                     double *y, double J[2][3])
{
    double n2 = dot(d, d);
    if (!(n2 > 0))
        return false;
    if (d[1] * d[1] < 0.5 * n2) /* within 45° of the equator */
        return wp__lonlat_from_dir(p, d, plane, x, y, J);
    int row = d[1] > 0 ? 0 : 1;
    double a, b, G[2][3];
    if (!wp__face_coords(cap[row][0], cap[row][1], cap[row][2], d, &a, &b, J ? G : NULL))
        return false;
    double x0 = 0.8 * p->width, cw = 0.2 * p->width, ch = 0.5 * p->height;
    *plane = 0;
    *x = x0 + 0.5 * cw * (1 + SCALE * a);
    *y = ch * (row + 0.5 * (1 + SCALE * b));
    for (int i = 0; J && i < 3; i++) {
        J[0][i] = G[0][i] * 0.5 * cw * SCALE;
        J[1][i] = G[1][i] * 0.5 * ch * SCALE;
    }
    return true;
}

static const wp__piecewise piecewise = {&wp_proj_barrel, piece_dir, piece_of};

static const wp_proj_class piece_class = {
    .name = "barrel-pieces",
    .description = "the barrel's strip in four columns and its caps (sources only)",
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
        double a = k < 4 ? 0.2 * W * k : 0.8 * W, b = k < 4 ? a + 0.2 * W : W;
        double c = k == 5 ? 0.5 * H : 0, e = k == 4 ? 0.5 * H : H;
        int x0 = wp__span_start(a), y0 = wp__span_start(c);
        pc[k] = (wp_piece){.dx = x0, .dy = y0, .w = wp__span_start(b) - x0,
                           .h = wp__span_start(e) - y0};
    }
    wp__pieces_make(&piece_class, p, pc, q);
}

const wp_proj_class wp_proj_barrel = {
    .name = "barrel",
    .description = "Facebook's barrel: a ±45° latitude strip and the two caps, 5:2",
    .planes = 1,
    .border = WP_BORDER_CLAMP,
    .default_size = default_size,
    .to_dir = to_dir,
    .from_dir = from_dir,
    .law = &law,
    .pieces = pieces,
};
