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

/* An input prepared for sampling: a projection with padded planes, or a
 * function of direction (an analytic environment: planes == 0). */
typedef struct wp_source {
    wp_proj proj;
    int planes;
    int channels;
    wp_plane plane[6];
    wp_direction_fn fn;
    const void *fn_user;
} wp_source;

/* Builds a source from one image per plane (1, or 6 cube faces in
 * ImfEnvmap order and orientation) under projection proj. The images are
 * copied; the caller keeps them. Borders are filled according to the
 * projection's border rule, wide enough for every filter. */
wp_status wp_source_create(wp_source **out, const wp_proj *proj,
                           wp_image *const images[], wp_error *err);
/* A source that evaluates fn at each sample's direction (envgen's scenes,
 * analytic ground truths). user must outlive the source. */
wp_status wp_source_create_fn(wp_source **out, int channels, wp_direction_fn fn,
                              const void *user, wp_error *err);
void wp_source_destroy(wp_source *src);

/* The filtered value at a position of a plane (not for function sources). J is the 2×2 Jacobian of
 * the output → input mapping at that point (input pixels per output pixel;
 * NULL where unknown). Writes src->channels floats. */
void wp_source_sample(const wp_source *src, wp_filter filter, int plane,
                      double x, double y, const double J[2][2], float *out);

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
 * cover, are set to zero in every channel. */
wp_status wp_resample(const wp_source *src, const wp_proj *dst,
                      wp_image *const out[], const wp_resample_options *opt,
                      wp_error *err);

#ifdef __cplusplus
}
#endif
#endif
