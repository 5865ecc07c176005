/* proj_tsp.c — the truncated square pyramid (Oculus's and Facebook's
 * viewport-adaptive "TSP" layout), as FFmpeg v360's `tsp` lays it out:
 * v360's documentation names the format only; the layout below is
 * derived from its behaviour and checked against it pixel for pixel by
 * tests/test_proj_ffmpeg.c.
 *
 * The cube's faces, each a perspective face (face.c), drawn into a 2:1
 * frame at unequal resolutions: the front (+Z) fills the left half at
 * full resolution, upright (+X on its left); the back (−Z) is a small
 * square in the middle of the right half, x ∈ [11/16, 13/16), y ∈
 * [3/8, 5/8) of the frame; the four side faces are trapezoids around it,
 * their long edge against the frame's edge of the right half and their
 * short edge against the back: −X on the left (x from ½), +X on the
 * right, +Y at the top, −Y at the bottom. With u = x/W, v = y/H the
 * point of the cube's surface a pixel shows is
 *
 *     front   ( 1 − 4u,  1 − 2v,  1)
 *     back    (16(u − 11/16) − 1,  1 − 8(v − 3/8),  −1)
 *     −X      (−1,  1 − 2(v − 2u + 1)/(3 − 4u),  1 − (u − ½)/(3/32))
 *     +X      ( 1,  1 − 2(v + 2u − 2)/(4u − 3),  (u − 13/16)/(3/32) − 1)
 *     +Y      (1 − 2(1 − u − v/2)/(½ − v),   1,  1 − v/(3/16))
 *     −Y      (1 − 2(½ − u + v/2)/(v − ½),  −1,  1 − (1 − v)/(3/16))
 *
 * which pieces own which pixels following v360's tests in that order
 * (the side faces' diagonals from the back's corners to the frame's).
 * The inverse takes the face the direction points to most and solves the
 * face's two coordinates for (u, v); both Jacobians are exact.
 *
 * Sources sample the layout as its six faces (pieces.h), each in its
 * bounding box (the side faces' trapezoids shaped in theirs) and
 * continuing its own map past its edges, as long as the map stays finite
 * (a side face's denominator, 3 − 4u and the like, above a fifth of its
 * value at the face's short edge).
 */
#include "proj/face.h"
#include "proj/pieces.h"
#include "wp_proj.h"

#include <math.h>

enum { FRONT, BACK, NX, PX, PY, NY };

static const double axes[6][3][3] = {
    /* F, U, V: the face and the two coordinates (d·U/d·F, d·V/d·F) */
    {{0, 0, 1}, {1, 0, 0}, {0, 1, 0}},
    {{0, 0, -1}, {1, 0, 0}, {0, 1, 0}},
    {{-1, 0, 0}, {0, 1, 0}, {0, 0, 1}},
    {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}},
    {{0, 1, 0}, {1, 0, 0}, {0, 0, 1}},
    {{0, -1, 0}, {1, 0, 0}, {0, 0, 1}},
};

static void default_size(int size, int *w, int *h)
{
    *w = 2 * size;
    *h = size;
}

static int face_of(double x, double y)
{
    if (x < 0.5)
        return FRONT;
    if (x >= 0.6875 && x < 0.8125 && y >= 0.375 && y < 0.625)
        return BACK;
    bool mid = y >= 0.375 && y < 0.625;
    if (x < 0.6875 && ((y < 0.375 && y >= 2 * (x - 0.5)) || mid ||
                       (y >= 0.625 && y <= 2 * (1 - x))))
        return NX;
    if (x >= 0.8125 && ((y < 0.375 && x >= 1 - y / 2) || mid ||
                        (y >= 0.625 && y <= 2 * x - 1)))
        return PX;
    if (y < 0.375 && ((x < 0.8125 && y < 2 * (x - 0.5)) || (x >= 0.6875 && x < 0.8125) ||
                      (x >= 0.8125 && x < 1 - y / 2)))
        return PY;
    return NY;
}

/* The surface point q at (x, y) ∈ [0, 1]² and its derivatives. */
static void surface(int f, double x, double y, double q[3], double qx[3], double qy[3])
{
    for (int i = 0; i < 3; i++)
        q[i] = qx[i] = qy[i] = 0;
    double N, D;
    switch (f) {
    case FRONT:
        q[0] = 1 - 4 * x, q[1] = 1 - 2 * y, q[2] = 1;
        qx[0] = -4, qy[1] = -2;
        break;
    case BACK:
        q[0] = 16 * (x - 0.6875) - 1, q[1] = 1 - 8 * (y - 0.375), q[2] = -1;
        qx[0] = 16, qy[1] = -8;
        break;
    case NX:
        N = y - 2 * x + 1, D = 3 - 4 * x;
        q[0] = -1, q[1] = 1 - 2 * N / D, q[2] = 1 - (x - 0.5) / 0.09375;
        qx[1] = -2 * (-2 * D + 4 * N) / (D * D), qy[1] = -2 / D, qx[2] = -1 / 0.09375;
        break;
    case PX:
        N = y + 2 * x - 2, D = 4 * x - 3;
        q[0] = 1, q[1] = 1 - 2 * N / D, q[2] = (x - 0.8125) / 0.09375 - 1;
        qx[1] = -2 * (2 * D - 4 * N) / (D * D), qy[1] = -2 / D, qx[2] = 1 / 0.09375;
        break;
    case PY:
        N = 1 - x - 0.5 * y, D = 0.5 - y;
        q[0] = 1 - 2 * N / D, q[1] = 1, q[2] = 1 - y / 0.1875;
        qx[0] = 2 / D, qy[0] = -2 * (-0.5 * D + N) / (D * D), qy[2] = -1 / 0.1875;
        break;
    default:
        N = 0.5 - x + 0.5 * y, D = y - 0.5;
        q[0] = 1 - 2 * N / D, q[1] = -1, q[2] = 1 - (1 - y) / 0.1875;
        qx[0] = 2 / D, qy[0] = -2 * (0.5 * D - N) / (D * D), qy[2] = 1 / 0.1875;
        break;
    }
}

/* Face f's map at (x, y), continued past the face while it is finite. */
static bool piece_dir(const wp_proj *p, int f, double x, double y, double d[3],
                      double J[3][2])
{
    double u = x / p->width, v = y / p->height, q[3], qx[3], qy[3];
    double D = f == NX ? 3 - 4 * u : f == PX ? 4 * u - 3 : f == PY ? 0.5 - v
             : f == NY ? v - 0.5 : 1;
    double D0 = f == NX || f == PX ? 0.25 : 0.125; /* at the short edge */
    if (!(D > 0.2 * D0))
        return false;
    surface(f, u, v, q, qx, qy);
    wp__face_dir(q, qx, qy, 0, 0, 1.0 / p->width, 1.0 / p->height, d, J);
    return true;
}

static int piece_of(const wp_proj *p, double x, double y)
{
    return face_of(x / p->width, y / p->height);
}

static bool to_dir(const wp_proj *p, int plane, double x, double y, double d[3],
                   double J[3][2])
{
    (void)plane;
    if (!(x >= 0 && x <= p->width && y >= 0 && y <= p->height))
        return false;
    return piece_dir(p, piece_of(p, x, y), x, y, d, J);
}

/* (u, v) from the face's coordinates (s, t), with ∂(u, v)/∂(s, t). */
static void position(int f, double s, double t, double *u, double *v, double K[2][2])
{
    K[0][0] = K[0][1] = K[1][0] = K[1][1] = 0;
    switch (f) {
    case FRONT:
        *u = 0.25 * (1 - s), *v = 0.5 * (1 - t);
        K[0][0] = -0.25, K[1][1] = -0.5;
        break;
    case BACK:
        *u = 0.6875 + (s + 1) / 16, *v = 0.375 + (1 - t) / 8;
        K[0][0] = 1.0 / 16, K[1][1] = -1.0 / 8;
        break;
    case NX: /* s = y, t = z */
        *u = 0.5 + (1 - t) * 0.09375;
        *v = (1 - s) * (3 - 4 * *u) / 2 + 2 * *u - 1;
        K[0][1] = -0.09375;
        K[1][0] = -(3 - 4 * *u) / 2;
        K[1][1] = (-2 * (1 - s) + 2) * K[0][1];
        break;
    case PX:
        *u = 0.8125 + (t + 1) * 0.09375;
        *v = (1 - s) * (4 * *u - 3) / 2 - 2 * *u + 2;
        K[0][1] = 0.09375;
        K[1][0] = -(4 * *u - 3) / 2;
        K[1][1] = (2 * (1 - s) - 2) * K[0][1];
        break;
    case PY: /* s = x, t = z */
        *v = (1 - t) * 0.1875;
        *u = 1 - 0.5 * *v - (1 - s) * (0.5 - *v) / 2;
        K[1][1] = -0.1875;
        K[0][0] = (0.5 - *v) / 2;
        K[0][1] = (-0.5 + (1 - s) / 2) * K[1][1];
        break;
    default:
        *v = 1 - (1 - t) * 0.1875;
        *u = 0.5 + 0.5 * *v - (1 - s) * (*v - 0.5) / 2;
        K[1][1] = 0.1875;
        K[0][0] = (*v - 0.5) / 2;
        K[0][1] = (0.5 - (1 - s) / 2) * K[1][1];
        break;
    }
}

static bool from_dir(const wp_proj *p, const double d[3], int *plane, double *x,
                     double *y, double J[2][3])
{
    double ax = fabs(d[0]), ay = fabs(d[1]), az = fabs(d[2]);
    int f;
    if (az >= ax && az >= ay)
        f = d[2] >= 0 ? FRONT : BACK;
    else if (ax >= ay)
        f = d[0] < 0 ? NX : PX;
    else
        f = d[1] > 0 ? PY : NY;
    double s, t, G[2][3], u, v, K[2][2];
    if (!wp__face_coords(axes[f][0], axes[f][1], axes[f][2], d, &s, &t, J ? G : NULL))
        return false;
    position(f, s, t, &u, &v, K);
    *plane = 0;
    *x = u * p->width;
    *y = v * p->height;
    for (int i = 0; J && i < 3; i++) {
        J[0][i] = (K[0][0] * G[0][i] + K[0][1] * G[1][i]) * p->width;
        J[1][i] = (K[1][0] * G[0][i] + K[1][1] * G[1][i]) * p->height;
    }
    return true;
}

static const wp__piecewise piecewise = {&wp_proj_tsp, piece_dir, piece_of};

static const wp_proj_class piece_class = {
    .name = "tsp-faces",
    .description = "the truncated square pyramid's faces (sources only)",
    .planes = 6,
    .border = WP_BORDER_GEOMETRIC,
    .to_dir = wp__pieces_to_dir,
    .from_dir = wp__pieces_from_dir,
    .law = &piecewise,
};

static void pieces(const wp_proj *p, wp_proj *q, wp_piece pc[6])
{
    /* Each face's bounding box, [x0, x1) × [y0, y1) of the frame. */
    static const double box[6][4] = {
        [FRONT] = {0, 0.5, 0, 1},         [BACK] = {0.6875, 0.8125, 0.375, 0.625},
        [NX] = {0.5, 0.6875, 0, 1},       [PX] = {0.8125, 1, 0, 1},
        [PY] = {0.5, 1, 0, 0.375},        [NY] = {0.5, 1, 0.625, 1},
    };
    double W = p->width, H = p->height;
    for (int k = 0; k < 6; k++) {
        int x0 = wp__span_start(box[k][0] * W), y0 = wp__span_start(box[k][2] * H);
        pc[k] = (wp_piece){.dx = x0, .dy = y0, .w = wp__span_start(box[k][1] * W) - x0,
                           .h = wp__span_start(box[k][3] * H) - y0,
                           .shaped = k != FRONT && k != BACK};
    }
    wp__pieces_make(&piece_class, p, pc, q);
}

const wp_proj_class wp_proj_tsp = {
    .name = "tsp",
    .description = "truncated square pyramid: the front at full size, the back small (v360's)",
    .planes = 1,
    .border = WP_BORDER_CLAMP,
    .default_size = default_size,
    .to_dir = to_dir,
    .from_dir = from_dir,
    .pieces = pieces,
};
