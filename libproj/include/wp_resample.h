/* wp_resample.h — the one resampling engine, and its filters.
 *
 * Principle of operation. A conversion is "for every output pixel, the
 * filtered value of the input over that pixel's footprint". The engine
 * walks the output's planes row by row; for each pixel it takes the
 * direction of its centre from the output projection (with its Jacobian),
 * rotates it, finds the input plane and position from the input projection
 * (with its Jacobian), and hands the position and the 2×2 Jacobian of the
 * output → input mapping to a filter. The filters know nothing of
 * projections: they read a padded plane (wp_plane) whose borders were
 * filled once, geometrically, from the neighbouring pixels of the sphere
 * (the adjoining cube face, across a latitude-longitude map's pole or seam),
 * so no filter ever sees a seam or needs a bounds test inside the border.
 *
 * Threads split the output into fixed bands of rows; each pixel depends
 * only on its own position, so the result is identical for any thread
 * count.
 *
 * The EWA filter (Greene & Heckbert 1986; Heckbert 1989). An output
 * pixel's true value is the mean of the scene over the pixel, and an
 * input texel is taken to hold the mean over its own box. Through the 2×2
 * Jacobian J of output → input the pixel's box becomes, in input texels,
 * the parallelogram J·[−½, ½]², and each texel is weighted by its share
 * of it: in the pixel's coordinates q = J⁻¹·(texel − centre) the weight
 * is f(q.x)·f(q.y), f the pixel's box convolved with the texel's width
 * along that axis (a trapezoid: exact overlaps for an axis-aligned J, the
 * right variance for any). J's singular values are raised to at least one
 * texel. Weights are normalised by their sum, so constants stay exactly
 * constant. Where the footprint is small (its minor axis under 3 texels,
 * its major under 32), at 1:1 and in magnification above all, the
 * trapezoids would be the unit tent, bilinear interpolation; there the
 * weights are instead the pixel's box (σ wide along each of the
 * ellipse's axes, less the texel's own width: √(σ² − 1)) convolved with
 * Panorama Tools' spline16, a high-order interpolating kernel, so that
 * at 1:1 the filter interpolates as nona's spline16 does and grows
 * continuously into the box as the footprint does (blended over the
 * last texel of either range); the result is clamped into the range of
 * the footprint's central texels, which bounds the kernel's ringing
 * around HDR suns and keeps radiance non-negative.
 *
 * Cost is bounded three ways. The level is chosen as if the footprint's
 * eccentricity were at most 16 (its own minor axis is kept, raised only
 * to a texel of that level, so a very eccentric footprint keeps its
 * flux where it belongs). For large footprints EWA runs in a
 * mip pyramid (wp_source_build_pyramid): with b the minor singular value
 * of J in level-0 texels, level L = ⌊log2(b / 4)⌋ sees 4 … 8 texels per
 * output pixel across; in the last quarter of each octave the next level
 * is blended in (Williams' scheme: the paper's "hybrid" filter), which
 * keeps the result continuous. Magnifications and 1:1 conversions use
 * level 0, the source's own plane. Levels 1 and up are padded planes
 * whose border, filled from the sphere at that level, is wider than any
 * footprint the selection gives, and a level-0 footprint that would read
 * beyond level 0's narrower border is taken from level 1, so footprints
 * cross seams, poles and cube edges without seeing them.
 * Degenerate or non-finite Jacobians fall back to bilinear.
 */
#ifndef WP_RESAMPLE_H
#define WP_RESAMPLE_H

#include <stdbool.h>

#include "wp_image.h"
#include "wp_proj.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum wp_filter {
    WP_FILTER_NEAREST,
    WP_FILTER_BILINEAR,
    WP_FILTER_BICUBIC,     /* Catmull-Rom (a = −½) */
    WP_FILTER_SUPERSAMPLE, /* n × n bilinear samples over the output pixel */
    WP_FILTER_EWA,         /* elliptical weighted average in a mip pyramid */
    /* Separable interpolating kernels, named as FFmpeg v360 and Hugin
     * nona (Panorama Tools) name them, read at the position alone (no
     * footprint): */
    WP_FILTER_LANCZOS,     /* Lanczos, 2 lobes, 4 × 4 taps (v360's lanczos) */
    WP_FILTER_LANCZOS3,    /* Lanczos, 3 lobes, 6 × 6 taps */
    WP_FILTER_SPLINE16,    /* Panorama Tools' cubic splines: 4 × 4 taps */
    WP_FILTER_SPLINE36,    /* 6 × 6 */
    WP_FILTER_SPLINE64,    /* 8 × 8 */
    WP_FILTER_COUNT
} wp_filter;

const char *wp_filter_name(wp_filter f);
/* Returns -1 for an unknown name. */
int wp_filter_parse(const char *name);

/* A plane of input pixels with a border of `border` pixels on every side.
 * origin points at pixel (0, 0); pixels (−border … width+border−1) are
 * readable in both directions. */
typedef struct wp_plane {
    int width, height, channels, border;
    size_t stride;  /* floats per row */
    float *origin;
    float *mem;     /* owned allocation */
} wp_plane;

/* A function of direction: writes `channels` floats for a unit direction.
 * It must be safe to call from several threads at once. */
typedef void (*wp_direction_fn)(const void *user, const double dir[3],
                                float *out);

struct wp__pyramid; /* private to libproj */

/* An input prepared for sampling: a projection with padded planes, or a
 * function of direction (an analytic environment: planes == 0). */
typedef struct wp_source {
    wp_proj proj;
    int planes;
    int channels;
    wp_plane plane[6];
    /* What the engine, the filters and the mip pyramid sample: proj and
     * plane, or for a layout of pieces (proj.cls->pieces) its pieces'
     * projection and one plane per piece (piece[], level 0 of the
     * pyramid), each plane its piece continued past its edges from the
     * sphere, so that nothing reads across a seam between pieces. Plane
     * positions given to wp_source_sample are view's. Do not copy a
     * source (vplane points into it). */
    wp_proj view;
    int view_planes;
    wp_plane *vplane;
    wp_plane piece[6];
    wp_direction_fn fn;
    const void *fn_user;
    struct wp__pyramid *pyramid; /* NULL until wp_source_build_pyramid */
} wp_source;

/* Builds a source from one image per plane (1, or 6 cube faces in
 * ImfEnvmap order and orientation) under projection proj. The images are
 * copied and the caller keeps them, except those with a border of
 * WP_IMAGE_PAD or more (wp_image_create_padded, as wp_image_read makes
 * them): the source takes their pixels over (it frees them, and fills
 * their border), and such an image stays readable, unchanged, only while
 * the source exists; destroy it as usual. Borders are filled according to the
 * projection's border rule, wide enough for every filter. A layout of
 * pieces (EAC, the barrels, tsp) is also split into one plane per piece
 * (view, piece), which costs about one more copy of the image. */
wp_status wp_source_create(wp_source **out, const wp_proj *proj,
                           wp_image *const images[], wp_error *err);
/* A source that evaluates fn at each sample's direction (envgen's scenes,
 * analytic ground truths). user must outlive the source. */
wp_status wp_source_create_fn(wp_source **out, int channels, wp_direction_fn fn,
                              const void *user, wp_error *err);
void wp_source_destroy(wp_source *src);

/* Prepares src for WP_FILTER_EWA: builds each plane's mip pyramid and the
 * weight table. Call it once after wp_source_create, before sampling from
 * any thread; bilinear-only users skip it and pay nothing. Calling it
 * again does nothing; function sources need no pyramid (it is a no-op).
 *
 * Levels halve by area-weighted box reduction down to 1 × 1: a level of
 * w × h becomes ⌈w/2⌉ × ⌈h/2⌉, each coarse texel the mean of the fine
 * area it covers (a 2 × 2 box for even sizes, a 3-tap kernel with
 * fractional weights for odd ones), so 1000 × 500 gives 500 × 250,
 * 250 × 125, 125 × 63, 63 × 32, …, and each level is the same
 * projection at its own size. Every level, level 0 included, is then
 * re-padded with a border of 40 texels filled geometrically from that
 * level (across a latitude-longitude map's seam and poles, from the
 * neighbouring cube faces), which holds every ellipse the level selection
 * allows. Memory: about 4/3 of the planes, plus the wider borders. */
wp_status wp_source_build_pyramid(wp_source *src, wp_error *err);
/* The same pyramid, its levels built only when the engine (wp_resample,
 * wp_source_sample) first reads them: a conversion that reads level 0
 * alone (magnifications, 1:1) builds none, one that minifies 4:1 only
 * the first few. The result is the same, bit for bit, as with
 * wp_source_build_pyramid; a level that cannot be built (memory) makes
 * the call that needed it fail. */
wp_status wp_source_plan_pyramid(wp_source *src, wp_error *err);

/* The filtered value at a position of a plane (not for function sources). J is the 2×2 Jacobian of
 * the output → input mapping at that point (input pixels per output pixel;
 * NULL where unknown): J[i][k] = ∂(x, y)ᵢ/∂(output x, y)ₖ. Writes
 * src->channels floats. WP_FILTER_EWA without a pyramid, or with J NULL or
 * degenerate, gives bilinear; WP_FILTER_SUPERSAMPLE gives bilinear (the
 * engine does the supersampling). */
void wp_source_sample(const wp_source *src, wp_filter filter, int plane,
                      double x, double y, const double J[2][2], float *out);

/* The filtered value over a footprint given in direction space, for
 * callers that make their own pixels (perspective backgrounds, Omnimax
 * frames, reflection cones). dir is the footprint's centre (any length);
 * du and dv are the derivatives of the unit direction across the caller's
 * pixel (∂dir/∂x, ∂dir/∂y, as wp_proj to_dir's Jacobian gives them). They
 * are mapped through the input projection's from_dir Jacobian into the
 * input plane, and filtered there as the engine filters a pixel: with EWA
 * the weights are the pixel's box spanned by du and dv (σ = |du| / √12
 * along du, likewise dv). Other filters ignore du, dv and sample
 * at dir (supersample as bilinear). Function sources are evaluated at dir.
 * Returns false, writing zeros, when the input does not cover dir. Safe
 * to call from several threads once the source is built. */
bool wp_source_sample_footprint(const wp_source *src, wp_filter filter,
                                const double dir[3], const double du[3],
                                const double dv[3], float *out);

/* The same for a circular cone of half-angle `half_angle` radians around
 * dir: the footprint with du, dv = √3·tan(half_angle) times two
 * orthogonal unit tangents, so that with EWA the weights cover a square
 * of side √3·tan(half_angle) on the tangent plane, of σ = tan(half_angle)
 * / 2 (about half_angle / 2) along every direction. Half-angles above 85° are
 * taken as 85° (a tangent plane cannot hold a wider cone). */
bool wp_source_sample_cone(const wp_source *src, wp_filter filter,
                           const double dir[3], double half_angle, float *out);

typedef void (*wp_progress_fn)(void *user, double fraction);


typedef struct wp_resample_options {
    wp_filter filter;
    int supersample;      /* n for WP_FILTER_SUPERSAMPLE (default 4) */
    double rotation[3][3];/* output direction d samples input at R·d */
    int threads;          /* 0: one per core */
    wp_progress_fn progress; /* called from the calling thread; may be NULL */
    void *progress_user;
} wp_resample_options;

/* Defaults: bilinear, supersample 4, identity rotation, all cores. */
void wp_resample_options_init(wp_resample_options *opt);

/* Fills each out[i] (one image per plane of dst, already created with the
 * plane size of dst and src->channels channels) from src. Output pixels
 * without a direction, and those whose direction the input does not
 * cover, are set to zero in every channel. WP_FILTER_EWA on an image
 * source needs wp_source_build_pyramid first (WP_ERR_USAGE otherwise);
 * the engine then computes each pixel's Jacobian from both projections'
 * analytic Jacobians and the rotation, J = ∂(x,y)/∂dir · R · ∂dir/∂(x,y). */
wp_status wp_resample(const wp_source *src, const wp_proj *dst,
                      wp_image *const out[], const wp_resample_options *opt,
                      wp_error *err);

#ifdef __cplusplus
}
#endif
#endif
