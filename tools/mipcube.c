/* mipcube — a prefiltered cube from a world projection: six mip-map
 * pyramids, plain box reductions (Greene's mip-maps) or glossy lobes per
 * level (cosine power or GGX), written as one tiled, mip-mapped OpenEXR
 * cube (what OpenImageIO's texture system reads) or one file per level.
 *
 * Parse, read, identify, prefilter in the library (libproj/lighting/prefilter.c),
 * join each level's faces in the layout, write.
 */
#include "cli.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

static const int shared[] = {OPT_SIZE, OPT_FROM, OPT_IN_LAYOUT, OPT_IN_FACE_ORDER, OPT_IN_FACE_ROTATION, OPT_OUT_LAYOUT, OPT_OUT_FACE_ORDER, OPT_OUT_FACE_ROTATION, OPT_VERBOSE,
                             OPT_ROTATE, OPT_TYPE, OPT_COMPRESSION, OPT_CS_IN, OPT_THREADS,
                             OPT_QUIET, OPT_HELP, OPT_VERSION, 0};

enum { OPT_KIND = OPT_TOOL_BASE, OPT_LEVELS, OPT_LEVELS_TEMPLATE };

static const cli_option own[] = {
    {OPT_SIZE, "size", 's', "N",
     "face edge of level 0, a power of two (default: the largest power of two "
     "not above the input's natural cube face, at most 1024)"},
    {OPT_OUT_LAYOUT, "out-layout", 0, "NAME",
     "cube layout of --levels-template files: exr (default), 6x1, 1x6, 3x2, "
     "vcross, hcross"},
    {OPT_KIND, "kind", 'k', "NAME",
     "box (2x2 reductions), phong (cosine power N^2 at a level of N-pixel "
     "faces) or ggx (roughness level/(levels-1); the default)"},
    {OPT_LEVELS, "levels", 0, "N", "number of levels (default: all, down to 1x1 faces)"},
    {OPT_LEVELS_TEMPLATE, "levels-template", 0, "NAME",
     "also write each level to its own file, %d replaced by the level"},
    {0, NULL, 0, NULL, NULL},
};

/* The spellings this tool had before every tool spelled them alike. */
static const cli_alias aliases[] = {
    {"layout", 'l', OPT_OUT_LAYOUT},
    {"input-projection", 0, OPT_FROM},
    {"face-order", 0, OPT_OUT_FACE_ORDER},
    {"face-rotation", 0, OPT_OUT_FACE_ROTATION},
    {NULL, 0, 0},
};

typedef struct ctx {
    const char *in_projection, *levels_template;
    wp_prefilter_options pf;
} ctx;

static ctx context;

static bool handle(void *user, int id, const char *v)
{
    ctx *c = user;
    switch (id) {
    case OPT_FROM: c->in_projection = v; return false; /* checked by cli.c */
    case OPT_KIND: {
        int k = wp_prefilter_parse(v);
        if (k < 0)
            cli_usage_error("--kind: '%s' is not box, phong or ggx", v);
        c->pf.kind = (wp_prefilter_kind)k;
        return true;
    }
    case OPT_LEVELS: c->pf.levels = cli_parse_int("levels", v, 1, 32); return true;
    case OPT_LEVELS_TEMPLATE: {
        const char *p = strchr(v, '%');
        if (!p || p[1] != 'd' || strchr(p + 1, '%'))
            cli_usage_error("--levels-template: '%s' needs one %%d (e.g. level_%%d.exr)", v);
        c->levels_template = v;
        return true;
    }
    }
    return false;
}

static const cli_tool tool = {
    .name = "mipcube",
    .summary = "Make a prefiltered cube (six mip-map pyramids) from a world projection.",
    .usage = "[options] INPUT OUTPUT",
    .details = "OUTPUT is a tiled (64x64), mip-mapped OpenEXR cube in the N x 6N layout\n"
               "with the envmap attribute, as OpenImageIO's texture system reads it\n"
               "(below 1x6 OpenEXR's chain goes on to 1x3 and 1x1: box reductions\n"
               "that are not cubes). INPUT and OUTPUT may be '-' (OUTPUT: the same\n"
               "EXR, through a temporary file, never to a terminal).\n",
    .shared = shared,
    .own = own,
    .positional = 2,
    .handle = handle,
    .ctx = &context,
    .aliases = aliases,
};

/* Level l's file name: the template's %d replaced by l. */
static const char *level_name(char *buf, size_t size, int l)
{
    const char *t = context.levels_template, *p = strstr(t, "%d");
    snprintf(buf, size, "%.*s%d%s", (int)(p - t), t, l, p + 2);
    return buf;
}

int main(int argc, char **argv)
{
    wp_prefilter_options_init(&context.pf);
    cli_opts o;
    cli_parse(&tool, argc, argv, &o);
    const char *in = o.pos[0], *outp = o.pos[1];
    wp_error err = {0};
    wp_color *color = NULL;
    wp_image *inputs[6] = {0}, *faces[6 * 32] = {0}, *joined[32] = {0};
    int levels = 0;
    wp_source *src = NULL;
    wp_layout custom;
    const wp_layout *L = cli_out_layout(&o, &custom);
    if (!L)
        L = wp_layout_find("exr");
    if (L->separate)
        cli_usage_error("--out-layout: faces is not available here (one image per level)");
    if (!context.levels_template && strcmp(L->name, "exr"))
        cli_usage_error("--out-layout applies to --levels-template files; OUTPUT is always exr");
    if (o.size_h && o.size_h != o.size_w)
        cli_usage_error("--size: cube faces are square");
    if (o.size_w && !wp_prefilter_level_count(o.size_w))
        cli_usage_error("--size: %d is not a power of two", o.size_w);

    char name[4096];
    cli_check_outputs(&o, outp);
    if (context.levels_template)
        cli_check_outputs(&o, level_name(name, sizeof name, 0));
    src = cli_load(&o, in, context.in_projection, NULL, NULL, &color, inputs);

    int w = o.size_w ? o.size_w : cli_pow2_face(src, 1024);
    context.pf.face = w;
    context.pf.threads = o.threads;
    memcpy(context.pf.rotation, o.rotation, sizeof o.rotation);
    context.pf.progress = cli_progress;
    context.pf.progress_user = &o;
    if (wp_prefilter_cube(src, &context.pf, faces, &levels, &err) != WP_OK)
        cli_fail(&err);
    cli_progress_done();
    for (int l = 0; l < levels; l++) {
        const wp_layout *JL = context.levels_template ? L : wp_layout_find("exr");
        if (wp_layout_join(&faces[l * 6], JL, &joined[l], &err) != WP_OK)
            cli_fail(&err);
        wp_image *j = joined[l];
        j->type = inputs[0]->type == WP_TYPE_FLOAT ? WP_TYPE_FLOAT : WP_TYPE_HALF;
        memcpy(j->chname, inputs[0]->chname, sizeof j->chname);
        j->alpha = inputs[0]->alpha;
        char what[64];
        snprintf(what, sizeof what, "%s", wp_prefilter_name(context.pf.kind));
        if (wp_layout_to_meta(JL, &j->meta, &err) != WP_OK ||
            wp_meta_set(&j->meta, "worldproj:prefilter", what, &err) != WP_OK)
            cli_fail(&err);
        if (context.pf.kind != WP_PREFILTER_BOX) {
            wp_lobe lobe = wp_prefilter_lobe(context.pf.kind, l,
                                             wp_prefilter_level_count(w), w);
            snprintf(what, sizeof what, "%.9g", lobe.param);
            if (wp_meta_set(&j->meta,
                            context.pf.kind == WP_PREFILTER_GGX ? "worldproj:roughness"
                                                                : "worldproj:exponent",
                            what, &err) != WP_OK)
                cli_fail(&err);
        }
    }
    /* The level files and the mip-mapped file replace the old ones
     * together. */
    wp_output_set *set = NULL;
    if (wp_output_set_create(&set, &err) != WP_OK)
        cli_fail(&err);
    if (context.levels_template) {
        for (int l = 0; l < levels; l++) {
            if (cli_write_set(&o, color, level_name(name, sizeof name, l), &joined[l], 1, set,
                              &err) != WP_OK)
                cli_fail(&err);
        }
        if (strcmp(L->name, "exr"))
            for (int l = 0; l < levels; l++) {
                wp_image_destroy(joined[l]);
                joined[l] = NULL;
                if (wp_layout_join(&faces[l * 6], wp_layout_find("exr"), &joined[l], &err) != WP_OK ||
                    wp_layout_to_meta(wp_layout_find("exr"), &joined[l]->meta, &err) != WP_OK)
                    cli_fail(&err);
                joined[l]->type = inputs[0]->type == WP_TYPE_FLOAT ? WP_TYPE_FLOAT : WP_TYPE_HALF;
            }
    }
    wp_write_options wo;
    cli_write_options(&o, &wo);
    wo.set = set;
    if (wp_image_write_mipmap(joined, levels, outp, &wo, &err) != WP_OK ||
        wp_output_set_commit(set, &err) != WP_OK)
        cli_fail(&err);
    wp_output_set_destroy(set);
    for (int i = 0; i < 6 * 32; i++)
        wp_image_destroy(faces[i]);
    for (int i = 0; i < 32; i++)
        wp_image_destroy(joined[i]);
    for (int i = 0; i < 6; i++)
        wp_image_destroy(inputs[i]);
    wp_source_destroy(src);
    wp_color_destroy(color);
    return 0;
}
