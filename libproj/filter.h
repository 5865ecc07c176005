/* filter.h — PRIVATE to libproj: the reconstruction filters over a padded
 * plane. Each reads pixels around (x, y) (continuous, centres at i + ½),
 * clamping its reads to the plane's border, and writes plane->channels
 * floats. None knows which projection the plane belongs to.
 */
#ifndef WP_FILTER_H
#define WP_FILTER_H

#include "wp_resample.h"

#define WP__BORDER WP_IMAGE_PAD /* border of a padded plane without a pyramid */

void wp__filter_nearest(const wp_plane *p, double x, double y, float *out);
void wp__filter_bilinear(const wp_plane *p, double x, double y, float *out);
void wp__filter_bicubic(const wp_plane *p, double x, double y, float *out);
/* A row of reads by filter f (nearest, bilinear, bicubic; supersample reads
 * bilinearly): out + i·step floats gets plane pl[i]'s value at (x[i], y[i]),
 * or zeros where valid[i] is 0. */
void wp__filter_row(const wp_plane planes[], wp_filter f, int n, const int *pl,
                    const double *x, const double *y, const unsigned char *valid,
                    float *out, ptrdiff_t step);

/* Where the engine writes plane pl's pixel (x, y): base + x·dx + y·dy
 * floats, channels consecutive. A plain image has dx = channels and
 * dy = stride; a cube face inside a layout's joined image (or a face file
 * in its own orientation) has the signed steps of its cell, so the engine
 * renders straight into the file image with no copy (wp__layout_map). */
typedef struct wp__out_map {
    float *base;
    ptrdiff_t dx, dy;
} wp__out_map;

/* wp_resample with the output placed by map[] (resample.c). */
wp_status wp__resample_mapped(const wp_source *src, const wp_proj *dst,
                              const wp__out_map map[], const wp_resample_options *opt,
                              wp_error *err);

/* The map of face f into img: the joined image of layout L, or for a
 * separate layout that face's own file (layout.c). */
struct wp_layout;
wp_status wp__layout_map(const struct wp_layout *L, int f, const wp_image *img,
                         wp__out_map *map, wp_error *err);

/* Planes (source.c). plane_alloc gives an uninitialised padded plane;
 * fill_border fills plane pl's border from the interiors of all of
 * `planes` (laid out as proj, at proj's size) by proj's border rule. */
wp_status wp__plane_alloc(wp_plane *p, int width, int height, int channels,
                          int border, wp_error *err);
void wp__fill_border(const wp_proj *proj, wp_plane planes[], int pl);

/* The mip pyramid and EWA (pyramid.c, ewa.c). */
#define WP__EWA_BORDER 88      /* border of every level once a pyramid exists */
#define WP__EWA_MAX_LEVELS 32
#define WP__EWA_TABLE 256      /* weight table entries over Q ∈ [0, 1) */
#define WP__EWA_ALPHA 1.5      /* weight = exp(−α Q), Q < 1 */
#define WP__EWA_MAX_ECC 16.0   /* major / minor axis of J's ellipse */
#define WP__EWA_MINOR 4.0      /* least texels per output pixel at level ⌊lod⌋ */
#define WP__EWA_RECON (1.0 / 4) /* least variance of the weights, texels² */

typedef struct wp__pyramid {
    int levels;                       /* level 0 is src->plane */
    int width[WP__EWA_MAX_LEVELS], height[WP__EWA_MAX_LEVELS];
    double sx[WP__EWA_MAX_LEVELS], sy[WP__EWA_MAX_LEVELS]; /* size / level 0's */
    wp_plane level[WP__EWA_MAX_LEVELS][6]; /* [0] unused: src->plane */
    float weight[WP__EWA_TABLE + 1];
    double support;                   /* wp__ewa_support_scale() */
} wp__pyramid;

/* What EWA makes of a Jacobian (exposed for the tests). The ellipse is
 * J's image of the unit pixel circle after the eccentricity clamp, in
 * level-0 texels (the reconstruction term is added per level): its
 * semi-axes are the texels an output pixel spans along them. */
typedef struct wp__ewa_setup {
    double major, minor;  /* semi-axes */
    double lod;           /* log2(minor / WP__EWA_MINOR); 0 when ≤ 0 */
    int level[2];         /* levels filtered */
    float blend;          /* weight of level[1]; 0 when one level */
    double gxx, gxy, gyy; /* the clamped J·Jᵀ */
} wp__ewa_setup;

/* false for a NULL, non-finite or degenerate J (then bilinear is used). */
bool wp__ewa_setup_of(const wp_source *src, const double J[2][2],
                      wp__ewa_setup *s);
/* The weights' covariance T at a level of scale (sx, sy) (texels of that
 * level), and the support matrix V = T·2α/κ(α) of wp__ewa_level. */
void wp__ewa_cov(const wp__ewa_setup *s, double sx, double sy, double T[3]);
double wp__ewa_support_scale(void);
/* EWA over one level with support matrix V (texels of that level; the
 * support is pᵀV⁻¹p < 1, the weight table[⌊256·pᵀV⁻¹p⌋]). Writes
 * p->channels floats. */
void wp__ewa_level(const wp_plane *p, const float *table, double x, double y,
                   double vxx, double vxy, double vyy, float *out);
void wp__pyramid_destroy(wp__pyramid *pyr);
void wp__filter_ewa(const wp_source *src, int plane, double x, double y,
                    const double J[2][2], float *out);

#endif
