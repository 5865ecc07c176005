/* latlong2cube — a world projection (latitude-longitude panorama, Hall's
 * equal-area map, Debevec's angular map, a mirror ball, or a cube in
 * another layout) to a cube map in any layout.
 *
 * Parse, read into linear light, identify, resample through the library's
 * one engine, write. Everything else is in the library and tools/cli.c.
 */
#include "cli.h"

#include <string.h>

static const int shared[] = {OPT_SIZE, OPT_FILTER, OPT_SUPERSAMPLE, OPT_PROJECTION,
                             OPT_LAYOUT, OPT_FACE_ORDER, OPT_FACE_ROTATION,
                             OPT_ROTATE, OPT_TYPE, OPT_COMPRESSION, OPT_FORMAT,
                             OPT_CS_IN, OPT_CS_OUT, OPT_THREADS, OPT_QUIET,
                             OPT_HELP, OPT_VERSION, 0};

static const cli_option own[] = {
    {OPT_PROJECTION, "projection", 'p', "NAME",
     "input projection: latlong, equalarea, angular, mirrorball or cube "
     "(default: from the file's metadata, else latlong)"},
    {0, NULL, 0, NULL, NULL},
};

static bool handle(void *ctx, int id, const char *v)
{
    (void)ctx;
    if (id == OPT_PROJECTION && !wp_proj_find(v))
        cli_usage_error("--projection: unknown projection '%s' (latlong, "
                        "equalarea, angular, mirrorball, cube)", v);
    return false;
}

static const cli_tool tool = {
    .name = "latlong2cube",
    .summary = "Convert a latitude-longitude panorama (or another world "
               "projection) to a cube map.",
    .usage = "[options] INPUT OUTPUT",
    .details = "INPUT and OUTPUT may be '-' for standard input and output (EXR by\n"
               "default). A name containing %s reads or writes six face files\n"
               "px nx py ny pz nz (the faces layout). The default layout is exr\n"
               "(OpenEXR's N x 6N strip with the envmap attribute).\n",
    .shared = shared,
    .own = own,
    .positional = 2,
    .handle = handle,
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
    if (!L && cli_is_template(outp))
        L = wp_layout_find("faces");
    if (!L)
        L = wp_layout_find("exr");

    if (cli_color(&o, &color, &err) != WP_OK ||
        cli_read(&o, color, in, inputs, &nin, &err) != WP_OK)
        cli_fail(&err);
    wp_envmap_kind kind;
    const wp_layout *in_layout = nin == 6 ? wp_layout_find("faces") : NULL;
    if (wp_envmap_identify(inputs[0], o.projection, in_layout, &wp_proj_latlong,
                           &kind, &err) != WP_OK ||
        cli_source(&o, inputs, nin, &kind, &src, &err) != WP_OK)
        cli_fail((wp_error_prefix(&err, strcmp(in, "-") ? in : "<stdin>"), &err));

    int w, h;
    wp_envmap_default_size(src, &wp_proj_cube, o.size_w, &w, &h);
    if (o.size_h && o.size_h != o.size_w)
        cli_usage_error("--size: cube faces are square (got %dx%d)", o.size_w, o.size_h);
    wp_proj dst;
    wp_resample_options ro;
    cli_resample_options(&o, &ro);
    if (wp_proj_init(&dst, &wp_proj_cube, w, h, &err) != WP_OK ||
        wp_envmap_render(src, &dst, L, inputs[0], &ro, outputs, &nout, &err) != WP_OK)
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
