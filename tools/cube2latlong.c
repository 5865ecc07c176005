/* cube2latlong — a cube map in any layout (or any other world projection)
 * to a latitude-longitude panorama or Hall's equal-area map.
 *
 * Parse and hand the conversion to seq_convert (one file, a numbered
 * sequence or a stream): the input's layout comes from its metadata or
 * proportions unless --in-layout names it.
 */
#include "cli.h"
#include "seq.h"

static const int shared[] = {OPT_SIZE, OPT_FILTER, OPT_SUPERSAMPLE, OPT_FROM, OPT_IN_LAYOUT, OPT_IN_FACE_ORDER, OPT_IN_FACE_ROTATION,
                             OPT_TO, OPT_VERBOSE,
                             OPT_ROTATE, OPT_TYPE, OPT_COMPRESSION, OPT_FORMAT,
                             OPT_CS_IN, OPT_CS_OUT, OPT_THREADS, OPT_QUIET,
                             OPT_HELP, OPT_VERSION,
                             CLI_IN_GEOMETRY, OPT_OUT_FLIP, OPT_OUT_TRANSPOSE, 0};

static const cli_option own[] = {
    {OPT_TO, "to", 0, "NAME", "output projection: latlong or equalarea (default latlong)"},
    SEQ_RANGE_OPTIONS,
    SEQ_MAP_OPTIONS,
    {0, NULL, 0, NULL, NULL},
};

/* The spellings this tool had before every tool spelled them alike. */
static const cli_alias aliases[] = {
    {"projection", 'p', OPT_TO},
    {"layout", 'l', OPT_IN_LAYOUT},
    {"input-projection", 0, OPT_FROM},
    {"face-order", 0, OPT_IN_FACE_ORDER},
    {"face-rotation", 0, OPT_IN_FACE_ROTATION},
    {NULL, 0, 0},
};

typedef struct ctx {
    const char *out_projection;
    seq_opts seq;
} ctx;

static bool handle(void *user, int id, const char *v)
{
    ctx *c = user;
    const wp_proj_class *cls = wp_proj_find(v);
    if (id == OPT_TO) {
        if (cls != &wp_proj_latlong && cls != &wp_proj_equalarea)
            cli_usage_error("--to: '%s' is not latlong or equalarea", v);
        c->out_projection = v;
        return true;
    }
    return seq_handle(&c->seq, id, v);
}

static ctx context;

static const cli_tool tool = {
    .name = "cube2latlong",
    .summary = "Convert a cube map (any layout) to a latitude-longitude panorama.",
    .usage = "[options] INPUT OUTPUT",
    .details = "INPUT and OUTPUT may be '-' for standard input and output (EXR by\n"
               "default). An INPUT name containing %s reads six face files\n"
               "px nx py ny pz nz (the faces layout). --size N makes a 2N x N map.\n"
               "# or %04d in a name is a frame number (with --frames); '-' to '-'\n"
               "converts every image of a stream (PNG, EXR, PPM/PFM, as ffmpeg's\n"
               "image2pipe).\n",
    .shared = shared,
    .own = own,
    .positional = 2,
    .handle = handle,
    .ctx = &context,
    .aliases = aliases,
};

int main(int argc, char **argv)
{
    cli_opts o;
    cli_parse(&tool, argc, argv, &o);
    wp_layout custom;
    cli_conversion c = {.in_projection = o.from,
                        .in_layout = cli_in_layout(&o, &custom),
                        .out_cls = context.out_projection ? wp_proj_find(context.out_projection)
                                                          : &wp_proj_latlong};
    return seq_convert(&o, &context.seq, &c);
}
