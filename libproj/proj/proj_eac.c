/* proj_eac.c — the equi-angular cubemap (EAC): a cube whose faces are
 * sampled uniformly in angle rather than on the face's plane, in the 3×2
 * layout YouTube and the GoPro MAX exchange, as FFmpeg's v360 `eac` lays
 * it out (Google's "Equi-Angular Cubemap" description: the face position
 * s ∈ [−½, ½] shows the tangent-plane coordinate tan(π/2 · s)).
 *
 * One plane of W × H pixels, two rows of three faces. The top row holds
 * left, front, right (our +X, +Z, −X) upright; the bottom row down, back,
 * up (−Y, −Z, +Y), each turned a quarter turn so that the row is one
 * continuous strip around the cube. As v360 writes it, the image has a
 * margin of 2 pixels at its left and right edges (none between the faces
 * of a row) and at the top and bottom of each row: a face is (W − 4)/3
 * pixels wide and H/2 − 4 high, and the margins continue the face
 * linearly (the tangent coordinate 2s for |s| > ½) as v360's do, so
 * filters reading a face's edge see its neighbour's continuation.
 *
 * Per cell, with a = tan(π/2·s) to the right and b = tan(π/2·t) down:
 *
 *     cell          face  direction
 *     top left      +X    +X + a·(+Z) + b·(−Y)
 *     top middle    +Z    +Z + a·(−X) + b·(−Y)
 *     top right     −X    −X + a·(−Z) + b·(−Y)
 *     bottom left   −Y    −Y + a·(−Z) + b·(+X)
 *     bottom middle −Z    −Z + a·(+Y) + b·(+X)
 *     bottom right  +Y    +Y + a·(+Z) + b·(+X)
 *
 * checked pixel for pixel against ffmpeg (tests/test_proj_ffmpeg.c). The
 * inverse picks the face of the largest component, as the cube does.
 * Jacobians chain the face's (face.c) with a'(s), s'(x).
 *
 * Sources sample the layout as its six faces (pieces.h): plane k holds
 * cell k's pixels (those whose centre lies on its face, the margins
 * left out) and continues the face's equi-angular map past its edges,
 * so that filters and mip levels read the neighbouring faces' texels
 * where they belong on the sphere.
 */
#include "proj/face.h"
#include "proj/pieces.h"
#include "wp_proj.h"

#include <math.h>

#define PAD 2.0 /* pixels, v360's margin */

/* Face index (as enumerated in wp_proj.h), F, U, V of each cell, row by
 * row. */
static const struct {
    int face;
    double F[3], U[3], V[3];
} cell[6] = {
    {WP_FACE_PX, {1, 0, 0}, {0, 0, 1}, {0, -1, 0}},
    {WP_FACE_PZ, {0, 0, 1}, {-1, 0, 0}, {0, -1, 0}},
    {WP_FACE_NX, {-1, 0, 0}, {0, 0, -1}, {0, -1, 0}},
    {WP_FACE_NY, {0, -1, 0}, {0, 0, -1}, {1, 0, 0}},
    {WP_FACE_NZ, {0, 0, -1}, {0, 1, 0}, {1, 0, 0}},
    {WP_FACE_PY, {0, 1, 0}, {0, 0, 1}, {1, 0, 0}},
};

static void default_size(int size, int *w, int *h)
{
    *w = 3 * size;
    *h = 2 * size;
}

/* The face's tangent coordinate of s and its derivative. */
static double tangent(double s, double *ds)
{
    if (fabs(s) <= 0.5) {
        double t = tan(M_PI_2 * s);
        *ds = M_PI_2 * (1 + t * t);
        return t;
    }
    *ds = 2;
    return 2 * s;
}

static bool to_dir(const wp_proj *p, int plane, double x, double y, double d[3],
                   double J[3][2])
{
    (void)plane;
    double W = p->width, H = p->height;
    double cw = (W - 2 * PAD) / 3, ch = 0.5 * H - 2 * PAD;
    double u = (x - PAD) / cw;
    int col = u < 0 ? 0 : u >= 3 ? 2 : (int)u;
    int row = y < 0.5 * H ? 0 : 1;
    double s = u - col - 0.5;
    double t = (y - PAD - 0.5 * H * row) / ch - 0.5;
    if (!(fabs(s) < 4 && fabs(t) < 4)) /* far beyond the image: nothing */
        return false;
    double da, db, a = tangent(s, &da), b = tangent(t, &db);
    int k = 3 * row + col;
    wp__face_dir(cell[k].F, cell[k].U, cell[k].V, a, b, da / cw, db / ch, d, J);
    return true;
}

static bool from_dir(const wp_proj *p, const double d[3], int *plane, double *x,
                     double *y, double J[2][3])
{
    double ax = fabs(d[0]), ay = fabs(d[1]), az = fabs(d[2]);
    int face = ax >= ay && ax >= az ? (d[0] >= 0 ? WP_FACE_PX : WP_FACE_NX)
               : ay >= az          ? (d[1] >= 0 ? WP_FACE_PY : WP_FACE_NY)
                                   : (d[2] >= 0 ? WP_FACE_PZ : WP_FACE_NZ);
    int k = 0;
    while (cell[k].face != face)
        k++;
    double a, b, G[2][3];
    if (!wp__face_coords(cell[k].F, cell[k].U, cell[k].V, d, &a, &b, J ? G : NULL))
        return false;
    double W = p->width, H = p->height;
    double cw = (W - 2 * PAD) / 3, ch = 0.5 * H - 2 * PAD;
    int col = k % 3, row = k / 3;
    *plane = 0;
    *x = PAD + cw * (col + 0.5 + M_2_PI * atan(a));
    *y = PAD + 0.5 * H * row + ch * (0.5 + M_2_PI * atan(b));
    /* ∂x/∂a = cw · (2/π)/(1 + a²), the same for y and b. */
    double ka = cw * M_2_PI / (1 + a * a), kb = ch * M_2_PI / (1 + b * b);
    for (int i = 0; J && i < 3; i++) {
        J[0][i] = G[0][i] * ka;
        J[1][i] = G[1][i] * kb;
    }
    return true;
}

/* Cell k's face at (x, y), its equi-angular map continued past the face
 * (a = tan(π/2·s) for |s| < 0.98, never the margins' linear law). */
static bool piece_dir(const wp_proj *p, int k, double x, double y, double d[3],
                      double J[3][2])
{
    double W = p->width, H = p->height;
    double cw = (W - 2 * PAD) / 3, ch = 0.5 * H - 2 * PAD;
    double s = (x - PAD) / cw - k % 3 - 0.5, t = (y - PAD - 0.5 * H * (k / 3)) / ch - 0.5;
    if (!(fabs(s) < 0.98 && fabs(t) < 0.98))
        return false;
    double a = tan(M_PI_2 * s), b = tan(M_PI_2 * t);
    double ka = M_PI_2 * (1 + a * a) / cw, kb = M_PI_2 * (1 + b * b) / ch;
    wp__face_dir(cell[k].F, cell[k].U, cell[k].V, a, b, ka, kb, d, J);
    return true;
}

static int piece_of(const wp_proj *p, double x, double y)
{
    double cw = (p->width - 2 * PAD) / 3, u = (x - PAD) / cw;
    int col = u < 0 ? 0 : u >= 3 ? 2 : (int)u;
    return 3 * (y < 0.5 * p->height ? 0 : 1) + col;
}

static const wp__piecewise piecewise = {&wp_proj_eac, piece_dir, piece_of};

static const wp_proj_class piece_class = {
    .name = "eac-faces",
    .description = "the equi-angular cubemap's faces, one plane each (sources only)",
    .planes = 6,
    .border = WP_BORDER_GEOMETRIC,
    .to_dir = wp__pieces_to_dir,
    .from_dir = wp__pieces_from_dir,
    .law = &piecewise,
};

/* Each cell's pixels: those whose centres lie on its face. */
static void pieces(const wp_proj *p, wp_proj *q, wp_piece pc[6])
{
    double W = p->width, H = p->height;
    double cw = (W - 2 * PAD) / 3, ch = 0.5 * H - 2 * PAD;
    for (int k = 0; k < 6; k++) {
        double x0 = PAD + (k % 3) * cw, y0 = PAD + 0.5 * H * (k / 3);
        int i = wp__span_start(x0), j = wp__span_start(y0);
        pc[k] = (wp_piece){.dx = i, .dy = j, .w = wp__span_start(x0 + cw) - i,
                           .h = wp__span_start(y0 + ch) - j};
    }
    wp__pieces_make(&piece_class, p, pc, q);
}

const wp_proj_class wp_proj_eac = {
    .name = "eac",
    .description = "equi-angular cubemap, 3x2 as YouTube and FFmpeg v360 lay it out",
    .planes = 1,
    .border = WP_BORDER_CLAMP,
    .default_size = default_size,
    .to_dir = to_dir,
    .from_dir = from_dir,
    .pieces = pieces,
};
