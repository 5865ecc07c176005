/* proj_halfcube.c — the upper half of the cube unfolded into one 2N × 2N
 * plane (sky models made from fisheye photographs).
 *
 * The +Y face sits in the centre as OpenEXR orients it (front, +Z, at its
 * top, +X on its right), and the upper halves of the four side faces are
 * folded out around it, each joined to the edge it shares with +Y:
 *
 *      +-------+--------------+-------+   ← horizon
 *      |       |  +Z (north)  |       |
 *      |       |  upper half  |       |
 *      +-------+--------------+-------+
 *      |  −X   |      +Y      |  +X   |
 *      | east  |    zenith    | west  |
 *      +-------+--------------+-------+
 *      |       |  −Z (south)  |       |
 *      |       |  upper half  |       |
 *      +-------+--------------+-------+
 *
 * With a, b ∈ [−2, 2] across the plane (a to the right, b down; the +Y face
 * is |a|, |b| ≤ 1), a point shows the direction of the cube point
 *
 *     centre  (a, 1, −b)
 *     top     (a, 2 + b, +1)        b < −1: the front (north) wall
 *     bottom  (a, 2 − b, −1)        b > +1: the back (south) wall
 *     right   (+1, 2 − a, −b)       a > +1: the +X (west) wall
 *     left    (−1, 2 + a, −b)       a < −1: the −X (east) wall
 *
 * so the zenith is in the middle, the horizon is the outer square, and the
 * plane reads like a sky photograph seen from below: north at the top,
 * east on the left, nothing mirrored. The four N/2 × N/2 corners belong
 * to no face: each half of a corner (split by its diagonal) continues the
 * strip beside it, as a cube face's plane continues past its edge, so
 * they repeat sky that the neighbouring strip holds. from_dir never lands
 * there (a direction's own place is on its face), and the engine fills
 * them when it writes a half cube, so filters reading across a strip's
 * side see the sky's continuation rather than a hole. Beyond the horizon
 * there is nothing: to_dir is false past the outer square, from_dir below
 * the horizon (y < 0). The border rule is geometric: past the horizon the
 * fill finds no direction and repeats the edge pixel.
 *
 * No parameters (param[] is unused). A non-square plane is scaled per axis.
 */
#include "wp_proj.h"

#include <math.h>

static void default_size(int size, int *w, int *h)
{
    *w = 2 * size;
    *h = 2 * size;
}

static bool to_dir(const wp_proj *p, int plane, double x, double y,
                   double d[3], double J[3][2])
{
    (void)plane;
    double sa = 4.0 / p->width, sb = 4.0 / p->height;
    double a = x * sa - 2, b = y * sb - 2;
    double v[3], da[3] = {0, 0, 0}, db[3] = {0, 0, 0};
    bool ia = fabs(a) <= 1, ib = fabs(b) <= 1;
    if (ia && ib) {
        v[0] = a, v[1] = 1, v[2] = -b;
        da[0] = 1, db[2] = -1;
    } else if (ia && b < -1) {
        v[0] = a, v[1] = 2 + b, v[2] = 1;
        da[0] = 1, db[1] = 1;
    } else if (ia && b > 1) {
        v[0] = a, v[1] = 2 - b, v[2] = -1;
        da[0] = 1, db[1] = -1;
    } else if (ib && a > 1) {
        v[0] = 1, v[1] = 2 - a, v[2] = -b;
        da[1] = -1, db[2] = -1;
    } else if (ib && a < -1) {
        v[0] = -1, v[1] = 2 + a, v[2] = -b;
        da[1] = 1, db[2] = -1;
    } else if (fabs(b) - 1 > fabs(a) - 1) {
        /* A corner: the nearer strip extended over it, as a cube face's
         * plane extends past its edge (see the file's comment). */
        v[0] = a, v[1] = 2 - fabs(b), v[2] = b < 0 ? 1 : -1;
        da[0] = 1, db[1] = b < 0 ? 1 : -1;
    } else {
        v[0] = a > 0 ? 1 : -1, v[1] = 2 - fabs(a), v[2] = -b;
        da[1] = a > 0 ? -1 : 1, db[2] = -1;
    }
    if (v[1] < 0)
        return false; /* beyond the horizon */
    double len = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    for (int i = 0; i < 3; i++)
        d[i] = v[i] / len;
    if (J) {
        /* ∂(v/|v|) = (I − d dᵀ) ∂v / |v| */
        double pa = d[0] * da[0] + d[1] * da[1] + d[2] * da[2];
        double pb = d[0] * db[0] + d[1] * db[1] + d[2] * db[2];
        for (int i = 0; i < 3; i++) {
            J[i][0] = (da[i] - pa * d[i]) / len * sa;
            J[i][1] = (db[i] - pb * d[i]) / len * sb;
        }
    }
    return true;
}

/* Which part holds a direction: a = A·d / M·d + ca, b = B·d / M·d + cb. */
typedef struct part {
    double M[3], A[3], B[3], ca, cb;
} part;

static const part parts[5] = {
    {{0, 1, 0}, {1, 0, 0}, {0, 0, -1}, 0, 0},   /* centre, +Y */
    {{0, 0, 1}, {1, 0, 0}, {0, 1, 0}, 0, -2},   /* top, +Z */
    {{0, 0, -1}, {1, 0, 0}, {0, -1, 0}, 0, 2},  /* bottom, −Z */
    {{1, 0, 0}, {0, -1, 0}, {0, 0, -1}, 2, 0},  /* right, +X */
    {{-1, 0, 0}, {0, 1, 0}, {0, 0, -1}, -2, 0}, /* left, −X */
};

static double dot(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static bool from_dir(const wp_proj *p, const double d[3], int *plane,
                     double *x, double *y, double J[2][3])
{
    double ax = fabs(d[0]), ay = d[1], az = fabs(d[2]);
    if (ay < 0 || (ax == 0 && ay == 0 && az == 0))
        return false;
    const part *q;
    if (ay >= ax && ay >= az)
        q = &parts[0];
    else if (az >= ax)
        q = d[2] > 0 ? &parts[1] : &parts[2];
    else
        q = d[0] > 0 ? &parts[3] : &parts[4];
    double m = dot(q->M, d), ra = dot(q->A, d) / m, rb = dot(q->B, d) / m;
    double sa = p->width / 4.0, sb = p->height / 4.0;
    *plane = 0;
    *x = (ra + q->ca + 2) * sa;
    *y = (rb + q->cb + 2) * sb;
    if (J)
        for (int i = 0; i < 3; i++) {
            J[0][i] = (q->A[i] - ra * q->M[i]) / m * sa;
            J[1][i] = (q->B[i] - rb * q->M[i]) / m * sb;
        }
    return true;
}

const wp_proj_class wp_proj_halfcube = {
    .name = "halfcube",
    .description = "upper half of a cube, 2N×2N: +Y face in the centre, side faces' upper halves around it",
    .planes = 1,
    .border = WP_BORDER_GEOMETRIC,
    .solid_angle = 2 * M_PI,
    .default_size = default_size,
    .to_dir = to_dir,
    .from_dir = from_dir,
};
