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

static const int shared[] = {OPT_SIZE, OPT_PROJECTION, OPT_LAYOUT, OPT_FACE_ORDER,
                             OPT_FACE_ROTATION, OPT_ROTATE, OPT_TYPE,
                             OPT_COMPRESSION, OPT_FORMAT, OPT_CS_IN, OPT_CS_OUT,
                             OPT_THREADS, OPT_QUIET, OPT_HELP, OPT_VERSION, 0};

enum { OPT_INPUT_PROJECTION = OPT_TOOL_BASE, OPT_METHOD, OPT_ORDER, OPT_COEFFS,
       OPT_EXACT_SIZE, OPT_FRAMES, OPT_EVERY };

static const cli_option own[] = {
    {OPT_SIZE, "size", 's', "N|WxH",
     "output size: latlong height (width twice it), cube face edge, or "
     "WIDTHxHEIGHT (default 32: a 64x32 latlong, 16-pixel cube faces)"},
    {OPT_PROJECTION, "projection", 'p', "NAME",
     "output projection: latlong (default), equalarea, cube, angular or "
     "mirrorball"},
    {OPT_LAYOUT, "layout", 'l', "NAME",
     "output cube layout: exr (default), 6x1, 1x6, 3x2, vcross, hcross, faces"},
    {OPT_INPUT_PROJECTION, "input-projection", 0, "NAME",
     "input projection: latlong, equalarea, cube, angular or mirrorball "
     "(default: from the file's metadata, else latlong)"},
    {OPT_METHOD, "method", 'm', "NAME",
     "sh (spherical harmonics, the default) or exact (the cosine "
     "convolution itself, for reference)"},
    {OPT_ORDER, "order", 0, "N", "SH order, 0 to 8 (default 2: nine coefficients)"},
    {OPT_COEFFS, "coeffs", 0, "FILE",
     "also write the SH radiance coefficients as JSON ('-' for standard output)"},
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

typedef struct ctx {
    const char *in_projection, *out_projection, *coeffs;
    bool exact, sequence;
    int order, exact_size;
    int first, last, every;
} ctx;

static ctx context = {.order = 2, .exact_size = 64, .every = 1};

static bool handle(void *user, int id, const char *v)
{
    ctx *c = user;
    switch (id) {
    case OPT_PROJECTION:
    case OPT_INPUT_PROJECTION:
        if (!wp_proj_find(v))
            cli_usage_error("--%sprojection: unknown projection '%s' (latlong, "
                            "equalarea, cube, angular, mirrorball)",
                            id == OPT_PROJECTION ? "" : "input-", v);
        *(id == OPT_PROJECTION ? &c->out_projection : &c->in_projection) = v;
        return true;
    case OPT_METHOD:
        if (strcmp(v, "sh") && strcmp(v, "exact"))
            cli_usage_error("--method: '%s' is not sh or exact", v);
        c->exact = !strcmp(v, "exact");
        return true;
    case OPT_ORDER: c->order = cli_parse_int("order", v, 0, WP_SH_MAX_ORDER); return true;
    case OPT_COEFFS: c->coeffs = v; return true;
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
};

static bool is_json(const char *path)
{
    size_t n = strlen(path);
    return n > 5 && !strcmp(path + n - 5, ".json");
}

/* Writes text to path (or standard output) through a temporary name. */
static wp_status write_text(const char *path, const char *text, wp_error *err)
{
    size_t n = strlen(text);
    if (!strcmp(path, "-")) {
        if (fwrite(text, 1, n, stdout) != n || fflush(stdout) != 0)
            return wp_error_set(err, WP_ERR_IO, "<stdout>: %s", strerror(errno));
        return WP_OK;
    }
    char tmp[4096];
    if (snprintf(tmp, sizeof tmp, "%s.tmpXXXXXX", path) >= (int)sizeof tmp)
        return wp_error_set(err, WP_ERR_USAGE, "%s: name too long", path);
    int fd = mkstemp(tmp);
    if (fd < 0)
        return wp_error_set(err, WP_ERR_CANTCREATE, "%s: %s", path, strerror(errno));
    FILE *f = fdopen(fd, "w");
    bool ok = f && fwrite(text, 1, n, f) == n;
    ok = f && fclose(f) == 0 && ok;
    if (!ok || rename(tmp, path) != 0) {
        int e = errno;
        unlink(tmp);
        return wp_error_set(err, WP_ERR_IO, "%s: %s", path, strerror(e));
    }
    return WP_OK;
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
    wp_source *src = cli_load(&lo, in, context.in_projection, NULL, &wp_proj_latlong, &color,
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
    if (coeffs || is_json(outp)) {
        const char *names[WP_MAX_CHANNELS];
        for (int c = 0; c < f->like->channels; c++)
            names[c] = f->like->chname[c];
        char *json = NULL;
        if (wp_sh_to_json(sh, names, &json, &err) != WP_OK ||
            write_text(is_json(outp) ? outp : coeffs, json, &err) != WP_OK)
            cli_fail(&err);
        free(json);
    }
    if (is_json(outp))
        return;
    wp_layout custom;
    const wp_layout *L = cli_layout(o, &custom);
    if (!L)
        L = wp_layout_find(cli_is_template(outp) ? "faces" : "exr");
    const wp_proj_class *cls =
        context.out_projection ? wp_proj_find(context.out_projection) : &wp_proj_latlong;
    int w, h;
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
    if (cli_write(o, f->color, outp, outputs, nout, &err) != WP_OK)
        cli_fail(&err);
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
