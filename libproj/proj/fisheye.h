/* fisheye.h — PRIVATE to libproj: what the lens projections share (see
 * wp_fisheye.h for the model and the parameters).
 *
 * A lens file supplies only its radial law, as ρ ∝ g(θ) and the inverse
 * θ = g⁻¹(u); this file turns pixels into the angular disc of azimuthal.h
 * (the point at angle θ from the axis placed at distance θ from the centre)
 * and lets azimuthal.c do the directions, chaining the Jacobians.
 */
#ifndef WP_FISHEYE_PRIVATE_H
#define WP_FISHEYE_PRIVATE_H

#include "wp_fisheye.h"

typedef struct wp__lens {
    /* ρ ∝ g(θ), with g'(θ); θ in radians. */
    double (*g)(const wp_proj *p, double th, double *dg);
    /* θ = g⁻¹(u) with dθ/du; NAN where there is none. */
    double (*ginv)(const wp_proj *p, double u, double *dth);
    double max_fov; /* degrees the law can reach */
    bool absolute;  /* ρ = g(θ) in pixels when coefficients are given */
    /* Optional (NULL: the identity): M such that the pixel offset from the
     * centre, (x − cx, cy − y), is M·(a, b) for (a, b) the point of the
     * radially symmetric plane the law applies to (a camera matrix's
     * aspect, OCamCalib's affine terms). */
    void (*affine)(const wp_proj *p, double M[2][2]);
} wp__lens;

bool wp__fisheye_to_dir(const wp__lens *lens, const wp_proj *p, double x,
                        double y, double d[3], double J[3][2]);
bool wp__fisheye_from_dir(const wp__lens *lens, const wp_proj *p,
                          const double d[3], int *plane, double *x, double *y,
                          double J[2][3]);
/* to_dir and from_dir of every lens class: the lens is the class's law. */
bool wp__fisheye_class_to_dir(const wp_proj *p, int plane, double x, double y,
                              double d[3], double J[3][2]);
bool wp__fisheye_class_from_dir(const wp_proj *p, const double d[3], int *plane,
                                double *x, double *y, double J[2][3]);
void wp__fisheye_default_size(int size, int *w, int *h);
/* The lens of a class (NULL for other classes). */
const wp__lens *wp__fisheye_lens(const wp_proj_class *cls);

/* What every lens class shares (one plane, clamped borders, the lens's
 * law through this file's forms); a lens file adds its name and
 * description. */
#define WP__LENS_CLASS_FIELDS(law_)                                            \
    .planes = 1, .border = WP_BORDER_CLAMP,                                    \
    .solid_angle = 2 * M_PI, /* at the default 180° */                         \
    .default_size = wp__fisheye_default_size, .to_dir = wp__fisheye_class_to_dir, \
    .from_dir = wp__fisheye_class_from_dir, .law = &(law_)

#endif
