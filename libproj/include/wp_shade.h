/* wp_shade.h — spheres shaded from a world projection: Greene's Figure 8.
 *
 * Each sphere reflects dc·D(n) + sc·S, with n the surface normal:
 *
 *   D  the diffuse illumination (wp_convolve.h: E(n)/π), a small table
 *      indexed by the normal and read with bilinear interpolation;
 *   S  the specular illumination, the environment filtered over the
 *      pixel's reflection cone: the reflected rays through the pixel's
 *      four corners give the cone's two axes (du, dv: the mean differences
 *      of the corner directions across and down the pixel), and the cone
 *      is filtered with wp_source_sample_footprint — with EWA inside the
 *      cube's mip pyramid, blending two levels (Greene's hybrid filter).
 *      A sphere may add a gloss angle g: the cone's footprint is widened
 *      by a circle of radius tan g (covariances add), a blurred mirror.
 *
 * Geometry. An orthographic camera looks along +Z (the front) with +Y up,
 * so the image's right is −X: the world as every other view in this
 * library shows it, from inside. On a sphere of radius ρ pixels centred in
 * its cell, the pixel position (sx, sy) ∈ unit disc (sx right, sy up) has
 * the normal n = sx·(−X) + sy·(+Y) + √(1 − sx² − sy²)·(−Z); the view ray
 * d = +Z reflects to r = d − 2(d·n)n, so the sphere's centre shows −Z
 * (behind the camera) and its rim +Z. The view rotation R (yaw, pitch,
 * roll as wp_rotation_from_ypr defines them) turns the camera: every
 * direction is looked up at R·direction.
 *
 * Refraction (`ior` > 0): the environment along the ray refracted once at
 * the sphere's front surface, by Snell's law with relative index 1/ior,
 * the exit ignored (the usual environment-map approximation; a solid ball
 * would turn the ray a second time). It replaces r in S.
 *
 * Pixels. Cells are size × size, side by side in sphere order; the sphere
 * of radius 0.9·size/2 (radius_fraction) sits in the middle of its cell.
 * A pixel's coverage by the disc (8 × 8 sub-samples at the rim) is its
 * alpha; colour is associated with it (premultiplied, as EXR keeps it),
 * and pixels on the rim are shaded at the centroid of their covered part.
 * Outside the spheres every channel is zero, or the background colour at
 * full alpha.
 */
#ifndef WP_SHADE_H
#define WP_SHADE_H

#include <stdbool.h>

#include "wp_resample.h"

#ifdef __cplusplus
extern "C" {
#endif

#define WP_SHADE_MAX_SPHERES 64

typedef struct wp_shade_sphere {
    double dc, sc;  /* diffuse and specular coefficients */
    double gloss;   /* extra cone half-angle, degrees (0: mirror) */
} wp_shade_sphere;

typedef struct wp_shade_options {
    int size;                 /* cell edge in pixels (default 128) */
    double radius_fraction;   /* sphere radius / half the cell (default 0.9) */
    wp_filter filter;         /* specular lookups (default EWA) */
    double rotation[3][3];    /* view orientation (default identity) */
    double ior;               /* 0: reflection (default); > 0: refraction */
    double scale;             /* multiplies every colour (default 1) */
    bool background;          /* false: transparent outside the spheres */
    float background_rgb[3];  /* linear */
    int threads;              /* 0: one per core */
    wp_progress_fn progress;  /* may be NULL */
    void *progress_user;
} wp_shade_options;

void wp_shade_options_init(wp_shade_options *opt);

/* The default row: five spheres from (dc, sc) = (1, 0) to (0, 1). */
int wp_shade_default_spheres(wp_shade_sphere out[WP_SHADE_MAX_SPHERES]);

/* Renders `count` spheres side by side into a new image of
 * (count · size) × size pixels. `diffuse` gives D by the normal (read with
 * bilinear interpolation; a function source is evaluated at n),
 * `specular` gives S (with EWA it needs its pyramid). Both must have the
 * same channel count C; the image has the first `colour` of them (C when
 * colour ≤ 0; pass C − 1 to drop an input's trailing alpha) and, without
 * a background, an alpha channel after them. */
wp_status wp_shade_render(const wp_source *diffuse, const wp_source *specular,
                          const wp_shade_sphere *spheres, int count, int colour,
                          const wp_shade_options *opt, wp_image **out,
                          wp_error *err);

struct wp_sh;
/* D as a table: the diffuse value of the SH coefficients at the pixel
 * centres of a (2·height) × height latlong (diffusemap's default output
 * for height 32), as a source to pass to wp_shade_render. */
wp_status wp_shade_diffuse_table(wp_source **out, const struct wp_sh *sh, int height,
                                 wp_error *err);

/* The geometry above, for tests and callers that trace their own rays:
 * the normal and the view direction (both already rotated by R) at a
 * position of a sphere, (sx, sy) in the unit disc. */
void wp_shade_normal(const wp_shade_options *opt, double sx, double sy,
                     double n[3], double view[3]);
/* The reflected (ior 0) or refracted direction for a unit view d and
 * normal n. */
void wp_shade_bounce(double ior, const double d[3], const double n[3],
                     double out[3]);

#ifdef __cplusplus
}
#endif
#endif
