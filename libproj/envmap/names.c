/* names.c — what users call projections and layouts, and stereo pairs
 * (see wp_envmap.h).
 *
 * Every projection answers to its class name (wp_proj_find) and every
 * cube layout to its name with "cube:" before it; beyond that one table
 * maps FFmpeg v360's names, so that an ffmpeg user's vocabulary works:
 * e, equirect → latlong, c3x2 → the cube in v360's 3x2 layout, flat →
 * the perspective camera, ball → the mirror ball, fisheye → v360's
 * front-facing lens, and so on (v360's perspective, pannini, tsp, ...
 * are class names). A stereo
 * image holds two eyes of the same projection, left eye first: on top
 * (tb) or on the left (sbs), as v360 and YouTube store them; splitting
 * and joining copy pixels, nothing is resampled.
 */
#include "wp_envmap.h"
#include "wp_fisheye.h"

#include <string.h>

static const struct {
    const char *name, *cls, *layout;
} aliases[] = {
    {"e", "latlong", NULL},          {"equirect", "latlong", NULL},
    {"equirectangular", "latlong", NULL},
    {"c3x2", "cube", "3x2"},         {"c6x1", "cube", "6x1"},
    {"c1x6", "cube", "1x6"},         {"hequirect", "hequirect", NULL},
    {"he", "hequirect", NULL},       {"flat", "persp", NULL},
    {"rectilinear", "persp", NULL},  {"gnomonic", "persp", NULL},
    {"ball", "mirrorball", NULL},    {"sg", "sphstereo", NULL},
    {"fb", "barrel", NULL},
    /* v360's lenses look at the front and fill the frame; ours (the class
     * names equidistant, orthographic, ...) look at the zenith. */
    {"fisheye", "fisheye-v360", NULL}, {"og", "orthographic-v360", NULL},
    {"equisolid", "equisolid-v360", NULL}, {"octahedron", "octahedron-v360", NULL},
};

wp_status wp_envmap_kind_find(const char *name, wp_envmap_kind *kind, bool *has_layout,
                              wp_error *err)
{
    memset(kind, 0, sizeof *kind);
    *has_layout = false;
    const char *cls = name, *layout = NULL;
    for (size_t i = 0; i < sizeof aliases / sizeof aliases[0]; i++)
        if (strcmp(aliases[i].name, name) == 0) {
            cls = aliases[i].cls;
            layout = aliases[i].layout;
        }
    if (strncmp(name, "cube:", 5) == 0) {
        cls = "cube";
        layout = name + 5;
    }
    kind->cls = wp_proj_find(cls);
    if (!kind->cls)
        return wp_error_set(err, WP_ERR_USAGE, "unknown projection '%s'", name);
    if (layout) {
        const wp_layout *L = wp_layout_find(layout);
        if (!L)
            return wp_error_set(err, WP_ERR_USAGE, "unknown cube layout '%s'", layout);
        kind->layout = *L;
        *has_layout = true;
    }
    return WP_OK;
}

wp_status wp_stereo_parse(const char *name, wp_stereo *mode, wp_error *err)
{
    static const char *const names[] = {"2d", "tb", "sbs"};
    for (int i = 0; i < 3; i++)
        if (strcmp(name, names[i]) == 0) {
            *mode = (wp_stereo)i;
            return WP_OK;
        }
    return wp_error_set(err, WP_ERR_USAGE, "unknown stereo layout '%s' (2d, tb, sbs)", name);
}

const char *wp_stereo_name(wp_stereo mode)
{
    return mode == WP_STEREO_TB ? "tb" : mode == WP_STEREO_SBS ? "sbs" : "2d";
}

/* Copies a w × h block from (sx, sy) of a to (dx, dy) of b. */
static void copy_block(const wp_image *a, int sx, int sy, wp_image *b, int dx, int dy,
                       int w, int h)
{
    for (int y = 0; y < h; y++)
        memcpy(wp_image_pixel(b, dx, dy + y), wp_image_pixel(a, sx, sy + y),
               sizeof(float) * (size_t)w * (size_t)a->channels);
}

wp_status wp_stereo_split(const wp_image *img, wp_stereo mode, wp_image *eyes[2],
                          wp_error *err)
{
    eyes[0] = eyes[1] = NULL;
    bool tb = mode == WP_STEREO_TB;
    int w = tb ? img->width : img->width / 2, h = tb ? img->height / 2 : img->height;
    if ((tb ? img->height : img->width) % 2 || w < 1 || h < 1)
        return wp_error_set(err, WP_ERR_DATA,
                            "a %s stereo image needs an even %s, got %d×%d",
                            wp_stereo_name(mode), tb ? "height" : "width", img->width,
                            img->height);
    for (int e = 0; e < 2; e++) {
        wp_status s = wp_image_create_padded_like(&eyes[e], img, w, h, WP_IMAGE_PAD, err);
        if (s != WP_OK) {
            wp_image_destroy(eyes[0]);
            eyes[0] = NULL;
            return s;
        }
        wp_meta_remove(&eyes[e]->meta, "worldproj:stereo");
        copy_block(img, tb ? 0 : e * w, tb ? e * h : 0, eyes[e], 0, 0, w, h);
    }
    return WP_OK;
}

wp_status wp_stereo_join(wp_image *const eyes[2], wp_stereo mode, wp_image **out,
                         wp_error *err)
{
    bool tb = mode == WP_STEREO_TB;
    int w = eyes[0]->width, h = eyes[0]->height;
    if (eyes[1]->width != w || eyes[1]->height != h || eyes[1]->channels != eyes[0]->channels)
        return wp_error_set(err, WP_ERR_INTERNAL, "the two eyes differ in size");
    wp_status s = wp_image_create_like(out, eyes[0], tb ? w : 2 * w, tb ? 2 * h : h, err);
    if (s != WP_OK)
        return s;
    for (int e = 0; e < 2; e++)
        copy_block(eyes[e], 0, 0, *out, tb ? 0 : e * w, tb ? e * h : 0, w, h);
    return wp_meta_set(&(*out)->meta, "worldproj:stereo", wp_stereo_name(mode), err);
}

wp_status wp_envmap_set_fov(wp_envmap_kind *kind, double fov, wp_error *err)
{
    const wp_proj_class *c = kind->cls;
    if (!(fov > 0 && fov <= 360))
        return wp_error_set(err, WP_ERR_USAGE, "a field of view of %g° is not in (0, 360]",
                            fov);
    if (wp_fisheye_is(c))
        kind->param[WP_FISHEYE_FOV] = fov;
    else if (c == &wp_proj_dfisheye || c == &wp_proj_dualparaboloid)
        kind->param[3] = kind->param[10] = fov; /* each lens's (proj_dfisheye.c) */
    else if (c == &wp_proj_sphstereo || c == &wp_proj_cylindrical ||
             c == &wp_proj_cylindricalea)
        kind->param[0] = fov; /* across the frame */
    else if (c == &wp_proj_fisheye_v360 || c == &wp_proj_equisolid_v360 ||
             c == &wp_proj_orthographic_v360)
        kind->param[0] = kind->param[1] = fov; /* v360's h_fov and v_fov */
    else if (c == &wp_proj_pannini && fov < 180)
        kind->param[1] = fov;
    else if (c == &wp_proj_persp && fov < 180)
        kind->param[0] = fov;
    else if (c == &wp_proj_persp || c == &wp_proj_pannini)
        return wp_error_set(err, WP_ERR_USAGE,
                            "a %s view's field of view is under 180°, not %g°", c->name, fov);
    else
        return wp_error_set(err, WP_ERR_USAGE, "a %s map has no field of view to set",
                            c->name);
    return WP_OK;
}

double wp_envmap_fov(const wp_proj_class *c, const double param[WP_PROJ_MAX_PARAMS])
{
    if (wp_fisheye_is(c))
        return param[WP_FISHEYE_FOV];
    if (c == &wp_proj_dfisheye || c == &wp_proj_dualparaboloid)
        return param[3];
    if (c == &wp_proj_sphstereo || c == &wp_proj_cylindrical || c == &wp_proj_persp ||
        c == &wp_proj_cylindricalea)
        return param[0];
    /* v360's lenses: one field for both axes, as --out-fov sets them */
    if ((c == &wp_proj_fisheye_v360 || c == &wp_proj_equisolid_v360 ||
         c == &wp_proj_orthographic_v360) &&
        param[0] == param[1])
        return param[0];
    if (c == &wp_proj_pannini)
        return param[1];
    return 0;
}
