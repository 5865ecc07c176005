/* diffusemap — the diffuse illumination map of a world projection: for
 * every normal n, D(n) = E(n)/π, the irradiance over π, which is the
 * outgoing radiance of a white Lambertian surface (Greene's diffuse map).
 * By spherical harmonics (Ramamoorthi & Hanrahan's irradiance formula, the
 * default) or by the exact cosine convolution over a reduced copy of the
 * input; written in any projection, and the SH coefficients as JSON.
 *
 * Parse, read, identify, project (or reduce), render a function source
 * through the engine, write. The mathematics is in libproj/lighting/sh.c and
 * convolve.c.
 */
#include "cli.h"
#include "seq.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

static const int shared[] = {OPT_SIZE, OPT_FROM, OPT_IN_LAYOUT, OPT_IN_FACE_ORDER, OPT_IN_FACE_ROTATION, OPT_TO,
                             OPT_OUT_LAYOUT, OPT_OUT_FACE_ORDER, OPT_OUT_FACE_ROTATION, OPT_VERBOSE, OPT_ROTATE, OPT_TYPE,
                             OPT_COMPRESSION, OPT_FORMAT, OPT_CS_IN, OPT_CS_OUT,
                             OPT_THREADS, OPT_QUIET, OPT_HELP, OPT_VERSION,
                             CLI_IN_GEOMETRY, CLI_OUT_GEOMETRY, 0};

enum { OPT_METHOD = OPT_TOOL_BASE, OPT_ORDER, OPT_COEFFS, OPT_COEFFS_FORMAT,
       OPT_EXACT_SIZE, OPT_FRAMES, OPT_EVERY };

static const cli_option own[] = {
    {OPT_SIZE, "size", 's', "N|WxH",
     "output size: latlong height (width twice it), cube face edge, or "
     "WIDTHxHEIGHT (default 32: a 64x32 latlong, 16-pixel cube faces)"},
    {OPT_TO, "to", 0, "NAME",
     "output projection: latlong (default), equalarea, cube, angular or "
     "mirrorball"},
    {OPT_METHOD, "method", 'm', "NAME",
     "sh (spherical harmonics, the default) or exact (the cosine "
     "convolution itself, for reference)"},
    {OPT_ORDER, "order", 0, "N", "SH order, 0 to 8 (default 2: nine coefficients)"},
    {OPT_COEFFS, "coeffs", 0, "FILE",
     "also write the SH coefficients ('-' for standard output), in the form "
     "--coeffs-format names, else by FILE's extension: .json ours, .txt "
     "Filament's sh.txt, .h or .c a C array, .glsl a GLSL array"},
    {OPT_COEFFS_FORMAT, "coeffs-format", 0, "NAME",
     "json (radiance, any order), filament (cmgen's sh.txt: pre-scaled E/pi), "
     "three (a three.js LightProbe), c or glsl (pre-scaled arrays)"},
    {OPT_EXACT_SIZE, "exact-size", 0, "N",
     "exact method: convolve a cube of N-pixel faces made from the input "
     "(default 64; 0: every input texel)"},
    {OPT_FRAMES, "frames", 0, "A-B",
     "a sequence: frames A to B, INPUT, OUTPUT (and --coeffs) naming each "
     "frame by a run of # (the number padded to that many digits) or a "
     "printf %d or %0Nd"},
    {OPT_EVERY, "every", 0, "N",
     "with --frames: compute every Nth frame (and the last) and interpolate "
     "the SH coefficients linearly between them (default 1)"},
    {0, NULL, 0, NULL, NULL},
};

/* The spellings this tool had before every tool spelled them alike. */
static const cli_alias aliases[] = {
    {"projection", 'p', OPT_TO},
    {"layout", 'l', OPT_OUT_LAYOUT},
    {"input-projection", 0, OPT_FROM},
    {"face-order", 0, OPT_OUT_FACE_ORDER},
    {"face-rotation", 0, OPT_OUT_FACE_ROTATION},
    {NULL, 0, 0},
};

typedef struct ctx {
    const char *out_projection, *coeffs, *coeffs_format;
    bool exact, sequence;
    int order, exact_size;
    int first, last, every;
} ctx;

static ctx context = {.order = 2, .exact_size = 64, .every = 1};

static bool handle(void *user, int id, const char *v)
{
    ctx *c = user;
    switch (id) {
    case OPT_TO:
        if (!wp_proj_find(v))
            cli_usage_error("--to: unknown projection '%s' (latlong, equalarea, cube, "
                            "angular, mirrorball)", v);
        c->out_projection = v;
        return true;
    case OPT_METHOD:
        if (strcmp(v, "sh") && strcmp(v, "exact"))
            cli_usage_error("--method: '%s' is not sh or exact", v);
        c->exact = !strcmp(v, "exact");
        return true;
    case OPT_ORDER: c->order = cli_parse_int("order", v, 0, WP_SH_MAX_ORDER); return true;
    case OPT_COEFFS: c->coeffs = v; return true;
    case OPT_COEFFS_FORMAT:
        if (strcmp(v, "json") && wp_sh_format_parse(v) < 0)
            cli_usage_error("--coeffs-format: '%s' is not json, filament, three, c or glsl", v);
        c->coeffs_format = v;
        return true;
    case OPT_EXACT_SIZE: c->exact_size = cli_parse_int("exact-size", v, 0, 4096); return true;
    case OPT_FRAMES: {
        seq_opts so = {0};
        seq_handle(&so, OPT_SEQ_FRAMES, v);
        c->first = so.first, c->last = so.last, c->sequence = true;
        return true;
    }
    case OPT_EVERY: c->every = cli_parse_int("every", v, 1, 1000000); return true;
    }
    return false;
}

static const cli_tool tool = {
    .name = "diffusemap",
    .summary = "Make the diffuse illumination map of a world projection (and its "
               "spherical-harmonic coefficients).",
    .usage = "[options] INPUT OUTPUT",
    .details = "Each output pixel holds D(n) = E(n)/pi for the normal n of its centre:\n"
               "the irradiance over pi, i.e. the radiance a white Lambertian surface\n"
               "facing n reflects. A constant environment of radiance L gives L.\n"
               "An OUTPUT ending in .json writes only the coefficients. INPUT and\n"
               "OUTPUT may be '-' (EXR on standard output). With --frames, each frame\n"
               "is read and written by its own name; --every N reads only every Nth.\n",
    .shared = shared,
    .own = own,
    .positional = 2,
    .handle = handle,
    .ctx = &context,
    .aliases = aliases,
};

static bool is_json(const char *path)
{
    size_t n = strlen(path);
    return n > 5 && !strcmp(path + n - 5, ".json");
}

/* The coefficient form for path: --coeffs-format, else its extension;
 * -1 for our JSON. */
static int coeffs_format(const char *path)
{
    if (context.coeffs_format)
        return strcmp(context.coeffs_format, "json") ? wp_sh_format_parse(context.coeffs_format)
                                                     : -1;
    const char *dot = strrchr(path, '.');
    if (!dot || strchr(dot, '/'))
        return -1;
    if (!strcmp(dot, ".txt"))
        return WP_SH_FILAMENT;
    if (!strcmp(dot, ".h") || !strcmp(dot, ".c"))
        return WP_SH_C;
    if (!strcmp(dot, ".glsl") || !strcmp(dot, ".frag") || !strcmp(dot, ".vert"))
        return WP_SH_GLSL;
    return -1;
}

/* A frame's name from a pattern (seq.c's # and %0Nd); false when it has
 * no frame number or the name does not fit. */
static bool frame_name(char *buf, size_t size, const char *pattern, int frame)
{
    return seq_has_number(pattern) && seq_name(buf, size, pattern, frame);
}

typedef struct frame_in {
    bool exact;        /* the map by the exact convolution */
    bool need_sh;      /* coefficients wanted (the SH map, --coeffs, JSON) */
    wp_color *color;   /* from the first frame read */
    wp_image *like;    /* the first frame's image: channel names, type */
    wp_texels *texels; /* the exact method's (reduced) input, else NULL */
} frame_in;

/* Reads one input and computes what the output needs: the SH
 * coefficients, and for the exact method its texels. */
static void compute(const cli_opts *o, const char *in, frame_in *f, wp_sh *sh)
{
    const char *inname = strcmp(in, "-") ? in : "<stdin>";
    wp_error err = {0};
    wp_color *color = NULL;
    wp_image *inputs[6] = {0};
    wp_texels *texels = NULL;
    /* No mip pyramid here: the SH sum reads every texel once, and the
     * exact method's reduction builds the pyramid it needs. */
    cli_opts lo = *o;
    lo.filter = WP_FILTER_BILINEAR;
    wp_source *src = cli_load(&lo, in, NULL, NULL, NULL, &color,
                              inputs);
    if (f->like && inputs[0]->channels != f->like->channels) {
        wp_error_set(&err, WP_ERR_DATA, "%s: %d channels, the first frame has %d", inname,
                     inputs[0]->channels, f->like->channels);
        cli_fail(&err);
    }
    wp_status s = WP_OK;
    if (f->exact)
        s = context.exact_size > 0 ? wp_texels_create_reduced(&texels, src, context.exact_size,
                                                              o->threads, &err)
                                   : wp_texels_create(&texels, src, &err);
    if (s == WP_OK && f->need_sh)
        s = wp_sh_project_source(src, context.order, sh, &err);
    if (s != WP_OK)
        cli_fail((wp_error_prefix(&err, inname), &err));
    wp_source_destroy(src);
    if (!f->like) {
        f->like = inputs[0];
        f->color = color;
        inputs[0] = NULL;
        color = NULL;
    }
    for (int i = 0; i < 6; i++)
        wp_image_destroy(inputs[i]);
    wp_color_destroy(color);
    wp_texels_destroy(f->texels);
    f->texels = texels;
}

/* Writes one frame's outputs: the coefficients (JSON) and the map. */
static void emit(const cli_opts *o, const frame_in *f, const wp_sh *sh, const char *outp,
                 const char *coeffs)
{
    wp_error err = {0};
    wp_image *outputs[6] = {0};
    int nout = 0;
    wp_source *diffuse = NULL;
    /* The coefficients and the map replace the old ones together. */
    wp_output_set *set = NULL;
    if (wp_output_set_create(&set, &err) != WP_OK)
        cli_fail(&err);
    if (coeffs || is_json(outp)) {
        const char *names[WP_MAX_CHANNELS];
        for (int c = 0; c < f->like->channels; c++)
            names[c] = f->like->chname[c];
        char *json = NULL;
        wp_write_options wo;
        cli_write_options(o, &wo);
        wo.set = set;
        const char *path = is_json(outp) ? outp : coeffs;
        int form = coeffs_format(path);
        if ((form < 0 ? wp_sh_to_json(sh, names, &json, &err)
                      : wp_sh_to_engine(sh, (wp_sh_format)form, &json, &err)) != WP_OK ||
            wp_output_write_bytes(json, strlen(json), path, &wo, &err) != WP_OK)
            cli_fail(&err);
        free(json);
    }
    if (is_json(outp)) {
        if (wp_output_set_commit(set, &err) != WP_OK)
            cli_fail(&err);
        wp_output_set_destroy(set);
        return;
    }
    wp_layout custom;
    const wp_layout *L = cli_out_layout(o, &custom);
    const char *fixed = wp_io_cube_layout(outp, o->format); /* KTX, DDS: 1x6 */
    if (!L)
        L = wp_layout_find(cli_is_template(outp) ? "faces" : fixed ? fixed : "exr");
    L = cli_out_padded(o, L, &custom);
    const wp_proj_class *cls =
        context.out_projection ? wp_proj_find(context.out_projection) : &wp_proj_latlong;
    int w, h;
    cli_check_out_pad(o, cls);
    int dflt = cls == &wp_proj_cube ? 16 : 32;
    wp_envmap_default_size(NULL, cls, o->size_w ? o->size_w : dflt, &w, &h);
    if (o->size_h) {
        w = o->size_w;
        h = o->size_h;
    }
    if (cls == &wp_proj_cube && w != h)
        cli_usage_error("--size: cube faces are square (got %dx%d)", w, h);
    wp_proj dst;
    wp_resample_options ro;
    cli_resample_options(o, &ro);
    ro.filter = WP_FILTER_BILINEAR; /* the value at each pixel's centre */
    wp_status s = f->exact ? wp_convolve_diffuse_source(&diffuse, f->texels, &err)
                           : wp_sh_diffuse_source(&diffuse, sh, &err);
    if (s != WP_OK || wp_proj_init(&dst, cls, w, h, &err) != WP_OK ||
        wp_envmap_render(diffuse, &dst, L, f->like, &ro, outputs, &nout, &err) != WP_OK)
        cli_fail(&err);
    cli_progress_done();
    char what[128];
    if (f->exact)
        snprintf(what, sizeof what, "E/pi, exact cosine convolution (%d-pixel cube)",
                 context.exact_size);
    else
        snprintf(what, sizeof what, "E/pi, spherical harmonics of order %d", context.order);
    for (int i = 0; i < nout; i++)
        if (wp_meta_set(&outputs[i]->meta, "worldproj:diffuse", what, &err) != WP_OK)
            cli_fail(&err);
    if (cli_write_set(o, f->color, outp, outputs, nout, set, &err) != WP_OK ||
        wp_output_set_commit(set, &err) != WP_OK)
        cli_fail(&err);
    wp_output_set_destroy(set);
    for (int i = 0; i < 6; i++)
        wp_image_destroy(outputs[i]);
    wp_source_destroy(diffuse);
}

/* A frame sequence: the SH of every Nth frame (and of the last),
 * coefficients interpolated linearly for the frames between. */
static void sequence(const cli_opts *o, const char *in, const char *outp, frame_in *f)
{
    static wp_sh a, b, mid;
    char name[3][4096];
    int fa = context.first;
    frame_name(name[0], sizeof name[0], in, fa);
    compute(o, name[0], f, &a);
    for (;;) {
        int fb = fa + context.every < context.last ? fa + context.every : context.last;
        if (fb > fa) {
            frame_name(name[0], sizeof name[0], in, fb);
            compute(o, name[0], f, &b);
        }
        for (int k = fa; k < fb || (k == fb && fb == context.last); k++) {
            double t = fb > fa ? (double)(k - fa) / (fb - fa) : 0;
            const wp_sh *sh = &a;
            if (k == fb) {
                sh = fb > fa ? &b : &a;
            } else if (k > fa) {
                mid = a;
                for (int i = 0; i < wp_sh_count(a.order); i++)
                    for (int c = 0; c < a.channels; c++)
                        mid.c[i][c] = (1 - t) * a.c[i][c] + t * b.c[i][c];
                sh = &mid;
            }
            frame_name(name[1], sizeof name[1], outp, k);
            if (context.coeffs)
                frame_name(name[2], sizeof name[2], context.coeffs, k);
            emit(o, f, sh, name[1], context.coeffs ? name[2] : NULL);
        }
        if (fb == context.last)
            break;
        a = b;
        fa = fb;
    }
}

int main(int argc, char **argv)
{
    cli_opts o;
    cli_parse(&tool, argc, argv, &o);
    const char *in = o.pos[0], *outp = o.pos[1];
    if (context.coeffs && !strcmp(context.coeffs, "-") && !strcmp(outp, "-"))
        cli_usage_error("--coeffs and OUTPUT cannot both be standard output");
    cli_check_outputs_as(&o, outp, !is_json(outp));
    if (context.coeffs)
        cli_check_outputs_as(&o, context.coeffs, false);
    frame_in f = {.exact = context.exact && !is_json(outp)};
    f.need_sh = !f.exact || context.coeffs || is_json(outp);
    if (context.every > 1 && !context.sequence)
        cli_usage_error("--every needs --frames");
    if (context.sequence) {
        /* The last frame has the longest names: if they fit, all do. */
        char tmp[4096];
        int l = context.last;
        if (!seq_has_number(in) || !seq_has_number(outp) ||
            (context.coeffs && !seq_has_number(context.coeffs)))
            cli_usage_error("--frames: INPUT, OUTPUT%s need a frame number pattern "
                            "(# or %%04d)", context.coeffs ? " and --coeffs" : "");
        if (!frame_name(tmp, sizeof tmp, in, l) || !frame_name(tmp, sizeof tmp, outp, l) ||
            (context.coeffs && !frame_name(tmp, sizeof tmp, context.coeffs, l)))
            cli_usage_error("--frames: a frame's name is too long");
        if (f.exact && context.every > 1)
            cli_usage_error("--every interpolates SH coefficients: not with --method exact");
        sequence(&o, in, outp, &f);
    } else {
        static wp_sh sh;
        compute(&o, in, &f, &sh);
        emit(&o, &f, &sh, outp, context.coeffs);
    }
    wp_image_destroy(f.like);
    wp_texels_destroy(f.texels);
    wp_color_destroy(f.color);
    return 0;
}
