/* proj_octahedral.c — the octahedral environment map (Engelhardt &
 * Dachsbacher, "Octahedron Environment Maps", VMV 2008; the form game
 * engines store, as surveyed by Cigolle et al., JCGT 2014): a direction
 * scaled to the octahedron |x| + |y| + |z| = 1, its upper half laid flat
 * as the square's inner diamond, its lower half folded out into the four
 * corners, so the whole sphere fills a square with no empty pixel.
 *
 * The zenith (+Y) is the centre; the image's right is +X and its top +Z
 * (the front), as the half cube's centre face is drawn (DESIGN.md); the
 * nadir is the four corners. With (u, v) ∈ [−1, 1]² running right and
 * up and p = d / (|d_x| + |d_y| + |d_z|):
 *
 *     p_y ≥ 0:  (u, v) = (p_x, p_z)
 *     p_y < 0:  (u, v) = ((1 − |p_z|)·sgn p_x, (1 − |p_x|)·sgn p_z)
 *
 * and back, q = (u, 1 − |u| − |v|, v) inside the diamond or ((1 − |v|)·sgn
 * u, 1 − |u| − |v|, (1 − |u|)·sgn v) outside it, d = q/|q|. Both are
 * piecewise linear before the normalisation, so the Jacobians are exact
 * and cheap. Positions beyond the square have no direction.
 */
#include "wp_proj.h"

#include <math.h>

static void default_size(int size, int *w, int *h)
{
    *w = size;
    *h = size;
}

static double sgn(double a)
{
    return a < 0 ? -1 : 1;
}

static bool to_dir(const wp_proj *p, int plane, double x, double y, double d[3],
                   double J[3][2])
{
    (void)plane;
    double u = 2 * x / p->width - 1, v = 1 - 2 * y / p->height;
    if (!(fabs(u) <= 1 && fabs(v) <= 1))
        return false;
    double su = sgn(u), sv = sgn(v), q[3], qu[3], qv[3];
    q[1] = 1 - fabs(u) - fabs(v);
    if (q[1] >= 0) {
        q[0] = u, q[2] = v;
        qu[0] = 1, qu[1] = -su, qu[2] = 0;
        qv[0] = 0, qv[1] = -sv, qv[2] = 1;
    } else {
        q[0] = (1 - fabs(v)) * su, q[2] = (1 - fabs(u)) * sv;
        qu[0] = 0, qu[1] = -su, qu[2] = -su * sv;
        qv[0] = -sv * su, qv[1] = -sv, qv[2] = 0;
    }
    double inv = 1 / sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2]);
    for (int i = 0; i < 3; i++)
        d[i] = q[i] * inv;
    if (J) {
        /* ∂d = (I − d dᵀ) ∂q / |q|, with du/dx = 2/W, dv/dy = −2/H. */
        double du = d[0] * qu[0] + d[1] * qu[1] + d[2] * qu[2];
        double dv = d[0] * qv[0] + d[1] * qv[1] + d[2] * qv[2];
        double kx = 2.0 / p->width * inv, ky = -2.0 / p->height * inv;
        for (int i = 0; i < 3; i++) {
            J[i][0] = (qu[i] - d[i] * du) * kx;
            J[i][1] = (qv[i] - d[i] * dv) * ky;
        }
    }
    return true;
}

static bool from_dir(const wp_proj *p, const double d[3], int *plane, double *x,
                     double *y, double J[2][3])
{
    double s[3] = {sgn(d[0]), sgn(d[1]), sgn(d[2])};
    double L = fabs(d[0]) + fabs(d[1]) + fabs(d[2]);
    if (!(L > 0))
        return false;
    double q[3] = {d[0] / L, d[1] / L, d[2] / L}, u, v;
    /* Rows a of ∂(u, v)/∂p, then ∂p_i/∂d_j = (δij − p_i s_j)/L. */
    double gu[3] = {0}, gv[3] = {0};
    if (d[1] >= 0) {
        u = q[0], v = q[2];
        gu[0] = 1, gv[2] = 1;
    } else {
        u = (1 - fabs(q[2])) * s[0], v = (1 - fabs(q[0])) * s[2];
        gu[2] = -s[0] * s[2], gv[0] = -s[2] * s[0];
    }
    *plane = 0;
    *x = 0.5 * p->width * (u + 1);
    *y = 0.5 * p->height * (1 - v);
    if (J) {
        double pu = gu[0] * q[0] + gu[1] * q[1] + gu[2] * q[2];
        double pv = gv[0] * q[0] + gv[1] * q[1] + gv[2] * q[2];
        for (int j = 0; j < 3; j++) {
            J[0][j] = 0.5 * p->width * (gu[j] - pu * s[j]) / L;
            J[1][j] = -0.5 * p->height * (gv[j] - pv * s[j]) / L;
        }
    }
    return true;
}

const wp_proj_class wp_proj_octahedral = {
    .name = "octahedral",
    .description = "octahedral map (Engelhardt & Dachsbacher): zenith at the centre, 1:1",
    .planes = 1,
    .border = WP_BORDER_CLAMP,
    .default_size = default_size,
    .to_dir = to_dir,
    .from_dir = from_dir,
};
