/* envconvert — any world projection or cube layout to any other, by its
 * name or FFmpeg v360's (wp_envmap_kind_find), stereo pairs included.
 *
 * Parse; read the input into linear light; split a stereo input into its
 * eyes; identify each (--from, else the file's metadata, else latlong),
 * make its source and render it into the output projection; join the
 * eyes again if the output is stereo; write. Every step is the library's
 * or tools/cli.c's.
 */
#include "cli.h"

#include <stdlib.h>
#include <string.h>

enum {
    OPT_STEREO = OPT_TOOL_BASE,
    OPT_IN_STEREO,
    OPT_OUT_STEREO,
    OPT_IN_FOV,
    OPT_OUT_FOV,
    OPT_BLEND,
    OPT_PANNINI
};

static const int shared[] = {OPT_SIZE, OPT_FILTER, OPT_SUPERSAMPLE, OPT_FROM, OPT_TO, OPT_IN_LAYOUT,
                             OPT_IN_FACE_ORDER, OPT_IN_FACE_ROTATION, OPT_OUT_LAYOUT,
                             OPT_OUT_FACE_ORDER, OPT_OUT_FACE_ROTATION, OPT_VERBOSE,
                             OPT_ROTATE, OPT_TYPE,
                             OPT_COMPRESSION, OPT_FORMAT, OPT_CS_IN, OPT_CS_OUT,
                             OPT_THREADS, OPT_QUIET, OPT_HELP, OPT_VERSION,
                             CLI_IN_GEOMETRY, CLI_OUT_GEOMETRY, 0};

static const cli_option own[] = {
    {OPT_FROM, "from", 0, "NAME",
     "input projection, by its name or v360's (see the man page's table; "
     "default: from the file's metadata, else latlong)"},
    {OPT_TO, "to", 0, "NAME", "output projection (required), named as for --from"},
    {OPT_OUT_LAYOUT, "out-layout", 0, "NAME",
     "output cube layout: exr, 6x1, 1x6, 3x2, vcross, hcross, faces (default: "
     "the one --to names, else exr)"},
    {OPT_STEREO, "stereo", 0, "MODE",
     "stereo pair in and out: tb (left eye on top) or sbs (left eye on the "
     "left); each eye is converted as its own map"},
    {OPT_IN_STEREO, "in-stereo", 0, "MODE",
     "the input's stereo layout only: 2d, tb or sbs (default: from the "
     "file's metadata, else 2d)"},
    {OPT_OUT_STEREO, "out-stereo", 0, "MODE",
     "the output's stereo layout only: 2d (the left eye), tb or sbs "
     "(default: the input's)"},
    {OPT_IN_FOV, "in-fov", 0, "DEG",
     "field of view of the input's lens (fisheye, each of a dual fisheye's "
     "lenses; default 180, 190 for dfisheye), perspective or pannini view "
     "(default 90; pannini: v360's frame), or across a sg (180), cylindrical or "
     "cylindricalea (360) map"},
    {OPT_OUT_FOV, "out-fov", 0, "DEG", "field of view of the output's, as --in-fov"},
    {OPT_PANNINI, "pannini", 0, "D",
     "the Pannini distance of a pannini input or output (v360's h_fov for it; "
     "0: rectilinear, 1: cylindrical stereographic; default: an input's "
     "metadata, else 360; written into the output's)"},
    {OPT_BLEND, "blend", 0, "DEG",
     "a dual fisheye input's lenses are blended over the last DEG degrees of "
     "each field (default: the whole overlap; 0: an equal mean)"},
    {0, NULL, 0, NULL, NULL},
};

typedef struct ctx {
    const char *from, *to, *in_stereo, *out_stereo;
    double in_fov, out_fov, blend, pannini;
} ctx;

static ctx context = {.blend = -1, .pannini = -1};

static double parse_fov(const char *name, const char *v)
{
    char *end;
    double f = strtod(v, &end);
    if (end == v || *end || !(f > 0 && f <= 360))
        cli_usage_error("--%s: '%s' is not a field of view in degrees (0 to 360)", name, v);
    return f;
}

static bool handle(void *user, int id, const char *v)
{
    ctx *c = user;
    wp_envmap_kind k;
    bool has_layout;
    wp_error err;
    wp_stereo st;
    if ((id == OPT_FROM || id == OPT_TO) && wp_envmap_kind_find(v, &k, &has_layout, &err))
        cli_usage_error("--%s: %s", id == OPT_FROM ? "from" : "to", err.msg);
    if ((id == OPT_STEREO || id == OPT_IN_STEREO || id == OPT_OUT_STEREO) &&
        wp_stereo_parse(v, &st, &err) != WP_OK)
        cli_usage_error("%s", err.msg);
    switch (id) {
    case OPT_FROM: c->from = v; return true;
    case OPT_TO: c->to = v; return true;
    case OPT_STEREO: c->in_stereo = c->out_stereo = v; return true;
    case OPT_IN_STEREO: c->in_stereo = v; return true;
    case OPT_OUT_STEREO: c->out_stereo = v; return true;
    case OPT_IN_FOV: c->in_fov = parse_fov("in-fov", v); return true;
    case OPT_OUT_FOV: c->out_fov = parse_fov("out-fov", v); return true;
    case OPT_PANNINI: {
        char *end;
        c->pannini = strtod(v, &end);
        if (end == v || *end || !(c->pannini >= 0 && c->pannini <= 1e6))
            cli_usage_error("--pannini: '%s' is not a distance (0 or more)", v);
        return true;
    }
    case OPT_BLEND:
        c->blend = v[0] == '0' && !v[1] ? 0 : parse_fov("blend", v);
        return true;
    default: return false;
    }
}

/* --layout and the face options name the output's, as in latlong2cube. */
static const cli_alias aliases[] = {
    {"layout", 'l', OPT_OUT_LAYOUT},
    {"face-order", 0, OPT_OUT_FACE_ORDER},
    {"face-rotation", 0, OPT_OUT_FACE_ROTATION},
    {NULL, 0, 0},
};

static const cli_tool tool = {
    .name = "envconvert",
    .summary = "Convert any world projection or cube layout to any other.",
    .usage = "[options] --to NAME INPUT OUTPUT",
    .details = "INPUT and OUTPUT may be '-' for standard input and output (EXR by\n"
               "default). A name containing %s reads or writes six face files\n"
               "px nx py ny pz nz (the faces layout). Names: every projection's\n"
               "own (latlong, cube, eac, dfisheye, hequirect, ...), cube:LAYOUT,\n"
               "and FFmpeg v360's (e, equirect, c3x2, c6x1, c1x6, he, flat, sg, ball,\n"
               "fisheye, og, equisolid, octahedron, pannini, perspective, tetrahedron,\n"
               "tsp, barrelsplit, cylindricalea: each as v360 frames it).\n",
    .shared = shared,
    .own = own,
    .positional = 2,
    .handle = handle,
    .ctx = &context,
    .aliases = aliases,
};

static wp_stereo stereo_of(const char *name, const wp_image *img)
{
    wp_stereo st = WP_STEREO_MONO;
    wp_error err;
    const char *tag = img ? wp_meta_get(&img->meta, "worldproj:stereo") : NULL;
    if (name || tag)
        wp_stereo_parse(name ? name : tag, &st, &err);
    return st;
}

int main(int argc, char **argv)
{
    cli_opts o;
    cli_parse(&tool, argc, argv, &o);
    ctx *c = &context;
    if (!c->to)
        cli_usage_error("--to is required: the output projection");
    wp_error err = {0};
    wp_envmap_kind out, in = {0};
    bool out_has_layout, in_has_layout = false;
    wp_envmap_kind_find(c->to, &out, &out_has_layout, &err);
    if (c->from)
        wp_envmap_kind_find(c->from, &in, &in_has_layout, &err);
    if (c->out_fov > 0 && wp_envmap_set_fov(&out, c->out_fov, &err) != WP_OK)
        cli_usage_error("--out-fov: %s", err.msg);
    /* d = 0 is stored as a tiny distance: 0 means the default. */
    double pannini = c->pannini > 0 ? c->pannini : 1e-9;
    if (c->pannini >= 0 && out.cls != &wp_proj_pannini && (!c->from || in.cls != &wp_proj_pannini))
        cli_usage_error("--pannini: neither --from nor --to is pannini");
    if (c->pannini >= 0 && out.cls == &wp_proj_pannini)
        out.param[0] = pannini;
    wp_layout custom;
    const wp_layout *L = cli_out_layout(&o, &custom);
    if (!L)
        L = out_has_layout ? &out.layout
                           : wp_layout_find(cli_is_template(o.pos[1]) ? "faces" : "exr");
    L = cli_out_padded(&o, L, &custom);
    cli_check_out_pad(&o, out.cls);
    if (out.cls->planes == 6 && o.size_h && o.size_h != o.size_w)
        cli_usage_error("--size: cube faces are square (got %dx%d)", o.size_w, o.size_h);

    wp_color *color = NULL;
    wp_image *images[6] = {0}, *eyes[2] = {0}, *results[2][6] = {{0}};
    int n = 0, count[2] = {0};
    if (cli_color(&o, &color, &err) != WP_OK || cli_read(&o, color, o.pos[0], images, &n, &err) != WP_OK)
        cli_fail(&err);
    const char *in_name = strcmp(o.pos[0], "-") ? o.pos[0] : "<stdin>";
    wp_stereo ist = stereo_of(c->in_stereo, images[0]);
    wp_stereo ost = c->out_stereo ? stereo_of(c->out_stereo, NULL) : ist;
    if ((ist != WP_STEREO_MONO || ost != WP_STEREO_MONO) && (n != 1 || L->separate))
        cli_usage_error("stereo pairs are single images, not six face files");
    if (ost != WP_STEREO_MONO && ist == WP_STEREO_MONO)
        cli_usage_error("--out-stereo %s needs a stereo input (--in-stereo)", wp_stereo_name(ost));
    int neyes = ist == WP_STEREO_MONO ? 1 : 2;
    if (neyes == 2) {
        if (wp_stereo_split(images[0], ist, eyes, &err) != WP_OK)
            cli_fail((wp_error_prefix(&err, in_name), &err));
        wp_image_destroy(images[0]);
        images[0] = NULL;
    }
    int nrender = ost == WP_STEREO_MONO ? 1 : 2;
    for (int e = 0; e < nrender; e++) {
        wp_image *const *inputs = neyes == 2 ? &eyes[e] : images;
        int ninputs = neyes == 2 ? 1 : n;
        wp_envmap_kind kind;
        wp_layout named;
        const wp_layout *inL = n == 6          ? wp_layout_find("faces")
                               : in_has_layout ? &in.layout
                                               : cli_in_layout(&o, &named);
        if (wp_envmap_identify(inputs[0], c->from ? in.cls->name : NULL, inL, &wp_proj_latlong,
                               &kind, &err) != WP_OK ||
            (c->in_fov > 0 && wp_envmap_set_fov(&kind, c->in_fov, &err) != WP_OK))
            cli_fail((wp_error_prefix(&err, in_name), &err));
        if (c->pannini >= 0 && kind.cls == &wp_proj_pannini)
            kind.param[0] = pannini;
        /* A dual fisheye's lenses are blended where both see, not cut: it
         * is rendered from the image itself (blend.c), the others from a
         * source. */
        bool blend = kind.cls == &wp_proj_dfisheye;
        wp_source *src = NULL;
        wp_proj inp;
        if (blend ? wp_proj_init(&inp, kind.cls, inputs[0]->width, inputs[0]->height, &err)
                  : cli_source(&o, inputs, ninputs, &kind, &src, &err))
            cli_fail((wp_error_prefix(&err, in_name), &err));
        memcpy(inp.param, kind.param, sizeof inp.param);
        int w, h;
        wp_envmap_default_size_of(blend ? &inp : &src->proj, out.cls, o.size_w, &w, &h);
        if (o.size_h) {
            w = o.size_w;
            h = o.size_h;
        }
        cli_check_output_size(&o, (long long)w * nrender, h, out.cls->planes);
        wp_proj dst;
        wp_resample_options ro;
        cli_resample_options(&o, &ro);
        wp_envmap_apply_pose(&kind, ro.rotation); /* a GPano pose, levelled */
        if (wp_proj_init(&dst, out.cls, w, h, &err) != WP_OK)
            cli_fail(&err);
        memcpy(dst.param, out.param, sizeof dst.param);
        if (blend ? wp_envmap_render_blended(inputs[0], &kind, c->blend,
                                             o.filter == WP_FILTER_EWA, &dst, L, inputs[0],
                                             &ro, results[e], &count[e], &err)
                  : wp_envmap_render(src, &dst, L, inputs[0], &ro, results[e], &count[e],
                                     &err))
            cli_fail(&err);
        cli_progress_done();
        wp_source_destroy(src);
    }
    wp_image *joined = NULL, *pair[2] = {results[0][0], results[1][0]};
    if (nrender == 2 && wp_stereo_join(pair, ost, &joined, &err) != WP_OK)
        cli_fail(&err);
    if (cli_write(&o, color, o.pos[1], joined ? &joined : results[0], joined ? 1 : count[0],
                  &err) != WP_OK)
        cli_fail(&err);
    wp_image_destroy(joined);
    for (int e = 0; e < 2; e++)
        for (int i = 0; i < 6; i++)
            wp_image_destroy(results[e][i]);
    for (int i = 0; i < 6; i++)
        wp_image_destroy(images[i]);
    wp_image_destroy(eyes[0]);
    wp_image_destroy(eyes[1]);
    wp_color_destroy(color);
    return 0;
}
