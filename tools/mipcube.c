/* mipcube — a prefiltered cube from a world projection: six mip-map
 * pyramids, plain box reductions (Greene's mip-maps) or glossy lobes per
 * level (cosine power or GGX), written as one tiled, mip-mapped OpenEXR
 * or TIFF cube (what OpenImageIO's texture system reads), a KTX or DDS
 * cube texture (what engines load), or one file per level; and the
 * split-sum BRDF table beside it.
 *
 * Parse, read, identify, prefilter in the library (libproj/lighting/prefilter.c),
 * join each level's faces in the layout, write.
 */
#include "cli.h"
#include "seq.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

static const int shared[] = {OPT_SIZE, OPT_FROM, OPT_IN_LAYOUT, OPT_IN_FACE_ORDER, OPT_IN_FACE_ROTATION, OPT_OUT_LAYOUT, OPT_OUT_FACE_ORDER, OPT_OUT_FACE_ROTATION, OPT_VERBOSE,
                             OPT_ROTATE, OPT_TYPE, OPT_COMPRESSION, OPT_CS_IN, OPT_THREADS,
                             OPT_QUIET, OPT_HELP, OPT_VERSION,
                             CLI_IN_GEOMETRY, 0};

enum {
    OPT_KIND = OPT_TOOL_BASE,
    OPT_LEVELS,
    OPT_LEVELS_TEMPLATE,
    OPT_BRDF_LUT,
    OPT_BRDF_FORM,
    OPT_BRDF_SIZE
};

static const cli_option own[] = {
    {OPT_SIZE, "size", 's', "N",
     "face edge of level 0, a power of two (default: the largest power of two "
     "not above the input's natural cube face, at most 1024)"},
    {OPT_OUT_LAYOUT, "out-layout", 0, "NAME",
     "cube layout of --levels-template files: exr (default; 1x6 when OUTPUT is "
     "KTX or DDS), 6x1, 1x6, 3x2, vcross, hcross, faces (the template then "
     "needs %s too)"},
    {OPT_COMPRESSION, "compression", 0, "NAME",
     "EXR compression (none, zip, zips, piz, rle, pxr24, b44, dwaa; default "
     "zip), or for KTX and DDS none (RGBA half or float) or rgb9e5"},
    {OPT_KIND, "kind", 'k', "NAME",
     "box (2x2 reductions), phong (cosine power N^2 at a level of N-pixel "
     "faces), ggx (roughness level/(levels-1); the default) or charlie (the "
     "sheen lobe, roughness level/(levels-1), at least 0.1)"},
    {OPT_LEVELS, "levels", 0, "N", "number of levels (default: all, down to 1x1 faces)"},
    {OPT_LEVELS_TEMPLATE, "levels-template", 0, "NAME",
     "also write each level to its own file, %d replaced by the level"},
    {OPT_BRDF_LUT, "brdf-lut", 0, "FILE",
     "also write the split-sum BRDF table (any format; .ktx2 a 2D texture): "
     "x n.v, y roughness, R scale and G bias of F0, B Charlie sheen albedo"},
    {OPT_BRDF_FORM, "brdf-form", 0, "NAME",
     "split (R = A, G = B; default) or multiscatter (R = B, G = A + B, as "
     "Filament's DFG)"},
    {OPT_BRDF_SIZE, "brdf-size", 0, "N", "the BRDF table's width and height (default 128)"},
    SEQ_RANGE_OPTIONS,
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
    const char *in_projection, *levels_template, *brdf_lut;
    wp_brdf_form brdf_form;
    int brdf_size;
    wp_prefilter_options pf;
    seq_opts seq;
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
            cli_usage_error("--kind: '%s' is not box, phong, ggx or charlie", v);
        c->pf.kind = (wp_prefilter_kind)k;
        return true;
    }
    case OPT_LEVELS: c->pf.levels = cli_parse_int("levels", v, 1, 32); return true;
    case OPT_BRDF_LUT: c->brdf_lut = v; return true;
    case OPT_BRDF_SIZE: c->brdf_size = cli_parse_int("brdf-size", v, 1, 4096); return true;
    case OPT_BRDF_FORM:
        if (strcmp(v, "split") && strcmp(v, "multiscatter"))
            cli_usage_error("--brdf-form: '%s' is not split or multiscatter", v);
        c->brdf_form = strcmp(v, "split") ? WP_BRDF_MULTISCATTER : WP_BRDF_SPLIT;
        return true;
    case OPT_LEVELS_TEMPLATE: {
        /* one %d, and one %s for --layout faces */
        const char *p = strstr(v, "%d"), *q = strstr(v, "%s");
        int percents = 0;
        for (const char *c = v; (c = strchr(c, '%')); c++)
            percents++;
        if (!p || strstr(p + 1, "%d") || (q && strstr(q + 1, "%s")) || percents != 1 + !!q)
            cli_usage_error("--levels-template: '%s' needs one %%d (e.g. level_%%d.exr)", v);
        c->levels_template = v;
        return true;
    }
    }
    return seq_handle(&c->seq, id, v);
}

static const cli_tool tool = {
    .name = "mipcube",
    .summary = "Make a prefiltered cube (six mip-map pyramids) from a world projection.",
    .usage = "[options] INPUT OUTPUT",
    .details = "OUTPUT is a tiled (64x64), mip-mapped OpenEXR cube in the N x 6N layout\n"
               "with the envmap attribute, as OpenImageIO's texture system reads it\n"
               "(below 1x6 OpenEXR's chain goes on to 1x3 and 1x1: box reductions\n"
               "that are not cubes); .tx or .tif: the same as tiled TIFF. OUTPUT.ktx2, .ktx (KTX 1.1) and .dds are GPU cube\n"
               "textures with exactly the levels made, faces in KTX/Vulkan order and\n"
               "orientation, RGBA half (float with --type float). INPUT and OUTPUT may\n"
               "be '-' (OUTPUT: the same EXR, through a temporary file, never to a\n"
               "terminal).\n",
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

/* Level l's faces joined in layout L, with the input's channels and type
 * and the level's metadata (kind, roughness or exponent). */
static wp_image *level_image(wp_image *const faces[6], const wp_layout *L, const wp_image *like,
                             int l, int face)
{
    wp_error err = {0};
    wp_image *j = NULL;
    if (wp_layout_join(faces, L, &j, &err) != WP_OK)
        cli_fail(&err);
    j->type = like->type == WP_TYPE_FLOAT ? WP_TYPE_FLOAT : WP_TYPE_HALF;
    memcpy(j->chname, like->chname, sizeof j->chname);
    j->alpha = like->alpha;
    if (wp_layout_to_meta(L, &j->meta, &err) != WP_OK ||
        wp_meta_set(&j->meta, "worldproj:prefilter", wp_prefilter_name(context.pf.kind),
                    &err) != WP_OK)
        cli_fail(&err);
    if (context.pf.kind != WP_PREFILTER_BOX) {
        char what[64];
        wp_lobe lobe =
            wp_prefilter_lobe(context.pf.kind, l, wp_prefilter_level_count(face), face);
        snprintf(what, sizeof what, "%.9g", lobe.param);
        if (wp_meta_set(&j->meta,
                        context.pf.kind != WP_PREFILTER_PHONG ? "worldproj:roughness"
                                                            : "worldproj:exponent",
                        what, &err) != WP_OK)
            cli_fail(&err);
    }
    return j;
}

/* --levels-template: level l in layout L, one file (or six, `faces`). */
static void write_level_file(const cli_opts *o, const wp_color *color, const wp_layout *L,
                             wp_image *const faces[6], const wp_image *like, int l, int face,
                             wp_output_set *set)
{
    wp_error err = {0};
    char name[4096];
    level_name(name, sizeof name, l);
    wp_image *img[6] = {0};
    int n = L->separate ? 6 : 1;
    if (!L->separate)
        img[0] = level_image(faces, L, like, l, face);
    for (int f = 0; f < n && L->separate; f++) {
        if (wp_layout_orient_face(faces[f], L, f, true, &img[f], &err) != WP_OK)
            cli_fail(&err);
        img[f]->type = like->type == WP_TYPE_FLOAT ? WP_TYPE_FLOAT : WP_TYPE_HALF;
        memcpy(img[f]->chname, like->chname, sizeof img[f]->chname);
        img[f]->alpha = like->alpha;
    }
    if (cli_write_set(o, color, name, img, n, set, &err) != WP_OK)
        cli_fail(&err);
    for (int f = 0; f < n; f++)
        wp_image_destroy(img[f]);
}

static cli_opts o;

/* The output layouts: L for --levels-template files, OL for OUTPUT (KTX
 * and DDS fix their faces' order and orientation, 1x6; EXR is exr). */
static const wp_layout *L, *OL;

/* One frame: INPUT's frame `fr` prefiltered into outp (and the level
 * files and BRDF table), all replacing the old ones together. */
static wp_status frame(void *user, int fr, const char *outp, int threads, bool progress,
                       wp_error *err_out)
{
    (void)user;
    (void)err_out; /* failures exit through cli_fail */
    char in[4096];
    if (!seq_name(in, sizeof in, o.pos[0], fr))
        cli_usage_error("%s: name too long", o.pos[0]);
    wp_error err = {0};
    wp_prefilter_options pf = context.pf; /* frames run in parallel */
    wp_color *color = NULL;
    wp_image *inputs[6] = {0}, *faces[6 * 32] = {0}, *joined[32] = {0};
    int levels = 0;
    wp_envmap_kind kind;
    int size[2];
    wp_source *src = cli_load_kind(&o, in, context.in_projection, NULL, NULL, &color, inputs,
                                   &kind, size);
    int w = o.size_w ? o.size_w : cli_pow2_face(src, 1024);
    pf.face = w;
    pf.threads = threads;
    memcpy(pf.rotation, o.rotation, sizeof o.rotation);
    wp_envmap_apply_pose(&kind, pf.rotation); /* a GPano pose, levelled */
    pf.progress = progress ? cli_progress : NULL;
    pf.progress_user = &o;
    if (wp_prefilter_cube(src, &pf, faces, &levels, &err) != WP_OK)
        cli_fail(&err);
    if (progress)
        cli_progress_done();
    wp_output_set *set = NULL;
    if (wp_output_set_create(&set, &err) != WP_OK)
        cli_fail(&err);
    for (int l = 0; context.levels_template && l < levels; l++)
        write_level_file(&o, color, L, &faces[l * 6], inputs[0], l, w, set);
    for (int l = 0; l < levels; l++)
        joined[l] = level_image(&faces[l * 6], OL, inputs[0], l, w);
    if (context.brdf_lut) {
        wp_image *lut = NULL;
        if (wp_brdf_lut(&lut, context.brdf_size, context.brdf_form, &err) != WP_OK ||
            cli_write_set(&o, color, context.brdf_lut, &lut, 1, set, &err) != WP_OK)
            cli_fail(&err);
        wp_image_destroy(lut);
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
    return WP_OK;
}

int main(int argc, char **argv)
{
    wp_prefilter_options_init(&context.pf);
    context.brdf_size = 128;
    cli_parse(&tool, argc, argv, &o);
    const char *outp = o.pos[1];
    static wp_layout custom;
    L = cli_out_layout(&o, &custom);
    const char *fixed = wp_io_cube_layout(outp, NULL);
    OL = wp_layout_find(fixed ? fixed : "exr");
    if (!L)
        L = OL;
    if (L->separate && !(context.levels_template && cli_is_template(context.levels_template)))
        cli_usage_error("--out-layout faces: --levels-template needs %%s too (e.g. level_%%d_%%s.exr)");
    if (!context.levels_template && strcmp(L->name, OL->name))
        cli_usage_error("--out-layout applies to --levels-template files; OUTPUT is %s",
                        fixed ? "a KTX/DDS cube (faces in KTX order)" : "always exr");
    if (o.size_h && o.size_h != o.size_w)
        cli_usage_error("--size: cube faces are square");
    if (o.size_w && !wp_prefilter_level_count(o.size_w))
        cli_usage_error("--size: %d is not a power of two", o.size_w);
    char name[4096];
    cli_check_outputs(&o, outp);
    if (context.levels_template)
        cli_check_outputs(&o, level_name(name, sizeof name, 0));
    if (context.brdf_lut)
        cli_check_outputs(&o, context.brdf_lut);
    return seq_run(&o, &context.seq, NULL, o.pos[0], outp, frame, NULL);
}
