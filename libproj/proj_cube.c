/* proj_cube.c — the cube: six 90° perspective faces (OpenEXR's ENVMAP_CUBE).
 *
 * A direction projects onto the face of its largest component with one
 * division, no trigonometry: u = d·U / d·F, v = d·V / d·F, and the face's
 * pixel position is ((u + 1)·N/2, (v + 1)·N/2). Faces are oriented as
 * ImfEnvmap.h draws them (table in wp_proj.h). A position beyond a face's
 * edge extends the face's plane, which is how borders are copied from the
 * neighbouring faces.
 */
#include "fastmath.h"
#include "wp_proj.h"

#include <math.h>

/* F, U (right), V (down) of each face, in face order +X −X +Y −Y +Z −Z. */
static const double basis[6][3][3] = {
    {{1, 0, 0}, {0, 0, 1}, {0, -1, 0}},
    {{-1, 0, 0}, {0, 0, -1}, {0, -1, 0}},
    {{0, 1, 0}, {1, 0, 0}, {0, 0, -1}},
    {{0, -1, 0}, {1, 0, 0}, {0, 0, 1}},
    {{0, 0, 1}, {-1, 0, 0}, {0, -1, 0}},
    {{0, 0, -1}, {1, 0, 0}, {0, -1, 0}},
};

static double dot(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static void default_size(int size, int *w, int *h)
{
    *w = size;
    *h = size;
}

/* d = q/|q|: ∂d = (I − d dᵀ) ∂q / |q|, with ∂q/∂x = su·U. */
static inline void to_jacobian(const double b[3][3], const double d[3], double inv,
                               double su, double sv, double J[3][2])
{
    double du = dot(d, b[1]), dv = dot(d, b[2]);
    for (int i = 0; i < 3; i++) {
        J[i][0] = (b[1][i] - d[i] * du) * inv * su;
        J[i][1] = (b[2][i] - d[i] * dv) * inv * sv;
    }
}

static bool to_dir(const wp_proj *p, int plane, double x, double y,
                   double d[3], double J[3][2])
{
    const double(*b)[3] = basis[plane];
    double su = 2.0 / p->width, sv = 2.0 / p->height;
    double u = x * su - 1.0, v = y * sv - 1.0;
    double q[3];
    for (int i = 0; i < 3; i++)
        q[i] = b[0][i] + u * b[1][i] + v * b[2][i];
    double inv = 1.0 / sqrt(dot(q, q));
    for (int i = 0; i < 3; i++)
        d[i] = q[i] * inv;
    if (J)
        to_jacobian(b, d, inv, su, sv, J);
    return true;
}

static inline int face_of(const double d[3])
{
    double ax = fabs(d[0]), ay = fabs(d[1]), az = fabs(d[2]);
    if (ax >= ay && ax >= az)
        return d[0] >= 0 ? 0 : 1;
    if (ay >= az)
        return d[1] >= 0 ? 2 : 3;
    return d[2] >= 0 ? 4 : 5;
}

int wp__cube_face_of(const double d[3]) { return face_of(d); }

static bool from_dir(const wp_proj *p, const double d[3], int *plane,
                     double *x, double *y, double J[2][3])
{
    if (d[0] == 0 && d[1] == 0 && d[2] == 0)
        return false;
    int f = face_of(d);
    const double(*b)[3] = basis[f];
    double ma = dot(d, b[0]);
    double u = dot(d, b[1]) / ma, v = dot(d, b[2]) / ma;
    double hx = 0.5 * p->width, hy = 0.5 * p->height;
    *plane = f;
    *x = (u + 1.0) * hx;
    *y = (v + 1.0) * hy;
    if (J) {
        for (int i = 0; i < 3; i++) {
            J[0][i] = hx * (b[1][i] - u * b[0][i]) / ma;
            J[1][i] = hy * (b[2][i] - v * b[0][i]) / ma;
        }
    }
    return true;
}

WP__ROW_CLONES static void to_dir_row(const wp_proj *p, int plane, double x0, double step,
                       double y, int n, double *dx, double *dy, double *dz,
                       unsigned char *valid, double (*J)[3][2])
{
    const double(*b)[3] = basis[plane];
    double su = 2.0 / p->width, sv = 2.0 / p->height, v = y * sv - 1.0;
    double r[3]; /* F + v·V, the row's fixed part */
    for (int k = 0; k < 3; k++)
        r[k] = b[0][k] + v * b[2][k];
    for (int i = 0; i < n; i++) {
        double u = (x0 + i * step) * su - 1.0;
        double q0 = r[0] + u * b[1][0], q1 = r[1] + u * b[1][1],
               q2 = r[2] + u * b[1][2];
        double inv = 1.0 / sqrt(q0 * q0 + q1 * q1 + q2 * q2);
        dx[i] = q0 * inv;
        dy[i] = q1 * inv;
        dz[i] = q2 * inv;
        valid[i] = 1;
    }
    for (int i = 0; J && i < n; i++) {
        const double d[3] = {dx[i], dy[i], dz[i]};
        double u = (x0 + i * step) * su - 1.0;
        double q0 = r[0] + u * b[1][0], q1 = r[1] + u * b[1][1],
               q2 = r[2] + u * b[1][2];
        to_jacobian(b, d, 1.0 / sqrt(q0 * q0 + q1 * q1 + q2 * q2), su, sv, J[i]);
    }
}

static void from_dir_row(const wp_proj *p, int n, const double *dx,
                         const double *dy, const double *dz, int *plane,
                         double *x, double *y, unsigned char *valid,
                         double (*J)[2][3])
{
    double hx = 0.5 * p->width, hy = 0.5 * p->height;
    for (int i = 0; i < n; i++) {
        const double d[3] = {dx[i], dy[i], dz[i]};
        int f = face_of(d);
        const double(*b)[3] = basis[f];
        double ma = dot(d, b[0]);
        double inv = ma > 0 ? 1.0 / ma : 0; /* 0 only for the zero vector */
        double u = dot(d, b[1]) * inv, v = dot(d, b[2]) * inv;
        plane[i] = f;
        x[i] = (u + 1.0) * hx;
        y[i] = (v + 1.0) * hy;
        valid[i] = ma > 0;
        if (J)
            for (int k = 0; k < 3; k++) {
                J[i][0][k] = hx * (b[1][k] - u * b[0][k]) * inv;
                J[i][1][k] = hy * (b[2][k] - v * b[0][k]) * inv;
            }
    }
}

const wp_proj_class wp_proj_cube = {
    .name = "cube",
    .description = "cube map: six 90-degree faces (layout chosen with --layout)",
    .planes = 6,
    .border = WP_BORDER_GEOMETRIC,
    .default_size = default_size,
    .to_dir = to_dir,
    .from_dir = from_dir,
    .to_dir_row = to_dir_row,
    .from_dir_row = from_dir_row,
};
