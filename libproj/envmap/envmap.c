/* envmap.c — from image files to sources and back (see wp_envmap.h).
 *
 * Input cubes are split into six faces in memory orientation before the
 * source is built; outputs are rendered by the engine straight into the
 * file images, each cube face into its cell of the requested layout. The projection is written into metadata so
 * that the next tool in a pipeline needs no options.
 *
 * An input in a projection that does not cover the sphere (the half cube,
 * a fisheye: solid_angle > 0) and has no alpha gets one, in place, before
 * its source is made (wp_image_add_coverage_alpha: 1 where the projection
 * has a direction, 0 elsewhere), so that every output rendered from it
 * says with alpha 0 where nothing was seen, and a rendered half cube or
 * cube is premultiplied like any other image with alpha.
 */
#include "wp_envmap.h"
#include "wp_fisheye.h"
#include "sampling/sampling.h"

#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const char *const projection_keys[] = {
    "envmap", "worldproj:projection", "worldproj:layout",
    "worldproj:face-order", "worldproj:face-rotation", "worldproj:cube-pad",
    /* GPano's fields describe the input image, not what is made of it */
    "GPano:ProjectionType", "GPano:UsePanoramaViewer", "GPano:FullPanoWidthPixels",
    "GPano:FullPanoHeightPixels", "GPano:CroppedAreaImageWidthPixels",
    "GPano:CroppedAreaImageHeightPixels", "GPano:CroppedAreaLeftPixels",
    "GPano:CroppedAreaTopPixels", "GPano:PoseHeadingDegrees", "GPano:PosePitchDegrees",
    "GPano:PoseRollDegrees",
};

wp_status wp_envmap_identify(const wp_image *img, const char *projection,
                             const wp_layout *layout,
                             const wp_proj_class *fallback,
                             wp_envmap_kind *kind, wp_error *err)
{
    (void)fallback;
    wp_envmap_identity *id = malloc(sizeof *id);
    if (!id)
        return wp_error_set(err, WP_ERR_INTERNAL, "out of memory");
    wp_status s = wp_envmap_identify_image(img, projection, layout, id, err);
    *kind = id->kind;
    free(id);
    return s;
}

static wp_status check_latlong_shape(const wp_proj_class *cls, int w, int h,
                                     wp_error *err)
{
    /* Refused, not stretched (wp_envmap_is_2to1's relative tolerance). */
    if (!wp_envmap_is_2to1(w, h))
        return wp_error_set(err, WP_ERR_DATA,
                            "a %s map must be 2:1 (width = 2 × height), got %d×%d "
                            "(--from names another projection)",
                            cls->name, w, h);
    return WP_OK;
}

/* A cropped panorama (kind->full_w > 0) placed in its whole one: the
 * window copied to (left, top), wrapping past the right edge, and an alpha
 * channel (added if img has none) 1 there and 0 elsewhere. */
static wp_status place_crop(const wp_image *img, const wp_envmap_kind *kind,
                            wp_image **out, wp_error *err)
{
    int C = img->channels + (img->alpha < 0);
    if (C > WP_MAX_CHANNELS)
        return wp_error_set(err, WP_ERR_DATA, "no room for an alpha channel beside %d",
                            img->channels);
    wp_status s = wp_image_create_padded(out, kind->full_w, kind->full_h, C, WP_IMAGE_PAD, err);
    if (s != WP_OK)
        return s;
    wp_image *f = *out;
    f->type = img->type;
    memcpy(f->colorspace, img->colorspace, sizeof f->colorspace);
    f->meta = img->meta;
    memcpy(f->chname, img->chname, sizeof f->chname);
    f->alpha = img->alpha >= 0 ? img->alpha : img->channels;
    if (img->alpha < 0)
        snprintf(f->chname[f->alpha], sizeof f->chname[0], "A");
    for (int y = 0; y < img->height; y++) {
        int fy = kind->top + y;
        if (fy < 0 || fy >= f->height)
            continue;
        const float *p = wp_image_pixel(img, 0, y);
        for (int x = 0; x < img->width; x++, p += img->channels) {
            float *q = wp_image_pixel(f, (kind->left + x) % f->width, fy);
            memcpy(q, p, sizeof(float) * (size_t)img->channels);
            q[f->alpha] = img->alpha >= 0 ? p[img->alpha] : 1.0f;
        }
    }
    return WP_OK;
}

wp_status wp_envmap_source(wp_source **out, wp_image *const images[],
                           int count, const wp_envmap_kind *kind,
                           wp_error *err)
{
    *out = NULL;
    const wp_proj_class *cls = kind->cls;
    wp_proj proj;
    wp_status s;
    if (cls == &wp_proj_latlong && kind->full_w > 0) {
        wp_image *whole = NULL;
        wp_envmap_kind k = *kind;
        k.full_w = 0;
        if ((s = place_crop(images[0], kind, &whole, err)) == WP_OK)
            s = wp_envmap_source(out, &whole, 1, &k, err);
        wp_image_destroy(whole);
        return s;
    }
    if (cls->planes == 1) {
        const wp_image *img = images[0];
        if ((cls == &wp_proj_latlong || cls == &wp_proj_equalarea) &&
            (s = check_latlong_shape(cls, img->width, img->height, err)) != WP_OK)
            return s;
        if ((s = wp_proj_init(&proj, cls, img->width, img->height, err)) != WP_OK)
            return s;
        memcpy(proj.param, kind->param, sizeof proj.param);
        if (cls->solid_angle > 0 &&
            (s = wp_image_add_coverage_alpha(images[0], &proj, err)) != WP_OK)
            return s;
        return wp_source_create(out, &proj, images, err);
    }
    wp_image *faces[6] = {0};
    const wp_layout *L = &kind->layout;
    if (L->separate) {
        if (count != 6)
            return wp_error_set(err, WP_ERR_INTERNAL,
                                "the faces layout needs six images");
        for (int f = 0; f < 6; f++) {
            if (images[f]->width != images[f]->height ||
                images[f]->width != images[0]->width ||
                images[f]->height != images[0]->height ||
                images[f]->channels != images[0]->channels) {
                s = wp_error_set(err, WP_ERR_DATA,
                                 "face %s is %d×%d with %d channels; faces must be "
                                 "square and alike (face %s is %d×%d with %d)",
                                 wp_face_tag[f], images[f]->width,
                                 images[f]->height, images[f]->channels,
                                 wp_face_tag[0], images[0]->width,
                                 images[0]->height, images[0]->channels);
                goto done;
            }
            if ((s = wp_layout_orient_face(images[f], L, f, false, &faces[f],
                                           err)) != WP_OK)
                goto done;
        }
    } else if ((s = wp_layout_split(images[0], L, faces, err)) != WP_OK) {
        return s;
    }
    if ((s = wp_proj_init(&proj, cls, faces[0]->width, faces[0]->height, err)) == WP_OK) {
        proj.param[0] = L->pad; /* proj_cube.c: the cells' rims */
        s = wp_source_create(out, &proj, faces, err);
    }
done:
    for (int f = 0; f < 6; f++)
        wp_image_destroy(faces[f]);
    return s;
}

/* The degrees that one unit of default_size's size spans, for the
 * projections whose size is not a cube face, a latlong's height or a
 * disc's diameter over the whole sphere (0 for those). */
static double size_span(const wp_proj_class *cls)
{
    if (cls == &wp_proj_eac)
        return 90; /* a face */
    if (cls == &wp_proj_hequirect || cls == &wp_proj_sinusoidal || cls == &wp_proj_hammer)
        return 180; /* the height, pole to pole */
    if (cls == &wp_proj_dfisheye)
        return 190; /* a lens's circle, at the default field of view */
    if (cls == &wp_proj_dualparaboloid)
        return 180;
    return 0;
}

/* The size unit of a plane: the size default_size would have made it from. */
static double size_unit(const wp_proj *p)
{
    int w, h;
    p->cls->default_size(1000, &w, &h);
    return p->height * 1000.0 / h;
}

double wp_envmap_degrees_per_pixel(const wp_proj *p)
{
    if (size_span(p->cls) > 0)
        return size_span(p->cls) / size_unit(p);
    /* At the horizon: a cube face spans 90°, a latlong's height 180°, a
     * disc's diameter 360°. */
    if (p->cls->planes == 6)
        return 90.0 / p->width;
    if (p->cls == &wp_proj_halfcube)
        return 180.0 / p->width;
    if (wp_fisheye_is(p->cls)) {
        wp_fisheye f;
        wp_fisheye_get(p, &f);
        return f.fov / (2 * f.radius);
    }
    if (p->cls == &wp_proj_latlong || p->cls == &wp_proj_equalarea)
        return 180.0 / p->height;
    return 360.0 / (p->width < p->height ? p->width : p->height);
}

void wp_envmap_default_size(const wp_source *src, const wp_proj_class *cls,
                            int size, int *w, int *h)
{
    wp_envmap_default_size_of(src && src->planes ? &src->proj : NULL, cls, size, w, h);
}

void wp_envmap_default_size_of(const wp_proj *p, const wp_proj_class *cls, int size,
                               int *w, int *h)
{
    if (size <= 0) {
        /* Keep the input's angular resolution at the horizon. */
        double deg_per_px = 0.25;
        if (p)
            deg_per_px = wp_envmap_degrees_per_pixel(p);
        double span = size_span(cls) > 0 ? size_span(cls)
                      : cls->planes == 6 || cls == &wp_proj_halfcube ? 90.0
                      : (cls == &wp_proj_latlong || cls == &wp_proj_equalarea) ? 180.0
                                                                               : 360.0;
        size = (int)lround(span / deg_per_px);
        if (size < 1)
            size = 1;
    }
    cls->default_size(size, w, h);
}

wp_status wp_envmap_tag(wp_image *img, const wp_proj_class *cls,
                        const wp_layout *L, wp_error *err)
{
    for (size_t i = 0; i < sizeof projection_keys / sizeof projection_keys[0]; i++)
        wp_meta_remove(&img->meta, projection_keys[i]);
    if (cls->planes == 6)
        return wp_layout_to_meta(L, &img->meta, err);
    if (cls == &wp_proj_latlong)
        return wp_meta_set(&img->meta, "envmap", "latlong", err);
    return wp_meta_set(&img->meta, "worldproj:projection", cls->name, err);
}

/* The parameters of dst that identification gives back to the next tool:
 * the field of view where one was set, a fisheye's image circle, a
 * Pannini view's distance d (its default, 360, too: a reader must not
 * guess it). The input's are removed first (copied from `like`, they
 * describe it). */
static wp_status tag_params(wp_image *img, const wp_proj *dst, wp_error *err)
{
    wp_meta_remove(&img->meta, "worldproj:fov");
    wp_meta_remove(&img->meta, "worldproj:circle");
    wp_meta_remove(&img->meta, "worldproj:pannini");
    char v[96];
    double fov = wp_envmap_fov(dst->cls, dst->param);
    wp_status s = WP_OK;
    if (fov > 0) {
        snprintf(v, sizeof v, "%.9g", fov);
        s = wp_meta_set(&img->meta, "worldproj:fov", v, err);
    }
    if (s == WP_OK && dst->cls == &wp_proj_pannini) {
        snprintf(v, sizeof v, "%.9g", dst->param[0] > 0 ? dst->param[0] : 360.0);
        s = wp_meta_set(&img->meta, "worldproj:pannini", v, err);
    }
    if (s == WP_OK && wp_fisheye_is(dst->cls) && dst->param[WP_FISHEYE_RADIUS] > 0) {
        snprintf(v, sizeof v, "%.9g,%.9g,%.9g", dst->param[WP_FISHEYE_CX],
                 dst->param[WP_FISHEYE_CY], dst->param[WP_FISHEYE_RADIUS]);
        s = wp_meta_set(&img->meta, "worldproj:circle", v, err);
    }
    return s;
}

/* C, the camera orientation a GPano pose in meta gives (identity: none). */
static void pose_of(const wp_meta *meta, double C[3][3])
{
    static const char *const f[3] = {"GPano:PoseHeadingDegrees", "GPano:PosePitchDegrees",
                                     "GPano:PoseRollDegrees"};
    double a[3] = {0, 0, 0};
    char tail;
    for (int i = 0; i < 3; i++) {
        const char *v = meta ? wp_meta_get(meta, f[i]) : NULL;
        if (v && (sscanf(v, "%lf %c", &a[i], &tail) != 1 || !(fabs(a[i]) <= 360)))
            a[i] = 0;
    }
    wp_rotation_from_ypr(C, a[0], a[1], a[2]);
}

static void mul3(double out[3][3], const double a[3][3], const double b[3][3], bool at)
{
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) {
            double t = 0;
            for (int k = 0; k < 3; k++)
                t += (at ? a[k][i] : a[i][k]) * b[k][j];
            out[i][j] = t;
        }
}

void wp_envmap_apply_pose(const wp_envmap_kind *kind, double rotation[3][3])
{
    if (!kind->posed)
        return;
    double C[3][3], R[3][3];
    wp_rotation_from_ypr(C, kind->pose[0], kind->pose[1], kind->pose[2]);
    mul3(R, (const double(*)[3])C, (const double(*)[3])rotation, true);
    memcpy(rotation, R, sizeof R);
}

/* A latlong output's orientation in the world, C·R (C the input's GPano
 * pose, R the rotation it was rendered with), as GPano's pose fields:
 * written when it is not level and facing north, that is when the output
 * carries a rotation (a mirroring one, --out-flip, has no pose). */
static wp_status tag_pose(wp_image *img, const wp_image *like, const double R[3][3],
                          wp_error *err)
{
    double C[3][3], M[3][3], ypr[3], off = 0;
    pose_of(like ? &like->meta : NULL, C);
    mul3(M, (const double(*)[3])C, R, false);
    double det = M[0][0] * (M[1][1] * M[2][2] - M[1][2] * M[2][1]) -
                 M[0][1] * (M[1][0] * M[2][2] - M[1][2] * M[2][0]) +
                 M[0][2] * (M[1][0] * M[2][1] - M[1][1] * M[2][0]);
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            off = fmax(off, fabs(M[i][j] - (i == j)));
    if (!(det > 0) || off < 1e-9)
        return WP_OK;
    wp_rotation_to_ypr((const double(*)[3])M, ypr);
    if (ypr[0] < 0) /* GPano's heading is in [0, 360) */
        ypr[0] += 360;
    if (ypr[0] >= 360 - 5e-7)
        ypr[0] = 0;
    static const char *const f[3] = {"GPano:PoseHeadingDegrees", "GPano:PosePitchDegrees",
                                     "GPano:PoseRollDegrees"};
    wp_status s = WP_OK;
    for (int i = 0; i < 3 && s == WP_OK; i++) {
        char v[32];
        double a = round(ypr[i] * 1e6) / 1e6; /* 30, not 29.9999999999 */
        snprintf(v, sizeof v, "%.10g", a == 0 ? 0.0 : a);
        s = wp_meta_set(&img->meta, f[i], v, err);
    }
    return s;
}

static void copy_like(wp_image *img, const wp_image *like)
{
    if (!like || like->channels != img->channels)
        return;
    img->type = like->type;
    img->alpha = like->alpha;
    memcpy(img->colorspace, like->colorspace, sizeof img->colorspace);
    memcpy(img->chname, like->chname, sizeof img->chname);
    img->meta = like->meta;
}

wp_status wp_envmap_render(const wp_source *src, const wp_proj *dst,
                           const wp_layout *L, const wp_image *like,
                           const wp_resample_options *opt, wp_image *out[6],
                           int *count, wp_error *err)
{
    /* The engine writes straight into the file images: a cube face lands
     * in its cell of the joined image (or its own file) already turned as
     * the layout wants it, so no face is rendered and then copied. */
    int planes = dst->cls->planes, n = dst->width;
    int files = planes == 1 ? 1 : (L->separate ? 6 : 1);
    int fw = dst->width, fh = dst->height;
    wp_status s = WP_OK;
    *count = 0;
    if (planes == 6 && !L->separate) {
        if (n > INT_MAX / L->cols || n > INT_MAX / L->rows)
            return wp_error_set(err, WP_ERR_DATA, "cube faces of %d×%d are too "
                                "large for a %d×%d layout", n, n, L->cols, L->rows);
        fw = n * L->cols;
        fh = n * L->rows;
    }
    for (int i = 0; i < files && s == WP_OK; i++) {
        s = wp_image_create(&out[i], fw, fh, src->channels, err);
        if (s == WP_OK) {
            *count = i + 1;
            copy_like(out[i], like);
            s = wp_envmap_tag(out[i], dst->cls, L, err);
            if (s == WP_OK)
                s = tag_params(out[i], dst, err);
            if (s == WP_OK && dst->cls == &wp_proj_latlong)
                s = tag_pose(out[i], like, (const double(*)[3])opt->rotation, err);
        }
    }
    wp__out_map map[6];
    for (int i = 0; i < planes && s == WP_OK; i++) {
        if (planes == 1) {
            map[i] = (wp__out_map){out[0]->data, out[0]->channels,
                                   (ptrdiff_t)out[0]->stride};
        } else {
            s = wp__layout_map(L, i, out[L->separate ? i : 0], &map[i], err);
        }
    }
    wp_proj padded = *dst; /* a padded layout's cells show more than 90° */
    if (planes == 6 && L)
        padded.param[0] = L->pad;
    if (s == WP_OK)
        s = wp__resample_mapped(src, &padded, map, opt, err);
    if (s != WP_OK) {
        for (int i = 0; i < *count; i++) {
            wp_image_destroy(out[i]);
            out[i] = NULL;
        }
        *count = 0;
    }
    return s;
}
