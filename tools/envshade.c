/* envshade — Greene's Figure 8: a row of spheres shaded from a world
 * projection, from fully diffuse to a perfect mirror, each reflecting
 * dc·D + sc·S: D from the diffuse illumination table (spherical harmonics
 * of the input, as diffusemap makes it, or diffusemap's own output) read
 * by the normal, S from the input's cube and its six mip-map pyramids,
 * filtered over each pixel's reflection cone with EWA. Also refraction and
 * the "cheap chrome" colour table. The picture to judge a lighting map by.
 *
 * Parse, read, make the cube (unless the input is one) and its pyramid,
 * make the diffuse table, render the spheres in the library
 * (libproj/lighting/shade.c), write.
 */
#include "cli.h"
#include "seq.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const int shared[] = {OPT_SIZE, OPT_FILTER, OPT_FROM, OPT_IN_LAYOUT, OPT_IN_FACE_ORDER, OPT_IN_FACE_ROTATION, OPT_VERBOSE, OPT_ROTATE, OPT_TYPE, OPT_COMPRESSION,
                             OPT_FORMAT, OPT_CS_IN, OPT_CS_OUT, OPT_THREADS, OPT_QUIET,
                             OPT_HELP, OPT_VERSION,
                             CLI_IN_GEOMETRY, 0};

enum { OPT_SPHERE = OPT_TOOL_BASE, OPT_DIFFUSE, OPT_ORDER,
       OPT_FACE, OPT_REFRACT, OPT_CHROME, OPT_BACKGROUND, OPT_EXPOSURE };

static const cli_option own[] = {
    {OPT_SIZE, "size", 's', "N", "each sphere's square cell, in pixels (default 128)"},
    {OPT_FILTER, "filter", 'f', "NAME",
     "specular filter: ewa (the reflection cone in the mip pyramid; the "
     "default), bilinear or nearest (one ray per pixel)"},
    {OPT_ROTATE, "rotate", 'r', "YAW,PITCH,ROLL",
     "turn the camera (degrees; default: looking at the front, +Z)"},
    {OPT_SPHERE, "sphere", 0, "DC,SC[,GLOSS]",
     "a sphere with diffuse coefficient DC, specular SC and an optional gloss "
     "angle in degrees that widens the reflection cone; repeat for more "
     "(default: five from 1,0 to 0,1)"},
    {OPT_DIFFUSE, "diffuse", 0, "FILE",
     "the diffuse table: diffusemap's output (default: made from INPUT by "
     "spherical harmonics)"},
    {OPT_ORDER, "order", 0, "N", "SH order of the diffuse table made from INPUT, 0 to 8 (default 2)"},
    {OPT_FACE, "face", 0, "N",
     "face of the specular cube made from a non-cube INPUT (default: the "
     "largest power of two not above its natural cube face, at most 1024)"},
    {OPT_REFRACT, "refract", 0, "IOR",
     "refraction in place of reflection: the environment along the ray "
     "refracted at the front surface (index of refraction IOR >= 1)"},
    {OPT_CHROME, "chrome", 0, NULL,
     "cheap chrome: shade from the built-in elevation colour table (envgen's "
     "gradient) instead of a map; then only OUTPUT is given"},
    {OPT_BACKGROUND, "background", 'b', "R,G,B",
     "linear colour behind the spheres (default: transparent)"},
    {OPT_EXPOSURE, "exposure", 'e', "EV", "scale the colours by 2^EV (default 0)"},
    SEQ_RANGE_OPTIONS,
    {0, NULL, 0, NULL, NULL},
};

/* The spellings this tool had before every tool spelled them alike. */
static const cli_alias aliases[] = {
    {"input-projection", 0, OPT_FROM},
    {NULL, 0, 0},
};

typedef struct ctx {
    const char *in_projection, *diffuse;
    int order, face;
    bool chrome;
    wp_shade_sphere spheres[WP_SHADE_MAX_SPHERES];
    int count;
    wp_shade_options so;
    seq_opts seq;
} ctx;

static ctx context = {.order = 2};

static double parse_number(const char *name, const char *v, double lo, double hi)
{
    char *end;
    double x = strtod(v, &end);
    if (end == v || *end || !(x >= lo && x <= hi))
        cli_usage_error("--%s: '%s' is not a number from %g to %g", name, v, lo, hi);
    return x;
}

static bool handle(void *user, int id, const char *v)
{
    ctx *c = user;
    double a[3] = {0, 0, 0};
    char tail;
    switch (id) {
    case OPT_FROM: c->in_projection = v; return false; /* checked by cli.c */
    case OPT_SPHERE: {
        int n = sscanf(v, "%lf,%lf,%lf%c", &a[0], &a[1], &a[2], &tail);
        if ((n != 2 && n != 3) || !(a[0] >= 0 && a[0] <= 100) || !(a[1] >= 0 && a[1] <= 100) ||
            !(a[2] >= 0 && a[2] <= 85))
            cli_usage_error("--sphere: '%s' is not DC,SC or DC,SC,GLOSS (coefficients "
                            "0 to 100, gloss 0 to 85 degrees)", v);
        if (c->count == WP_SHADE_MAX_SPHERES)
            cli_usage_error("--sphere: at most %d spheres", WP_SHADE_MAX_SPHERES);
        c->spheres[c->count++] = (wp_shade_sphere){a[0], a[1], a[2]};
        return true;
    }
    case OPT_DIFFUSE: c->diffuse = v; return true;
    case OPT_ORDER: c->order = cli_parse_int("order", v, 0, WP_SH_MAX_ORDER); return true;
    case OPT_FACE: c->face = cli_parse_int("face", v, 1, 8192); return true;
    case OPT_REFRACT: c->so.ior = parse_number("refract", v, 1, 10); return true;
    case OPT_CHROME: c->chrome = true; return true;
    case OPT_BACKGROUND:
        if (sscanf(v, "%lf,%lf,%lf%c", &a[0], &a[1], &a[2], &tail) != 3 ||
            !(fabs(a[0]) < 1e30 && fabs(a[1]) < 1e30 && fabs(a[2]) < 1e30))
            cli_usage_error("--background: '%s' is not R,G,B", v);
        c->so.background = true;
        for (int i = 0; i < 3; i++)
            c->so.background_rgb[i] = (float)a[i];
        return true;
    case OPT_EXPOSURE: c->so.scale = exp2(parse_number("exposure", v, -64, 64)); return true;
    }
    return seq_handle(&c->seq, id, v);
}

static const cli_tool tool = {
    .name = "envshade",
    .summary = "Render spheres shaded from a world projection, diffuse to mirror "
               "(Greene's Figure 8).",
    .usage = "[options] INPUT OUTPUT",
    .details = "Each sphere reflects DC*D + SC*S: D, the diffuse illumination E/pi, from\n"
               "a small table read by the normal (bilinear); S, the environment\n"
               "filtered over the pixel's reflection cone (from the rays through its\n"
               "corners) with EWA inside the cube's mip pyramid, blending two levels.\n"
               "A constant environment L gives (DC + SC) L. The camera is\n"
               "orthographic and looks at the front (+Z), right is -X: a mirror\n"
               "sphere's centre shows what is behind the camera (-Z).\n"
               "The spheres sit side by side, each in an NxN cell; outside them the\n"
               "image is transparent (an alpha channel), or --background.\n"
               "INPUT and OUTPUT may be '-' (EXR on standard output).\n",
    .shared = shared,
    .own = own,
    .positional = -1,
    .handle = handle,
    .ctx = &context,
    .aliases = aliases,
};

/* The input as a cube source with its pyramid (the input itself when it
 * is a cube). */
static wp_source *specular_cube(const cli_opts *o, wp_source *src, wp_image *like)
{
    if (src->proj.cls == &wp_proj_cube)
        return src;
    wp_error err = {0};
    int w = context.face ? context.face : cli_pow2_face(src, 1024);
    wp_proj cube;
    wp_image *faces[6] = {0};
    wp_source *out = NULL;
    wp_resample_options ro;
    cli_resample_options(o, &ro);
    wp_rotation_identity(ro.rotation); /* the camera turns, not the world */
    ro.progress = NULL;
    wp_status s = wp_proj_init(&cube, &wp_proj_cube, w, w, &err);
    for (int f = 0; f < 6 && s == WP_OK; f++)
        s = wp_image_create_like(&faces[f], like, w, w, &err);
    if (s == WP_OK)
        s = wp_resample(src, &cube, faces, &ro, &err);
    if (s == WP_OK)
        s = wp_source_create(&out, &cube, faces, &err);
    if (s == WP_OK && o->filter == WP_FILTER_EWA)
        s = wp_source_build_pyramid(out, &err);
    for (int f = 0; f < 6; f++)
        wp_image_destroy(faces[f]);
    if (s != WP_OK)
        cli_fail(&err);
    return out;
}

/* D as a 64x32 latlong table from the input's SH coefficients (what
 * diffusemap writes by default). */
static wp_source *diffuse_table(const wp_source *src, const char *inname)
{
    wp_error err = {0};
    wp_texels *t = NULL;
    static wp_sh sh;
    wp_source *out = NULL;
    wp_status s = wp_texels_create(&t, src, &err);
    if (s == WP_OK)
        s = wp_sh_project(t, context.order, &sh, &err);
    if (s != WP_OK)
        cli_fail((wp_error_prefix(&err, inname), &err));
    if (wp_shade_diffuse_table(&out, &sh, 32, &err) != WP_OK)
        cli_fail(&err);
    wp_texels_destroy(t);
    return out;
}

static cli_opts o;

/* One frame: the spheres of INPUT's frame `fr` into outp. */
static wp_status frame(void *user, int fr, const char *outp, int threads, bool progress,
                       wp_error *err_out)
{
    (void)user;
    (void)err_out; /* failures exit through cli_fail */
    char name[4096];
    if (!context.chrome && !seq_name(name, sizeof name, o.pos[0], fr))
        cli_usage_error("%s: name too long", o.pos[0]);
    const char *in = context.chrome ? NULL : name;
    wp_shade_options so = context.so; /* frames run in parallel */
    wp_error err = {0};
    wp_color *color = NULL, *color2 = NULL;
    wp_image *inputs[6] = {0}, *dimgs[6] = {0}, *img = NULL;
    wp_source *src = NULL, *spec = NULL, *diff = NULL;
    static wp_scene chrome;
    int colour = 3;

    if (context.chrome) {
        wp_scene_init(&chrome, WP_SCENE_GRADIENT);
        if (cli_color(&o, &color, &err) != WP_OK ||
            wp_source_create_fn(&src, 3, wp_scene_eval, &chrome, &err) != WP_OK)
            cli_fail(&err);
        spec = diff = src;
    } else {
        const char *inname = strcmp(in, "-") ? in : "<stdin>";
        src = cli_load(&o, in, context.in_projection, NULL, &wp_proj_latlong, &color, inputs);
        const wp_image *i0 = inputs[0];
        colour = i0->alpha == i0->channels - 1 && i0->channels > 1 ? i0->channels - 1
                                                                   : i0->channels;
        spec = specular_cube(&o, src, inputs[0]);
        if (context.diffuse) {
            diff = cli_load(&o, context.diffuse, NULL, NULL, &wp_proj_latlong, &color2, dimgs);
            if (diff->channels != src->channels) {
                wp_error_set(&err, WP_ERR_DATA, "%s: %d channels, %s has %d", context.diffuse,
                             diff->channels, inname, src->channels);
                cli_fail(&err);
            }
        } else {
            diff = diffuse_table(src, inname);
        }
    }
    so.size = o.size_w ? o.size_w : 128;
    so.filter = (wp_filter)o.filter;
    memcpy(so.rotation, o.rotation, sizeof o.rotation);
    so.threads = threads;
    so.progress = progress ? cli_progress : NULL;
    so.progress_user = &o;
    if (wp_shade_render(diff, spec, context.spheres, context.count, colour, &so, &img,
                        &err) != WP_OK)
        cli_fail(&err);
    cli_progress_done();
    if (inputs[0]) {
        memcpy(img->chname, inputs[0]->chname, sizeof img->chname[0] * (size_t)colour);
        img->type = inputs[0]->type;
        const char *cs = wp_meta_get(&inputs[0]->meta, "worldproj:source-colorspace");
        if (cs && wp_meta_set(&img->meta, "worldproj:source-colorspace", cs, &err) != WP_OK)
            cli_fail(&err);
    }
    char what[WP_META_VALUE_SIZE];
    int len = snprintf(what, sizeof what, "%s%s", context.chrome ? "chrome" : "spheres",
                       so.ior > 0 ? " refract" : "");
    for (int k = 0; k < context.count && len < (int)sizeof what - 40; k++)
        len += snprintf(what + len, sizeof what - (size_t)len, " %g,%g,%g",
                        context.spheres[k].dc, context.spheres[k].sc, context.spheres[k].gloss);
    if (wp_meta_set(&img->meta, "worldproj:envshade", what, &err) != WP_OK ||
        cli_write(&o, color, outp, &img, 1, &err) != WP_OK)
        cli_fail(&err);
    wp_image_destroy(img);
    for (int i = 0; i < 6; i++) {
        wp_image_destroy(inputs[i]);
        wp_image_destroy(dimgs[i]);
    }
    if (diff != src)
        wp_source_destroy(diff);
    if (spec != src)
        wp_source_destroy(spec);
    wp_source_destroy(src);
    wp_color_destroy(color);
    wp_color_destroy(color2);
    return WP_OK;
}

int main(int argc, char **argv)
{
    wp_shade_options_init(&context.so);
    cli_parse(&tool, argc, argv, &o);
    if (context.chrome && (context.diffuse || context.in_projection || context.face))
        cli_usage_error("--chrome shades from its colour table: no --diffuse, "
                        "--from or --face");
    if (o.npos != (context.chrome ? 1 : 2))
        cli_usage_error(context.chrome ? "--chrome takes only OUTPUT" :
                                         "expected 2 arguments (INPUT OUTPUT), got %d",
                        o.npos);
    if (o.size_h && o.size_h != o.size_w)
        cli_usage_error("--size: cells are square");
    cli_check_outputs(&o, o.pos[o.npos - 1]);
    if (!context.count)
        context.count = wp_shade_default_spheres(context.spheres);
    return seq_run(&o, &context.seq, NULL, context.chrome ? NULL : o.pos[0], o.pos[o.npos - 1],
                   frame, NULL);
}
