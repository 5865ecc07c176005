/* mipcube — a prefiltered cube from a world projection: six mip-map
 * pyramids, plain box reductions (Greene's mip-maps) or glossy lobes per
 * level (cosine power or GGX), written as one tiled, mip-mapped OpenEXR
 * cube (what OpenImageIO's texture system reads) or one file per level.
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

static const int shared[] = {OPT_SIZE, OPT_LAYOUT, OPT_FACE_ORDER, OPT_FACE_ROTATION,
                             OPT_ROTATE, OPT_TYPE, OPT_COMPRESSION, OPT_CS_IN, OPT_THREADS,
                             OPT_QUIET, OPT_HELP, OPT_VERSION, 0};

enum { OPT_INPUT_PROJECTION = OPT_TOOL_BASE, OPT_KIND, OPT_LEVELS, OPT_LEVELS_TEMPLATE };

static const cli_option own[] = {
    {OPT_SIZE, "size", 's', "N",
     "face edge of level 0, a power of two (default: the largest power of two "
     "not above the input's natural cube face, at most 1024)"},
    {OPT_LAYOUT, "layout", 'l', "NAME",
     "cube layout of --levels-template files: exr (default), 6x1, 1x6, 3x2, "
     "vcross, hcross"},
    {OPT_INPUT_PROJECTION, "input-projection", 0, "NAME",
     "input projection: latlong, equalarea, cube, angular or mirrorball "
     "(default: from the file's metadata, else latlong)"},
    {OPT_KIND, "kind", 'k', "NAME",
     "box (2x2 reductions), phong (cosine power N^2 at a level of N-pixel "
     "faces) or ggx (roughness level/(levels-1); the default)"},
    {OPT_LEVELS, "levels", 0, "N", "number of levels (default: all, down to 1x1 faces)"},
    {OPT_LEVELS_TEMPLATE, "levels-template", 0, "NAME",
     "also write each level to its own file, %d replaced by the level"},
    SEQ_RANGE_OPTIONS,
    {0, NULL, 0, NULL, NULL},
};

typedef struct ctx {
    const char *in_projection, *levels_template;
    wp_prefilter_options pf;
    seq_opts seq;
} ctx;

static ctx context;

static bool handle(void *user, int id, const char *v)
{
    ctx *c = user;
    switch (id) {
    case OPT_INPUT_PROJECTION:
        if (!wp_proj_find(v))
            cli_usage_error("--input-projection: unknown projection '%s'", v);
        c->in_projection = v;
        return true;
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
    return seq_handle(&c->seq, id, v);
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
};

/* The mip-mapped EXR on standard output: OpenEXR writes tiled files by
 * seeking, so it is made in a temporary file first and then copied. */
static wp_status write_stdout(wp_image *const levels[], int n, const wp_write_options *wo,
                              wp_error *err)
{
    const char *dir = getenv("TMPDIR");
    char tdir[4000], tmp[4096];
    if (snprintf(tdir, sizeof tdir, "%s/mipcube.XXXXXX", dir && *dir ? dir : "/tmp") >=
        (int)sizeof tdir)
        return wp_error_set(err, WP_ERR_CANTCREATE, "TMPDIR: name too long");
    if (!mkdtemp(tdir))
        return wp_error_set(err, WP_ERR_CANTCREATE, "%s: %s", tdir, strerror(errno));
    snprintf(tmp, sizeof tmp, "%s/cube.exr", tdir);
    wp_status s = wp_image_write_mipmap(levels, n, tmp, wo, err);
    FILE *f = s == WP_OK ? fopen(tmp, "rb") : NULL;
    if (s == WP_OK && !f)
        s = wp_error_set(err, WP_ERR_IO, "%s: %s", tmp, strerror(errno));
    char buf[1 << 16];
    size_t got;
    while (f && s == WP_OK && (got = fread(buf, 1, sizeof buf, f)) > 0)
        if (fwrite(buf, 1, got, stdout) != got)
            s = wp_error_set(err, WP_ERR_IO, "<stdout>: %s", strerror(errno));
    if (f && s == WP_OK && ferror(f))
        s = wp_error_set(err, WP_ERR_IO, "%s: read failed", tmp);
    if (s == WP_OK && fflush(stdout) != 0)
        s = wp_error_set(err, WP_ERR_IO, "<stdout>: %s", strerror(errno));
    if (f)
        fclose(f);
    unlink(tmp);
    rmdir(tdir);
    return s;
}

static cli_opts o;

/* One frame: INPUT's frame `frame` prefiltered into outp. */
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
    wp_source *src = NULL;
    wp_layout custom;
    const wp_layout *L = cli_layout(&o, &custom);
    if (!L)
        L = wp_layout_find("exr");
    if (L->separate)
        cli_usage_error("--layout: faces is not available here (one image per level)");
    if (!context.levels_template && strcmp(L->name, "exr"))
        cli_usage_error("--layout applies to --levels-template files; OUTPUT is always exr");
    if (o.size_h && o.size_h != o.size_w)
        cli_usage_error("--size: cube faces are square");
    if (!strcmp(outp, "-") && isatty(1)) {
        wp_error_set(&err, WP_ERR_CANTCREATE, "<stdout>: refusing to write an image to a terminal");
        cli_fail(&err);
    }
    src = cli_load(&o, in, context.in_projection, NULL, &wp_proj_latlong, &color, inputs);

    int w = o.size_w ? o.size_w : cli_pow2_face(src, 1024);
    pf.face = w;
    pf.threads = threads;
    memcpy(pf.rotation, o.rotation, sizeof o.rotation);
    pf.progress = progress ? cli_progress : NULL;
    pf.progress_user = &o;
    if (wp_prefilter_cube(src, &pf, faces, &levels, &err) != WP_OK)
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
        snprintf(what, sizeof what, "%s", wp_prefilter_name(pf.kind));
        if (wp_layout_to_meta(JL, &j->meta, &err) != WP_OK ||
            wp_meta_set(&j->meta, "worldproj:prefilter", what, &err) != WP_OK)
            cli_fail(&err);
        if (pf.kind != WP_PREFILTER_BOX) {
            wp_lobe lobe = wp_prefilter_lobe(pf.kind, l,
                                             wp_prefilter_level_count(w), w);
            snprintf(what, sizeof what, "%.9g", lobe.param);
            if (wp_meta_set(&j->meta,
                            pf.kind == WP_PREFILTER_GGX ? "worldproj:roughness"
                                                                : "worldproj:exponent",
                            what, &err) != WP_OK)
                cli_fail(&err);
        }
    }
    if (context.levels_template) {
        for (int l = 0; l < levels; l++) {
            char name[4096];
            const char *p = strstr(context.levels_template, "%d");
            snprintf(name, sizeof name, "%.*s%d%s", (int)(p - context.levels_template),
                     context.levels_template, l, p + 2);
            if (cli_write(&o, color, name, &joined[l], 1, &err) != WP_OK)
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
    if ((strcmp(outp, "-") ? wp_image_write_mipmap(joined, levels, outp, &wo, &err)
                           : write_stdout(joined, levels, &wo, &err)) != WP_OK)
        cli_fail(&err);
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
    cli_parse(&tool, argc, argv, &o);
    if (o.size_w && !wp_prefilter_level_count(o.size_w))
        cli_usage_error("--size: %d is not a power of two", o.size_w);
    return seq_run(&o, &context.seq, NULL, o.pos[0], o.pos[1], frame, NULL);
}
