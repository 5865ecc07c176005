/* wp_prefilter.h — prefiltered cubes: six mip-map pyramids, each level a
 * cube of half the face of the one before (N, N/2, …, 1), for specular
 * lookups by reflection direction (Greene's prefiltered maps).
 *
 *   box    Greene's plain mip-maps: level 0 is the input resampled with
 *          EWA, each further level the 2 × 2 box reduction of the one
 *          above, face by face (faces of even size reduce without ever
 *          mixing faces, so there is nothing to seam).
 *   phong  level L holds the input convolved with the cosine-power lobe
 *          max(0, r·ω)^s with s = N_L², N_L the level's face: the lobe's
 *          width (≈ 1/√s rad) is then about one texel of its level, so
 *          every level is as sharp as its resolution allows (the 1-pixel
 *          level is the s = 1 cosine lobe).
 *   ggx    level L holds the GGX lobe of roughness L/(levels − 1), α =
 *          roughness² (the perceptual roughness of UE4/Karis, glTF and
 *          Filament, linear in the level; level 0 is a mirror). Tools
 *          disagree here: cmft and AMD's CubeMapGen map glossiness to a
 *          cosine power per level instead, and some engines put
 *          roughness = (L/(levels − 1))² or stop the chain early.
 *   charlie level L holds the Charlie sheen lobe (wp_convolve.h) of
 *          roughness L/(levels − 1), as glTF-IBL-Sampler's charlie
 *          distribution (KHR_materials_sheen) prefilters it; α is kept at
 *          0.01 or more, so level 0 is the lobe of roughness 0.1.
 *
 * Lobes are integrated on the sphere, deterministically, over a work cube
 * of level 0's face made from the input (each texel its area mean): a
 * walk down the work cube's own mip-map quadtree takes fine texels near
 * the lobe's axis and coarser ones farther out, each evaluated at the
 * centroid of its radiance (so a sun inside a coarse texel is placed
 * right), and stops refining once texels are small against the lobe. The
 * result is within about 1% of the integral over every texel at a cost of
 * a few hundred texels per output texel; each level is seamless across
 * face edges (lookups are by direction) and a constant stays constant.
 */
#ifndef WP_PREFILTER_H
#define WP_PREFILTER_H

#include "wp_convolve.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum wp_prefilter_kind {
    WP_PREFILTER_BOX,
    WP_PREFILTER_PHONG,
    WP_PREFILTER_GGX,
    WP_PREFILTER_CHARLIE
} wp_prefilter_kind;

/* Returns -1 for an unknown name ("box", "phong", "ggx", "charlie"). */
int wp_prefilter_parse(const char *name);
const char *wp_prefilter_name(wp_prefilter_kind k);

typedef struct wp_prefilter_options {
    wp_prefilter_kind kind;
    int face;     /* level 0's face edge: a power of two */
    int levels;   /* 0: all, down to 1 × 1 (log2 face + 1) */
    int threads;  /* 0: one per core */
    double rotation[3][3]; /* output direction d reads the input at R·d
                              (default identity) */
    wp_progress_fn progress; /* may be NULL */
    void *progress_user;
} wp_prefilter_options;

void wp_prefilter_options_init(wp_prefilter_options *opt);

/* The number of levels of a face (log2 face + 1), or 0 if face is not a
 * power of two. */
int wp_prefilter_level_count(int face);

/* The lobe of level `level` of `levels` for a face of `face` (not for
 * box). */
wp_lobe wp_prefilter_lobe(wp_prefilter_kind kind, int level, int levels, int face);

/* Fills out[L * 6 + f] with face f (ImfEnvmap order and orientation) of
 * level L, for L < *levels (set here). Builds src's pyramid if it has
 * none. */
wp_status wp_prefilter_cube(wp_source *src, const wp_prefilter_options *opt,
                            wp_image **out, int *levels, wp_error *err);

/* The split-sum BRDF table (lighting/brdf.c): for cos θv = nv and
 * perceptual roughness r (GGX α = r², height-correlated Smith
 * visibility, Schlick's Fresnel), out[0] = A and out[1] = B of the
 * reflectance F0·A + B under a white environment, and out[2] the
 * directional albedo of the Charlie sheen lobe (α = r², Neubelt's
 * visibility), each a deterministic 4096-sample integral. */
void wp_brdf_dfg(double nv, double roughness, double out[3]);

typedef enum wp_brdf_form {
    WP_BRDF_SPLIT,       /* R = A, G = B (Karis; glTF-IBL-Sampler) */
    WP_BRDF_MULTISCATTER /* R = B, G = A + B (Filament's DFG) */
} wp_brdf_form;

/* A size × size table, float RGB: column i holds nv = (i + ½)/size, row j
 * (the first row at the top) roughness (j + ½)/size; B is the sheen
 * albedo. Metadata says so (worldproj:brdf, worldproj:brdf-axes). */
wp_status wp_brdf_lut(wp_image **out, int size, wp_brdf_form form, wp_error *err);

#ifdef __cplusplus
}
#endif
#endif
