/* face.c — a perspective face's directions and coordinates (see face.h).
 *
 * ∂d = (I − d dᵀ) ∂q / |q| with ∂q/∂a = U, ∂q/∂b = V; and ∂a/∂d =
 * (U − a·F) / (d·F), the same for b with V.
 */
#include "proj/face.h"

#include <math.h>

static double dot(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

void wp__face_dir(const double F[3], const double U[3], const double V[3], double a,
                  double b, double ka, double kb, double d[3], double J[3][2])
{
    double q[3];
    for (int i = 0; i < 3; i++)
        q[i] = F[i] + a * U[i] + b * V[i];
    double inv = 1 / sqrt(dot(q, q));
    for (int i = 0; i < 3; i++)
        d[i] = q[i] * inv;
    if (!J)
        return;
    double du = dot(d, U), dv = dot(d, V);
    for (int i = 0; i < 3; i++) {
        J[i][0] = (U[i] - d[i] * du) * ka * inv;
        J[i][1] = (V[i] - d[i] * dv) * kb * inv;
    }
}

bool wp__face_coords(const double F[3], const double U[3], const double V[3],
                     const double d[3], double *a, double *b, double G[2][3])
{
    double f = dot(d, F);
    if (!(f > 0))
        return false;
    *a = dot(d, U) / f;
    *b = dot(d, V) / f;
    for (int i = 0; G && i < 3; i++) {
        G[0][i] = (U[i] - *a * F[i]) / f;
        G[1][i] = (V[i] - *b * F[i]) / f;
    }
    return true;
}
