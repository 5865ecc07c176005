/* latlong2cube — a world projection (latitude-longitude panorama, Hall's
 * equal-area map, Debevec's angular map, a mirror ball, or a cube in
 * another layout) to a cube map in any layout.
 *
 * Parse, choose the output layout, and hand the conversion to seq_convert
 * (one file, a numbered sequence or a stream of frames); everything else
 * is in the library, tools/cli.c and tools/seq.c.
 */
#include "cli.h"
#include "seq.h"

static const int shared[] = {OPT_SIZE, OPT_FILTER, OPT_SUPERSAMPLE, OPT_PROJECTION,
                             OPT_LAYOUT, OPT_FACE_ORDER, OPT_FACE_ROTATION,
                             OPT_ROTATE, OPT_TYPE, OPT_COMPRESSION, OPT_FORMAT,
                             OPT_CS_IN, OPT_CS_OUT, OPT_THREADS, OPT_QUIET,
                             OPT_HELP, OPT_VERSION, 0};

static const cli_option own[] = {
    {OPT_PROJECTION, "projection", 'p', "NAME",
     "input projection: latlong, equalarea, angular, mirrorball or cube "
     "(default: from the file's metadata, else latlong)"},
    SEQ_RANGE_OPTIONS,
    SEQ_MAP_OPTIONS,
    {0, NULL, 0, NULL, NULL},
};

static seq_opts seq;

static bool handle(void *ctx, int id, const char *v)
{
    (void)ctx;
    if (id == OPT_PROJECTION && !wp_proj_find(v))
        cli_usage_error("--projection: unknown projection '%s' (latlong, "
                        "equalarea, angular, mirrorball, cube)", v);
    return seq_handle(&seq, id, v);
}

static const cli_tool tool = {
    .name = "latlong2cube",
    .summary = "Convert a latitude-longitude panorama (or another world "
               "projection) to a cube map.",
    .usage = "[options] INPUT OUTPUT",
    .details = "INPUT and OUTPUT may be '-' for standard input and output (EXR by\n"
               "default). A name containing %s reads or writes six face files\n"
               "px nx py ny pz nz (the faces layout). The default layout is exr\n"
               "(OpenEXR's N x 6N strip with the envmap attribute). # or %04d in a\n"
               "name is a frame number (with --frames); '-' to '-' converts every\n"
               "image of a stream (PNG, EXR, PPM/PFM, as ffmpeg's image2pipe).\n",
    .shared = shared,
    .own = own,
    .positional = 2,
    .handle = handle,
};

int main(int argc, char **argv)
{
    cli_opts o;
    cli_parse(&tool, argc, argv, &o);
    wp_layout custom;
    const wp_layout *L = cli_layout(&o, &custom);
    if (!L)
        L = wp_layout_find(cli_is_template(o.pos[1]) ? "faces" : "exr");
    cli_conversion c = {.in_fallback = &wp_proj_latlong,
                        .in_projection = o.projection,
                        .out_cls = &wp_proj_cube,
                        .out_layout = L};
    return seq_convert(&o, &seq, &c);
}
