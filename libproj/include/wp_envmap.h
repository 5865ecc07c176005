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
    /* The projection's parameters (wp_proj.param; zero: its defaults),
     * which wp_envmap_source gives the input's projection. */
    double param[WP_PROJ_MAX_PARAMS];
    /* A partial latlong panorama (GPano's cropped area, which
     * identification reads): the image is the window at pixel (left, top)
     * of a whole panorama of full_w × full_h pixels, wrapping past its
     * right edge; full_w 0 for a whole image. wp_envmap_source places the
     * window on the sphere, alpha 0 (nothing seen) elsewhere. */
    int full_w, full_h, left, top;
    /* The camera's orientation in the world when the image was taken, as
     * GPano's PoseHeadingDegrees, PosePitchDegrees and PoseRollDegrees
     * give it (identification reads them; posed false: none): the compass
     * heading of the image centre (from north, +Z, toward east, −X), the
     * centre's pitch above the horizon, and the roll (> 0: the horizon
     * turns counter-clockwise in the image), that is the view rotation
     * wp_rotation_from_ypr(pose[0], pose[1], pose[2]) of the world.
     * wp_envmap_apply_pose undoes it. */
    bool posed;
    double pose[3];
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
 * names ("envmap", "worldproj:projection", then GPano's ProjectionType
 * equirectangular, with its cropped area: kind.full_w …); for a cube the layout `layout`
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
/* The same from the input's projection (NULL: 0.25° a pixel). */
void wp_envmap_default_size_of(const wp_proj *in, const wp_proj_class *cls, int size,
                               int *w, int *h);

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

/* The projection (and for the cube, layout) a user's name means: a
 * class name (wp_proj_find), "cube:LAYOUT", or one of FFmpeg v360's names
 * (e, equirect, c3x2, c6x1, c1x6, hequirect, he, flat, ball, og, fisheye,
 * ...; names.c has the table). *has_layout says whether the name fixed a
 * cube layout. A usage error for an unknown name. */
wp_status wp_envmap_kind_find(const char *name, wp_envmap_kind *kind, bool *has_layout,
                              wp_error *err);

/* Makes rotation (a wp_resample_options.rotation: the output's view in
 * the input's frame) the view in the world of a posed kind: rotation =
 * Cᵀ·rotation, C the camera's orientation (kind->pose), so that the
 * output stands level with north at its centre before the user's
 * rotation. Nothing for a kind without a pose. wp_envmap_render writes
 * the output's resulting orientation (the GPano pose of `like` times the
 * rotation) into a latlong output's GPano pose. */
void wp_envmap_apply_pose(const wp_envmap_kind *kind, double rotation[3][3]);

/* Sets the field of view (degrees) of a kind whose projection has one:
 * a fisheye lens, each lens of a dual fisheye, the horizontal one of a
 * perspective camera, a cylindrical map or a whole-sphere stereographic
 * map. A usage error for the others. */
wp_status wp_envmap_set_fov(wp_envmap_kind *kind, double fov, wp_error *err);
/* The field of view (degrees) that wp_envmap_set_fov sets in param for
 * projection c; 0 when c has none or it is the projection's default.
 * Outputs carry it as "worldproj:fov", and identification gives it back. */
double wp_envmap_fov(const wp_proj_class *c, const double param[WP_PROJ_MAX_PARAMS]);

/* Renders a dual fisheye image (kind->cls wp_proj_dfisheye) into dst as
 * wp_envmap_render does, with its two lenses blended where both see:
 * each lens's weight falls from 1 to 0 over the last `band` degrees of
 * its field (band < 0: the whole overlap, where both see; 0: none, an
 * equal mean), and the output is the weighted mean (blend.c). `pyramid`:
 * build the mip pyramids EWA reads. img is not changed. */
wp_status wp_envmap_render_blended(const wp_image *img, const wp_envmap_kind *kind,
                                   double band, bool pyramid, const wp_proj *dst,
                                   const wp_layout *L, const wp_image *like,
                                   const wp_resample_options *opt, wp_image *out[6],
                                   int *count, wp_error *err);

/* Stereo pairs: two eyes of one projection in one image, left eye first,
 * on top (tb) or on the left (sbs), as v360 and YouTube store them. */
typedef enum wp_stereo { WP_STEREO_MONO, WP_STEREO_TB, WP_STEREO_SBS } wp_stereo;

wp_status wp_stereo_parse(const char *name, wp_stereo *mode, wp_error *err);
const char *wp_stereo_name(wp_stereo mode);
/* Copies the eyes out of img (each with img's metadata but the stereo
 * tag, and room for a source to sample it in place). */
wp_status wp_stereo_split(const wp_image *img, wp_stereo mode, wp_image *eyes[2],
                          wp_error *err);
/* Joins two alike eyes into *out, tagged worldproj:stereo. */
wp_status wp_stereo_join(wp_image *const eyes[2], wp_stereo mode, wp_image **out,
                         wp_error *err);

#ifdef __cplusplus
}
#endif
#endif
