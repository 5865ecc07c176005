/* wp_envmap.h — images as world projections: what a file holds, and
 * rendering one projection into another.
 *
 * This joins the pieces a conversion needs — metadata, layouts,
 * projections, the engine — so that every tool does a conversion in the
 * same three calls: identify the input, make a source of it, render the
 * output.
 */
#ifndef WP_ENVMAP_H
#define WP_ENVMAP_H

#include "wp_layout.h"
#include "wp_resample.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct wp_envmap_kind {
    const wp_proj_class *cls;
    wp_layout layout; /* for the cube */
} wp_envmap_kind;

/* One interpretation of an image, as identification weighed it. */
typedef struct wp_envmap_candidate {
    wp_envmap_kind kind;
    char name[96];    /* "cube, layout vcross", "latlong", ... */
    char option[128]; /* the options that pick it: "--from cube --in-layout vcross" */
    double score;     /* continuity across the seams it implies: about 1
                         when right, larger when wrong; NAN when the image
                         does not vary there */
} wp_envmap_candidate;

#define WP_IDENTIFY_MAX 24

/* What identification found and why (wp_envmap_identify_image). */
typedef struct wp_envmap_identity {
    wp_envmap_kind kind;
    const char *how;  /* "named" (by the caller), "metadata" or "content" */
    char why[256];    /* one sentence */
    double score;     /* the best candidate's continuity (NAN if not measured) */
    double margin;    /* the next candidate's score over the best's
                         (INFINITY when there is none): how sure */
    int count;        /* candidates weighed, best first */
    wp_envmap_candidate cand[WP_IDENTIFY_MAX];
} wp_envmap_identity;

/* Decides what img holds, the same way for every tool (identify.c): the
 * projection named by `projection` if not NULL, else the one its metadata
 * names ("envmap", "worldproj:projection"); for a cube the layout `layout`
 * if not NULL, else its metadata's. Without either, the interpretations
 * its proportions allow (2:1 panorama; 1:6, 6:1, 3:2, 2:3 strips and grids
 * in the common face orders; 4:3 and 3:4 crosses and tees; square discs
 * and half cubes) are scored by the image's continuity across the seams
 * each implies (wp_layout_continuity), and the best is taken when it joins
 * well and clearly better than the next. Otherwise fails with WP_ERR_DATA
 * and a message listing every candidate with the options that pick it;
 * *id holds them either way. A 2:1 map is latlong unless named equalarea. */
wp_status wp_envmap_identify_image(const wp_image *img, const char *projection,
                                   const wp_layout *layout,
                                   wp_envmap_identity *id, wp_error *err);

/* As wp_envmap_identify_image, keeping only the result. `fallback` is no
 * longer consulted (the content decides, the same in every tool); it stays
 * so that existing callers compile. */
wp_status wp_envmap_identify(const wp_image *img, const char *projection,
                             const wp_layout *layout,
                             const wp_proj_class *fallback,
                             wp_envmap_kind *kind, wp_error *err);

/* A kind in words ("cube, layout vcross") and as the options that pick it
 * on every tool's command line ("--from cube --in-layout vcross"). */
void wp_envmap_describe(const wp_envmap_kind *kind, char *name,
                        size_t name_size, char *option, size_t option_size);

/* True when w × h is 2:1 within half a percent of the width (a few pixels
 * of a large map, none of a small one: a 3 × 1 image is no 2:1 map). */
bool wp_envmap_is_2to1(int w, int h);

/* A source from the images of an input: one image, or for the `faces`
 * layout six (in face order +X −X +Y −Y +Z −Z, each as its file holds it).
 * Checks the shape (a latlong far from 2:1, faces not square, ...). An
 * image in a projection that does not cover the sphere (the half cube, a
 * fisheye) gets an alpha channel in place if it has none (see envmap.c). */
wp_status wp_envmap_source(wp_source **out, wp_image *const images[],
                           int count, const wp_envmap_kind *kind,
                           wp_error *err);

/* The plane size of an output of projection cls for a --size value (0:
 * the default for that input), and the default itself derived from the
 * input source (a cube face of a quarter of a latlong's width, a latlong
 * of twice a face's height, ...). */
void wp_envmap_default_size(const wp_source *src, const wp_proj_class *cls,
                            int size, int *w, int *h);

/* The angle one pixel of p spans at its horizon, in degrees (a cube
 * face's 90° over its width, a latlong's 180° over its height, a disc's
 * 360° over its diameter, a fisheye's field over its circle). */
double wp_envmap_degrees_per_pixel(const wp_proj *p);

/* Renders src into dst and returns the file images: one (in layout L for a
 * cube) or, for the `faces` layout, six in file orientation; *count says
 * which. Channel names, alpha, type and colour space come from `like` (may
 * be NULL), the projection's metadata is set. */
wp_status wp_envmap_render(const wp_source *src, const wp_proj *dst,
                           const wp_layout *L, const wp_image *like,
                           const wp_resample_options *opt, wp_image *out[6],
                           int *count, wp_error *err);

/* Sets the metadata that says what an image holds. */
wp_status wp_envmap_tag(wp_image *img, const wp_proj_class *cls,
                        const wp_layout *L, wp_error *err);

#ifdef __cplusplus
}
#endif
#endif
