/* azimuthal.h — PRIVATE to libproj: the geometry shared by every
 * projection that maps a disc to directions around an axis (Debevec's
 * angular map, the mirror ball, fisheye lenses).
 *
 * A point of the disc has normalised coordinates (a, b), a to the right and
 * b up, at radius r = √(a² + b²); it shows the direction at angle θ(r) from
 * the axis, in the direction of (a, b):
 *
 *     dir = cos θ · axis + sin θ · (a·right + b·up) / r
 *
 * Each projection supplies its radial law θ(r) and inverse r(θ), with
 * derivatives, and the frame (axis, right, up: a right-handed view from
 * inside looking along the axis: right × up = −axis).
 */
#ifndef WP_AZIMUTHAL_H
#define WP_AZIMUTHAL_H

#include <stdbool.h>

typedef struct wp__radial {
    double (*theta)(double r, double *dtheta_dr);
    double (*radius)(double theta, double *dr_dtheta);
    double rmax; /* the disc's edge, in normalised units */
} wp__radial;

typedef struct wp__frame {
    double axis[3], right[3], up[3];
} wp__frame;

/* The frame of a view straight ahead: axis +Z, right −X, up +Y. */
extern const wp__frame wp__frame_front;

/* (a, b) → unit direction; J gets ∂dir/∂a, ∂dir/∂b. False outside the
 * disc. */
bool wp__azimuthal_to_dir(const wp__radial *law, const wp__frame *fr,
                          double a, double b, double dir[3], double J[3][2]);

/* Direction (any length) → (a, b); J gets ∂(a, b)/∂dir. False where the
 * law has no radius for the angle (beyond a fisheye's field of view). */
bool wp__azimuthal_from_dir(const wp__radial *law, const wp__frame *fr,
                            const double d[3], double *a, double *b,
                            double J[2][3]);

/* The usual placement of a disc in a plane: centred, radius half the
 * shorter side; pixel (x, y) ↔ (a, b). */
void wp__disc_to_ab(int w, int h, double x, double y, double *a, double *b,
                    double *scale);
void wp__ab_to_disc(int w, int h, double a, double b, double *x, double *y,
                    double *scale);

/* to_dir and from_dir of a projection whose plane holds one centred disc
 * (radius half the shorter side) under a radial law and frame; the
 * _class forms take the law from the class (its `law`, a wp__radial) and
 * look straight ahead (wp__frame_front): the whole of proj_angular.c's
 * and proj_mirrorball.c's geometry. */
struct wp_proj;
bool wp__disc_class_to_dir(const struct wp_proj *p, int plane, double x, double y,
                           double dir[3], double J[3][2]);
bool wp__disc_class_from_dir(const struct wp_proj *p, const double d[3], int *plane,
                             double *x, double *y, double J[2][3]);
bool wp__disc_to_dir(const wp__radial *law, const wp__frame *fr,
                     const struct wp_proj *p, double x, double y, double dir[3],
                     double J[3][2]);
bool wp__disc_from_dir(const wp__radial *law, const wp__frame *fr,
                       const struct wp_proj *p, const double d[3], double *x,
                       double *y, double J[2][3]);

#endif
