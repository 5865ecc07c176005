/* wp_convolve.h — convolutions on the sphere, done the slow and certain
 * way: the exact cosine convolution (diffuse illumination) and glossy lobes,
 * summed over texels with their true solid angles.
 *
 * A texel list is an environment as a set of (direction, solid angle,
 * value): every texel of an image source, its direction that of its centre
 * and its solid angle |∂d/∂x × ∂d/∂y| from the projection's analytic
 * Jacobian (one pixel's area on the unit sphere, to second order in the
 * pixel size). Texels without a direction (outside a disc map) are left
 * out. Sums over the list are integrals over the sphere.
 *
 * Diffuse illumination. For a unit normal n, the irradiance is
 *
 *     E(n) = ∫ L(ω) max(0, n·ω) dω,
 *
 * and the value this library stores is D(n) = E(n) / π: the outgoing
 * radiance of a white (albedo 1) Lambertian surface with normal n. A
 * constant environment of radiance L gives D = L. This is Greene's
 * diffuse map up to his normalisation.
 *
 * Glossy lobes, rotationally symmetric about an axis r (the reflected
 * direction), each a weight of c = r·ω normalised over the sphere:
 *
 *   phong  w(c) = max(0, c)^s                       (cosine power s)
 *   ggx    w(c) = D(h) · max(0, c), cos θh = √((1 + c)/2),
 *          D = α² / (π ((cos θh)² (α² − 1) + 1)²), α = roughness²
 *          (the GGX/Trowbridge-Reitz distribution with n = v = r, weighted
 *          by n·l: Karis's split-sum prefilter)
 *   charlie w(c) = D_c(h) · max(0, c), sin² θh = (1 − c)/2,
 *          D_c = (2 + 1/α) sin(θh)^(1/α) / 2π, α = max(roughness², 0.01)
 *          (Estevez & Kulla's sheen distribution with n = v = r, weighted
 *          by n·l, as glTF-IBL-Sampler prefilters it: a ring that moves
 *          toward the horizon as the roughness falls)
 *
 * and the filtered value is ∫ w L dω / ∫ w dω.
 */
#ifndef WP_CONVOLVE_H
#define WP_CONVOLVE_H

#include <stddef.h>

#include "wp_resample.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct wp_texels {
    size_t count;
    int channels;
    float *dir;    /* 3 per texel, unit */
    float *weight; /* solid angle, steradians */
    float *value;  /* channels per texel */
} wp_texels;

/* The directions (3 per texel) and solid angles of the texels of row y of
 * a plane of proj; omega is 0 where a texel has no direction. */
void wp_texel_row(const wp_proj *proj, int plane, int y, double *dir, double *omega);

/* Every texel of an image source (not a function source). */
wp_status wp_texels_create(wp_texels **out, const wp_source *src, wp_error *err);
/* src as a cube of face `face` (out[6] created here), each texel the mean
 * of src over its area: a grid of bilinear samples at least as dense as
 * src's texels, or src's own texels where the grids match. No pyramid, no
 * blur beyond the texel. threads: 0 for one per core. */
wp_status wp_cube_area_mean(const wp_source *src, int face, int threads,
                            wp_image *out[6], wp_error *err);
/* The texels of wp_cube_area_mean(src, face) (for low-frequency results
 * such as diffuse maps). */
wp_status wp_texels_create_reduced(wp_texels **out, wp_source *src, int face,
                                   int threads, wp_error *err);
void wp_texels_destroy(wp_texels *t);

/* D(n) = E(n)/π by the exact sum over the texels. n is unit. */
void wp_convolve_diffuse(const wp_texels *t, const double n[3], float *out);

/* A function source whose value at n is D(n) by the exact sum (t must
 * outlive it): diffuse maps in any projection through the engine. */
wp_status wp_convolve_diffuse_source(wp_source **out, const wp_texels *t,
                                     wp_error *err);

typedef enum wp_lobe_kind { WP_LOBE_PHONG, WP_LOBE_GGX, WP_LOBE_CHARLIE } wp_lobe_kind;

typedef struct wp_lobe {
    wp_lobe_kind kind;
    double param; /* phong: exponent s ≥ 0; ggx, charlie: roughness in [0, 1] */
} wp_lobe;

/* The lobe's unnormalised weight at c = cos(angle from the axis). */
double wp_lobe_weight(const wp_lobe *lobe, double c);
/* The angle (radians) beyond which the weight is below e⁻² of its peak:
 * the lobe's width, for choosing samples and footprints. */
double wp_lobe_width(const wp_lobe *lobe);

/* The filtered value around a unit axis, exact over the texels (a
 * brute-force reference: cost is the texel count). A lobe narrower than
 * the texels gives the nearest texel. */
void wp_convolve_lobe(const wp_texels *t, const wp_lobe *lobe,
                      const double axis[3], float *out);

/* A frame (t, b, axis) for a unit axis: t = normalize(axis × ... ) chosen
 * so it only turns abruptly at the poles ±Y. */
void wp_lobe_frame(const double axis[3], double t[3], double b[3]);

#ifdef __cplusplus
}
#endif
#endif
