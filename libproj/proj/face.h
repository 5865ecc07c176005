/* face.h — PRIVATE to libproj: a perspective face F + a·U + b·V, the
 * geometry the projections made of cube-like faces share (EAC, the
 * barrel's caps).
 */
#ifndef WP_FACE_H
#define WP_FACE_H

#include <stdbool.h>

/* d = q/|q| for q = F + a·U + b·V; with J, its columns ∂d/∂a·ka and
 * ∂d/∂b·kb (ka, kb: the derivatives of a and b along the caller's x, y). */
void wp__face_dir(const double F[3], const double U[3], const double V[3], double a,
                  double b, double ka, double kb, double d[3], double J[3][2]);

/* a = d·U / d·F, b = d·V / d·F for d of any length; with G, the rows
 * ∂a/∂d and ∂b/∂d. False when d is not in front of the face. */
bool wp__face_coords(const double F[3], const double U[3], const double V[3],
                     const double d[3], double *a, double *b, double G[2][3]);

#endif
