/* wp_sh.h — spherical harmonics: projection of an environment with true
 * texel solid angles, and irradiance from the coefficients (Ramamoorthi &
 * Hanrahan 2001, "An Efficient Representation for Irradiance Environment
 * Maps").
 *
 * Basis. Real spherical harmonics, orthonormal over the sphere
 * (∫ Y_lm Y_l'm' dω = δ), without the Condon-Shortley phase, evaluated in
 * our world frame (x, y, z) of a unit direction — the same as Ramamoorthi
 * & Hanrahan's table up to which axis is which. With θ the angle from +Z and
 * φ the azimuth from +X toward +Y:
 *
 *     Y_lm = K_lm P_l^|m|(cos θ) · { √2 cos(mφ)  m > 0
 *                                    1           m = 0
 *                                    √2 sin(|m|φ) m < 0 },
 *     K_lm = √((2l+1)/(4π) · (l−|m|)!/(l+|m|)!),
 *
 * P_l^m the associated Legendre functions with P_m^m = (2m−1)!! sin^m θ.
 * For l ≤ 2 this is exactly their list: Y00 = 0.282095, Y1−1 = 0.488603 y,
 * Y10 = 0.488603 z, Y11 = 0.488603 x, Y2−2 = 1.092548 xy, Y2−1 =
 * 1.092548 yz, Y20 = 0.315392 (3z² − 1), Y21 = 1.092548 xz, Y22 =
 * 0.546274 (x² − y²). Coefficients are indexed l(l+1) + m: by l, then m
 * from −l to l.
 *
 * Their frame is the light probe's: +x the image's right, +y up, +z the
 * probe's centre. Ours (ImfEnvmap.h) has the probe's centre at +Z and the
 * image's right at −X, so x_theirs = −X and their coefficients are ours
 * with the sign of every term odd in x flipped (m = 1 of l = 1: Y11; for
 * l = 2, Y2−2 and Y21).
 *
 * Irradiance (their eq. 7–9): E(n) = Σ A_l L_lm Y_lm(n) with A_0 = π,
 * A_1 = 2π/3, A_l = 0 for odd l > 1, and for even l ≥ 2
 * A_l = 2π (−1)^(l/2−1) / ((l+2)(l−1)) · l! / (2^l ((l/2)!)²)
 * (A_2 = π/4). The stored diffuse value is D(n) = E(n)/π (wp_convolve.h).
 */
#ifndef WP_SH_H
#define WP_SH_H

#include "wp_convolve.h"

#ifdef __cplusplus
extern "C" {
#endif

#define WP_SH_MAX_ORDER 8
#define WP_SH_MAX_COEFFS ((WP_SH_MAX_ORDER + 1) * (WP_SH_MAX_ORDER + 1))
#define WP_SH_MAX_CHANNELS 16

static inline int wp_sh_count(int order) { return (order + 1) * (order + 1); }

/* The basis at a unit direction: Y[wp_sh_count(order)]. */
void wp_sh_basis(int order, const double dir[3], double *Y);

/* A_l of the clamped cosine (see above). */
double wp_sh_cosine_factor(int l);

/* The radiance coefficients L_lm of an environment, per channel. */
typedef struct wp_sh {
    int order, channels;
    double c[WP_SH_MAX_COEFFS][WP_SH_MAX_CHANNELS];
} wp_sh;

/* Σ over texels of L · Y_lm · solid angle. order 0 … WP_SH_MAX_ORDER,
 * at most WP_SH_MAX_CHANNELS channels. */
wp_status wp_sh_project(const wp_texels *t, int order, wp_sh *sh, wp_error *err);
/* The same from every texel of an image source, with no texel list (the
 * fast path: one pass over the pixels). */
wp_status wp_sh_project_source(const wp_source *src, int order, wp_sh *sh,
                               wp_error *err);

/* D(n) = E(n)/π from the coefficients, for a unit normal. */
void wp_sh_diffuse(const wp_sh *sh, const double n[3], float *out);

/* The radiance L(ω) the coefficients represent (a truncated series). */
void wp_sh_radiance(const wp_sh *sh, const double dir[3], float *out);

/* A function source (wp_source_create_fn) whose value at a direction n is
 * D(n) from the coefficients: render it into any projection with the
 * engine. sh must outlive the source. */
wp_status wp_sh_diffuse_source(wp_source **out, const wp_sh *sh, wp_error *err);

/* The coefficients as JSON (a malloc'd string the caller frees):
 * {"order", "quantity": "radiance", "frame", "channels", "coefficients":
 * [[c0, c1, ...] per coefficient], "irradiance": A_l·L_lm, "cosine_factors"
 * per l}. channel_names may be NULL. */
wp_status wp_sh_to_json(const wp_sh *sh, const char *const *channel_names,
                        char **out, wp_error *err);

/* The first nine coefficients (order ≥ 2; RGB: one channel is spread to
 * three, more than three are cut) in the forms engines read, as a
 * malloc'd string:
 *
 *   FILAMENT  cmgen's sh.txt: nine lines "(r, g, b); // L00, irradiance,
 *             pre-scaled base", in Filament's shader order (1, y, z, x, xy,
 *             yz, 3z² − 1, xz, x² − y²): each is (A_l/π)·K_lm·L_lm, the
 *             cosine lobe and the basis constants folded in, so that the
 *             polynomial sum is D(n) = E(n)/π directly; in the KTX/GL
 *             cube-map frame of the cubes written here (x = −X).
 *   THREE     three.js ObjectLoader JSON of a LightProbe: "sh" the 27
 *             radiance coefficients L_lm (orthonormal basis, nothing
 *             folded: three.js applies the cosine lobe itself), in
 *             three.js's world frame, which is ours (its cube textures are
 *             sampled at (−x, y, z)).
 *   C, GLSL   an array of nine RGB triples, pre-scaled as FILAMENT but in
 *             worldproj's frame, the formula in a comment. */
typedef enum wp_sh_format {
    WP_SH_FILAMENT,
    WP_SH_THREE,
    WP_SH_C,
    WP_SH_GLSL
} wp_sh_format;

/* "filament", "three", "c", "glsl"; -1 for another name. */
int wp_sh_format_parse(const char *name);

wp_status wp_sh_to_engine(const wp_sh *sh, wp_sh_format format, char **out, wp_error *err);

#ifdef __cplusplus
}
#endif
#endif
