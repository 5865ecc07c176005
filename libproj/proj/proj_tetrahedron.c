/* proj_tetrahedron.c — the sphere projected from its centre onto a
 * regular tetrahedron and the tetrahedron unfolded into a 2:1 frame, as
 * FFmpeg v360's `tetrahedron` lays it out (v360's documentation names
 * the format only; the net below is derived from its behaviour and
 * checked against it pixel for pixel by tests/test_proj_ffmpeg.c).
 *
 * The tetrahedron has its vertices at (1, 1, −1), (1, −1, 1), (−1, 1, 1)
 * and (−1, −1, −1) and its faces where max_k n_k·q = 1 for the normals
 * n_k = (−1, −1, −1), (−1, 1, 1), (1, −1, 1), (1, 1, −1). With
 * u = x/W, v = y/H ∈ [0, 1], the point q(u, v) of its surface is
 *
 *     q_x = 1 − 4u (u < ½), 4u − 3 (u ≥ ½);   q_y = 2v − 1;
 *     q_z = 2·|1 − |1 − 2u + v|| − 1
 *
 * piecewise linear, so each piece of the net is a flat triangle and
 * d = q/|q| a perspective face (face.c gives both Jacobians). As in
 * v360, the frame's centre shows −X, the front (+Z) is at three quarters
 * of its width, the back at one quarter, and the nadir at the top. The
 * inverse finds the face from the normals, u from q_x (the half whose
 * q_z agrees) and v from q_y.
 */
#include "proj/face.h"
#include "wp_proj.h"

#include <math.h>

static void default_size(int size, int *w, int *h)
{
    *w = 2 * size;
    *h = size;
}

static double sgn(double a)
{
    return a < 0 ? -1 : 1;
}

/* q(u, v) and its derivatives along u and v. */
static void surface(double u, double v, double q[3], double qu[3], double qv[3])
{
    bool left = u < 0.5;
    double w = 1 - 2 * u + v, a = 1 - fabs(w), dz = 2 * sgn(a) * -sgn(w);
    q[0] = left ? 1 - 4 * u : 4 * u - 3;
    q[1] = 2 * v - 1;
    q[2] = 2 * fabs(a) - 1;
    qu[0] = left ? -4 : 4;
    qu[1] = 0;
    qu[2] = -2 * dz;
    qv[0] = 0;
    qv[1] = 2;
    qv[2] = dz;
}

static bool to_dir(const wp_proj *p, int plane, double x, double y, double d[3],
                   double J[3][2])
{
    (void)plane;
    if (!(x >= 0 && x <= p->width && y >= 0 && y <= p->height))
        return false;
    double q[3], qu[3], qv[3];
    surface(x / p->width, y / p->height, q, qu, qv);
    wp__face_dir(q, qu, qv, 0, 0, 1.0 / p->width, 1.0 / p->height, d, J);
    return true;
}

static const double normal[4][3] = {{-1, -1, -1}, {-1, 1, 1}, {1, -1, 1}, {1, 1, -1}};

static bool from_dir(const wp_proj *p, const double d[3], int *plane, double *x,
                     double *y, double J[2][3])
{
    int f = 0;
    double best = -INFINITY;
    for (int k = 0; k < 4; k++) {
        double s = normal[k][0] * d[0] + normal[k][1] * d[1] + normal[k][2] * d[2];
        if (s > best) {
            best = s;
            f = k;
        }
    }
    /* q_x = d·U/d·F and q_y = d·V/d·F on the face. */
    static const double U[3] = {1, 0, 0}, V[3] = {0, 1, 0};
    double a, b, G[2][3];
    if (!wp__face_coords(normal[f], U, V, d, &a, &b, J ? G : NULL))
        return false;
    double v = 0.5 * (1 + b), qz = d[2] / best;
    double u1 = 0.25 * (1 - a), u2 = 0.25 * (a + 3), q[3], qu[3], qv[3];
    surface(u1, v, q, qu, qv);
    double e1 = fabs(q[2] - qz);
    surface(u2, v, q, qu, qv);
    bool left = e1 <= fabs(q[2] - qz);
    double u = left ? u1 : u2;
    *plane = 0;
    *x = u * p->width;
    *y = v * p->height;
    for (int i = 0; J && i < 3; i++) {
        J[0][i] = (left ? -0.25 : 0.25) * G[0][i] * p->width;
        J[1][i] = 0.5 * G[1][i] * p->height;
    }
    return true;
}

const wp_proj_class wp_proj_tetrahedron = {
    .name = "tetrahedron",
    .description = "the sphere on a tetrahedron, unfolded into a 2:1 frame (v360's)",
    .planes = 1,
    .border = WP_BORDER_CLAMP,
    .default_size = default_size,
    .to_dir = to_dir,
    .from_dir = from_dir,
};
