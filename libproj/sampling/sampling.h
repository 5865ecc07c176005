/* sampling.h — PRIVATE to libproj's sampling/: what its files share.
 * Padded planes and their borders (source.c), mip pyramids (pyramid.c),
 * the engine's mapped entry point and footprints (resample.c), and the
 * reconstruction filters over a padded plane (filter.c, ewa.c). Each
 * filter reads pixels around (x, y) (continuous, centres at i + ½),
 * clamping its reads to the plane's border, and writes plane->channels
 * floats. None knows which projection the plane belongs to.
 */
#ifndef WP_SAMPLING_H
#define WP_SAMPLING_H

#include "proj/layout.h"
#include <stdatomic.h>
#include <stdint.h>
#include "wp_resample.h"

#define WP__BORDER WP_IMAGE_PAD /* border of a padded plane without a pyramid */

void wp__filter_nearest(const wp_plane *p, double x, double y, float *out);
void wp__filter_bilinear(const wp_plane *p, double x, double y, float *out);
void wp__filter_bicubic(const wp_plane *p, double x, double y, float *out);
/* A separable interpolating kernel: weight fn(d) at distance d (texels),
 * zero from radius on (filter.c's table); a piecewise cubic also gives
 * its pieces, poly[k] the coefficients of c0 + c1·t + c2·t² + c3·t³ in
 * t = |d| − k on [k, k + 1) (NULL otherwise). */
#define WP__KERNEL_MAX_RADIUS 4
typedef struct wp__kernel {
    wp_filter filter;
    int radius;
    double (*fn)(double d);
    const double (*poly)[4];
} wp__kernel;
/* The kernel of filter f, or NULL for a filter that is not one. */
const wp__kernel *wp__kernel_of(wp_filter f);
/* Kernel k at (x, y), 2R × 2R taps with normalised weights (R ≤ the
 * plane's border). */
void wp__filter_kernel(const wp_plane *p, const wp__kernel *k, double x, double y,
                       float *out);
/* A row of reads by filter f (nearest, bilinear, bicubic; supersample reads
 * bilinearly): out + i·step floats gets plane pl[i]'s value at (x[i], y[i]),
 * or zeros where valid[i] is 0. */
void wp__filter_row(const wp_plane planes[], wp_filter f, int n, const int *pl,
                    const double *x, const double *y, const unsigned char *valid,
                    float *out, ptrdiff_t step);

/* wp_resample with the output placed by map[] (resample.c). */
wp_status wp__resample_mapped(const wp_source *src, const wp_proj *dst,
                              const wp__out_map map[], const wp_resample_options *opt,
                              wp_error *err);

/* The engine's EWA geometry for output pixels (x0 + i, y) of plane
 * `plane`, i < n ≤ 256: each one's input plane, position, validity and
 * Jacobian J = ∂(x, y)_in / ∂(x, y)_out through the rotation R (NULL for
 * none). For tests (resample.c). */
void wp__footprint_row(const wp_proj *in, const wp_proj *out, const double R[3][3],
                       int plane, double x0, double y, int n, int *pl, double *x,
                       double *yy, unsigned char *ok, double (*J)[2][2]);

/* Planes (source.c). plane_alloc gives an uninitialised padded plane;
 * fill_border fills plane pl's border from the interiors of all of
 * `planes` (laid out as proj, at proj's size) by proj's border rule. */
wp_status wp__plane_alloc(wp_plane *p, int width, int height, int channels,
                          int border, wp_error *err);
void wp__fill_border(const wp_proj *proj, wp_plane planes[], int pl);

/* The mip pyramid and EWA (pyramid.c, ewa.c). */
#define WP__EWA_MAX_LEVELS 32
#define WP__EWA_MAX_ECC 16.0  /* major / minor axis that chooses the level */
/* Least texels per output pixel across the minor axis at level ⌊lod⌋:
 * 4 … 8 texels across. With 2 … 4 the box-share weights ran on a level
 * whose own box filtering blurred fine detail: 1.0 dB behind supersample
 * 16 at 4:1 (latlong → cube 256), against 1.0 dB ahead with 4; and at
 * 4:1 it costs no more, as fewer pixels blend two levels. */
#define WP__EWA_MINOR 4.0
#define WP__EWA_BLEND 0.25    /* the part of each octave of lod blended into the next level */
/* Border of levels 1 and up: wider than any footprint ewa.c reads at
 * them. The level is chosen with the minor axis raised to 1/16 of the
 * major (WP__EWA_MAX_ECC), so the major axis there is under
 * 16·2·WP__EWA_MINOR = 128 texels; the footprint keeps its own minor
 * axis, raised only to one texel of the level, and the texel's width
 * then widens the support to at most about 116 texels from the centre
 * (test_ewa's ellipse() measures 116.4 over 20000 random Jacobians),
 * so 124. Level 0 is the source's own plane, border WP__BORDER. */
#define WP__EWA_BORDER 124

typedef struct wp__pyramid {
    int levels;                       /* level 0 is src->plane */
    int width[WP__EWA_MAX_LEVELS], height[WP__EWA_MAX_LEVELS];
    double sx[WP__EWA_MAX_LEVELS], sy[WP__EWA_MAX_LEVELS]; /* size / level 0's */
    wp_plane level[WP__EWA_MAX_LEVELS][6]; /* [0] unused: src->plane */
    /* Levels 0 … built − 1 exist (pyramid.c builds the others on demand,
     * wp__pyramid_ensure); failed: the status of a build that failed. */
    atomic_int built;
    wp_status failed;
    /* sharp.c's highlight floor, made on first use (wp__ewa_sharp_floor):
     * 2³² + the float's bits, 0 before. */
    _Atomic uint64_t sharp_floor;
} wp__pyramid;

/* Builds src's pyramid levels up to `level` (capped at the last) where
 * they do not exist yet; safe from several threads. Readers of level L
 * call it first (resample.c: the engine's rows and single samples). */
wp_status wp__pyramid_ensure(const wp_source *src, int level, wp_error *err);
/* The number of levels that exist (1 without a pyramid), for tests. */
int wp__pyramid_built(const wp_source *src);

/* What EWA makes of a Jacobian J (output pixel → level-0 texels; exposed
 * for the tests): J's singular values (the minor one after the
 * eccentricity clamp), the major axis's direction, and the levels. */
typedef struct wp__ewa_setup {
    double major, minor;  /* texels an output pixel spans along its axes */
    double minor_signed;  /* the minor singular value, negative for a mirror */
    double ux, uy;        /* unit major axis in the input, ux ≥ 0 */
    double vx, vy;        /* the output direction J takes to it */
    int level[2];         /* levels filtered */
    float blend;          /* weight of level[1]; 0 when one level */
} wp__ewa_setup;

/* The footprint at one level: the output pixel q ∈ [−½, ½]² lands on
 * the texels J·q (J's singular values clamped: to at least 1/16 of the
 * major and to at least 1 texel), and a texel at offset t from the centre
 * weighs f_x(q.x)·f_y(q.y), q = M·t, f the pixel's box convolved with the
 * texel's width along that axis: 1 for |q| ≤ ½ − w, 0 beyond ½ + w,
 * linear between. */
typedef struct wp__ewa_box {
    double J[2][2], M[2][2]; /* M = J⁻¹ */
    double hx, hy;           /* ½ + w per axis: the support */
    double kx, ky;           /* 1 / 2w: the ramps' slopes */
} wp__ewa_box;

/* false for a NULL, non-finite or degenerate J (then bilinear is used). */
bool wp__ewa_setup_of(const wp_source *src, const double J[2][2],
                      wp__ewa_setup *s);
/* The footprint of s at a level of scale sc (its size over level 0's;
 * a level's two scales differ only by the rounding of odd sizes, under
 * 1/size, and the mean is taken). */
void wp__ewa_box_of(const wp__ewa_setup *s, double sc, wp__ewa_box *b);
/* EWA over one level (texels of that level). Writes p->channels floats. */
void wp__ewa_level(const wp_plane *p, double x, double y, const wp__ewa_box *b,
                   float *out);
/* EWA's reconstruction for small footprints (sharp.c): the footprint of
 * axes major ≥ |minor| (texels of plane p, the major along the unit
 * (ux, uy)) weighted by the output pixel's box convolved with spline16,
 * clamped into its central texels' range. wp__ewa_sharp_share is its
 * share of the result: 1 while |minor| < WP__SHARP_MINOR − 1 and major <
 * WP__SHARP_MAJOR − 1, falling linearly to 0 over the next texel; the
 * box-share weights make the rest. */
/* For gathers of texels of ch ≤ 4 channels as vectors of 8 floats: the
 * texel each float of the k-th vector belongs to, (8k + lane) / ch, at
 * [ch − 1][k][lane] (sharp.c's and ewa.c's AVX2 sums; defined in sharp.c,
 * which ewa.c calls). */
extern const int32_t wp__texel_of_lane[4][4][8];

#define WP__SHARP_MINOR 3.0
#define WP__SHARP_MAJOR 32.0
float wp__ewa_sharp_share(double major, double minor);
void wp__ewa_sharp(const wp_plane *p, double x, double y, double major, double minor,
                   double ux, double uy, float hdr_floor, float *out);
/* The level above which a footprint's brightest texel can make it a
 * highlight (sharp.c: HDR_FLOOR times the mean |value| of src's level-0
 * texels), made once per source and kept in its pyramid. hdr_floor 0
 * leaves the highlights to the contrast alone. */
float wp__ewa_sharp_floor(const wp_source *src);
/* Frees the levels (source.c, which owns the pyramid it holds). */
void wp__pyramid_destroy(wp__pyramid *pyr);
void wp__filter_ewa(const wp_source *src, int plane, double x, double y,
                    const double J[2][2], float *out);
/* EWA for a row of n pixels: out + i·ostep gets plane pl[i]'s value at
 * (x[i], y[i]) for Jacobian J[i], or zeros where ok (if not NULL) is 0. */
void wp__ewa_row(const wp_source *src, int n, const int *pl, const double *x,
                 const double *y, const double (*J)[2][2], const unsigned char *ok,
                 float *out, ptrdiff_t ostep);

#endif
