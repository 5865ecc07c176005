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

static const int shared[] = {OPT_SIZE, OPT_FILTER, OPT_SUPERSAMPLE, OPT_FROM, OPT_IN_LAYOUT, OPT_IN_FACE_ORDER, OPT_IN_FACE_ROTATION,
                             OPT_OUT_LAYOUT, OPT_OUT_FACE_ORDER, OPT_OUT_FACE_ROTATION, OPT_VERBOSE,
                             OPT_ROTATE, OPT_TYPE, OPT_COMPRESSION, OPT_FORMAT,
                             OPT_CS_IN, OPT_CS_OUT, OPT_THREADS, OPT_QUIET,
                             OPT_HELP, OPT_VERSION,
                             CLI_IN_GEOMETRY, CLI_OUT_GEOMETRY, 0};

/* The spellings this tool had before every tool spelled them alike. */
static const cli_alias aliases[] = {
    {"projection", 'p', OPT_FROM},
    {"layout", 'l', OPT_OUT_LAYOUT},
    {"face-order", 0, OPT_OUT_FACE_ORDER},
    {"face-rotation", 0, OPT_OUT_FACE_ROTATION},
    {NULL, 0, 0},
};

static const cli_option own[] = {
    SEQ_RANGE_OPTIONS,
    SEQ_MAP_OPTIONS,
    {0, NULL, 0, NULL, NULL},
};

static seq_opts seq;

static bool handle(void *ctx, int id, const char *v)
{
    (void)ctx;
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
    .aliases = aliases,
};

int main(int argc, char **argv)
{
    cli_opts o;
    cli_parse(&tool, argc, argv, &o);
    wp_layout custom;
    const wp_layout *L = cli_out_layout(&o, &custom);
    const char *fixed = wp_io_cube_layout(o.pos[1], o.format); /* KTX, DDS: 1x6 */
    if (!L)
        L = wp_layout_find(cli_is_template(o.pos[1]) ? "faces" : fixed ? fixed : "exr");
    L = cli_out_padded(&o, L, &custom);
    cli_conversion c = {.in_projection = o.from,
                        .out_cls = &wp_proj_cube,
                        .out_layout = L};
    return seq_convert(&o, &seq, &c);
}
