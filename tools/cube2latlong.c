/* cube2latlong — a cube map in any layout (or any other world projection)
 * to a latitude-longitude panorama or Hall's equal-area map.
 *
 * Parse, read into linear light, identify the layout, resample through the
 * library's one engine, write.
 */
#include "cli.h"

#include <string.h>

static const int shared[] = {OPT_SIZE, OPT_FILTER, OPT_SUPERSAMPLE, OPT_PROJECTION,
                             OPT_LAYOUT, OPT_FACE_ORDER, OPT_FACE_ROTATION,
                             OPT_ROTATE, OPT_TYPE, OPT_COMPRESSION, OPT_FORMAT,
                             OPT_CS_IN, OPT_CS_OUT, OPT_THREADS, OPT_QUIET,
                             OPT_HELP, OPT_VERSION, 0};

enum { OPT_INPUT_PROJECTION = OPT_TOOL_BASE };

static const cli_option own[] = {
    {OPT_PROJECTION, "projection", 'p', "NAME",
     "output projection: latlong or equalarea (default latlong)"},
    {OPT_LAYOUT, "layout", 'l', "NAME",
     "input cube layout: exr, 6x1, 1x6, 3x2, vcross, hcross, faces "
     "(default: from the file's metadata or proportions)"},
    {OPT_INPUT_PROJECTION, "input-projection", 0, "NAME",
     "input projection: cube, latlong, equalarea, angular or mirrorball "
     "(default: from the file's metadata, else cube)"},
    {0, NULL, 0, NULL, NULL},
};

typedef struct ctx {
    const char *out_projection, *in_projection;
} ctx;

static bool handle(void *user, int id, const char *v)
{
    ctx *c = user;
    const wp_proj_class *cls = wp_proj_find(v);
    if (id == OPT_PROJECTION) {
        if (cls != &wp_proj_latlong && cls != &wp_proj_equalarea)
            cli_usage_error("--projection: '%s' is not latlong or equalarea", v);
        c->out_projection = v;
        return true;
    }
    if (id == OPT_INPUT_PROJECTION) {
        if (!cls)
            cli_usage_error("--input-projection: unknown projection '%s'", v);
        c->in_projection = v;
        return true;
    }
    return false;
}

static ctx context;

static const cli_tool tool = {
    .name = "cube2latlong",
    .summary = "Convert a cube map (any layout) to a latitude-longitude panorama.",
    .usage = "[options] INPUT OUTPUT",
    .details = "INPUT and OUTPUT may be '-' for standard input and output (EXR by\n"
               "default). An INPUT name containing %s reads six face files\n"
               "px nx py ny pz nz (the faces layout). --size N makes a 2N x N map.\n",
    .shared = shared,
    .own = own,
    .positional = 2,
    .handle = handle,
    .ctx = &context,
};

int main(int argc, char **argv)
{
    cli_opts o;
    cli_parse(&tool, argc, argv, &o);
    const char *in = o.pos[0], *outp = o.pos[1];
    wp_error err = {0};
    wp_color *color = NULL;
    wp_image *inputs[6] = {0}, *outputs[6] = {0};
    int nin = 0, nout = 0;
    wp_source *src = NULL;
    wp_layout custom;
    const wp_layout *L = cli_layout(&o, &custom);
    const wp_proj_class *cls =
        context.out_projection ? wp_proj_find(context.out_projection) : &wp_proj_latlong;

    if (cli_color(&o, &color, &err) != WP_OK ||
        cli_read(&o, color, in, inputs, &nin, &err) != WP_OK)
        cli_fail(&err);
    if (nin == 6)
        L = wp_layout_find("faces");
    wp_envmap_kind kind;
    if (wp_envmap_identify(inputs[0], context.in_projection, L, &wp_proj_cube,
                           &kind, &err) != WP_OK ||
        cli_source(&o, inputs, nin, &kind, &src, &err) != WP_OK)
        cli_fail((wp_error_prefix(&err, strcmp(in, "-") ? in : "<stdin>"), &err));

    int w, h;
    wp_envmap_default_size(src, cls, o.size_w, &w, &h);
    if (o.size_h) {
        w = o.size_w;
        h = o.size_h;
    }
    wp_proj dst;
    wp_resample_options ro;
    cli_resample_options(&o, &ro);
    if (wp_proj_init(&dst, cls, w, h, &err) != WP_OK ||
        wp_envmap_render(src, &dst, NULL, inputs[0], &ro, outputs, &nout, &err) != WP_OK)
        cli_fail(&err);
    cli_progress_done();
    if (cli_write(&o, color, outp, outputs, nout, &err) != WP_OK)
        cli_fail(&err);
    for (int i = 0; i < 6; i++) {
        wp_image_destroy(inputs[i]);
        wp_image_destroy(outputs[i]);
    }
    wp_source_destroy(src);
    wp_color_destroy(color);
    return 0;
}
