/* cli.c — the shared command line (see cli.h).
 *
 * The shared options live in one table with their help text; --help is
 * printed from it and the man pages list the same options (a test checks
 * that they agree). Parsing accepts "--name value", "--name=value", "-x
 * value" and "-xVALUE"; "--" ends the options and "-" is an argument.
 */
#include "cli.h"

#include <errno.h>
#include <math.h>
#include <signal.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <unistd.h>

const char *cli_progname = "worldproj";

static const cli_option shared_options[] = {
    {OPT_SIZE, "size", 's', "N|WxH",
     "output size: cube face edge, latlong height (width twice it), or "
     "WIDTHxHEIGHT; default keeps the input's angular resolution"},
    {OPT_FILTER, "filter", 'f', "NAME",
     "ewa (elliptical weighted average over the pixel's footprint, in a mip "
     "pyramid; the default), nearest, bilinear, bicubic, supersample, or "
     "the interpolating kernels lanczos, lanczos3, spline16, spline36, "
     "spline64"},
    {OPT_SUPERSAMPLE, "supersample", 0, "N",
     "samples per pixel side for the supersample filter (default 4)"},
    {OPT_LAYOUT, "layout", 'l', "NAME",
     "cube layout: exr, 6x1, 1x6, 3x2, vcross, hcross, faces (default: from "
     "the file's metadata or proportions; for outputs exr)"},
    {OPT_FACE_ORDER, "face-order", 0, "ORDER",
     "six letters of rludfb naming the face in each cell of a custom strip "
     "or grid, row by row, as FFmpeg's in_forder (default rludfb)"},
    {OPT_FACE_ROTATION, "face-rotation", 0, "R,R,R,R,R,R",
     "quarter turns of each cell of a custom layout, as FFmpeg's in_frot "
     "(default 0,0,0,0,0,0)"},
    {OPT_PROJECTION, "projection", 'p', "NAME", NULL /* tool-specific */},
    {OPT_ROTATE, "rotate", 'r', "YAW,PITCH,ROLL",
     "rotate the view, in degrees: yaw turns right, pitch looks up, roll "
     "tilts the view's up direction to the right"},
    {OPT_TYPE, "type", 't', "TYPE",
     "output pixel type: half, float, uint8 or uint16 (default: the "
     "input's, as near as the format allows)"},
    {OPT_COMPRESSION, "compression", 0, "NAME",
     "EXR compression: none, zip, zips, piz, rle, pxr24, b44, dwaa "
     "(default zip, at zlib's fastest level; none on standard output)"},
    {OPT_FORMAT, "format", 0, "EXT",
     "output file format, e.g. exr, png, hdr, tif (default: from the "
     "output name; exr on standard output)"},
    {OPT_CS_IN, "colorspace-in", 0, "NAME",
     "colour space of the input (default: as the file says; sRGB for 8- "
     "and 16-bit images, linear for float)"},
    {OPT_CS_OUT, "colorspace-out", 0, "NAME",
     "colour space of integer outputs (default: the input's if it was "
     "encoded, else sRGB); float outputs stay linear unless given"},
    {OPT_THREADS, "threads", 'j', "N", "threads to use (default: one per core)"},
    {OPT_QUIET, "quiet", 'q', NULL, "no progress bar"},
    {OPT_MAX_PIXELS, "max-pixels", 0, "N",
     "refuse inputs and outputs of more than N pixels (width × height; "
     "default 2147483648), before anything is allocated"},
    {OPT_STRICT, "strict", 0, NULL,
     "refuse inputs with NaN or infinite samples (by default they become 0 "
     "and a warning counts them)"},
    {OPT_HELP, "help", 'h', NULL, "show this help and exit"},
    {OPT_VERSION, "version", 'V', NULL, "show the version and exit"},
    {0, NULL, 0, NULL, NULL},
};

_Noreturn void cli_usage_error(const char *fmt, ...)
{
    va_list ap;
    fprintf(stderr, "%s: ", cli_progname);
    va_start(ap, fmt);
    vfprintf(stderr, fmt, ap);
    va_end(ap);
    fprintf(stderr, "\nTry '%s --help' for more information.\n", cli_progname);
    exit(64);
}

_Noreturn void cli_fail(const wp_error *err)
{
    cli_progress_done();
    /* The reader of standard output has gone: that is its choice, not
     * something to report (as a tool killed by SIGPIPE would not). */
    if (err->status == WP_ERR_IO && err->sys_errno == EPIPE)
        exit(wp_status_exit_code(WP_ERR_IO));
    fprintf(stderr, "%s: %s\n", cli_progname, err->msg[0] ? err->msg : "failed");
    exit(wp_status_exit_code(err->status ? err->status : WP_ERR_INTERNAL));
}

static const cli_option *shared_by_id(int id)
{
    for (int i = 0; shared_options[i].id; i++)
        if (shared_options[i].id == id)
            return &shared_options[i];
    return NULL;
}

/* The tool's options in help order: shared ones first, its own (which may
 * override a shared option's help, e.g. --projection) after. */
static int collect(const cli_tool *t, const cli_option **list, int max)
{
    int n = 0;
    for (int i = 0; t->shared[i] && n < max; i++) {
        if (t->shared[i] == OPT_HELP || t->shared[i] == OPT_VERSION ||
            t->shared[i] == OPT_MAX_PIXELS || t->shared[i] == OPT_STRICT)
            continue;
        const cli_option *o = shared_by_id(t->shared[i]);
        if (t->own)
            for (int j = 0; t->own[j].id; j++)
                if (t->own[j].id == t->shared[i])
                    o = &t->own[j];
        list[n++] = o;
    }
    if (t->own)
        for (int j = 0; t->own[j].id && n < max; j++)
            if (t->own[j].id >= OPT_TOOL_BASE)
                list[n++] = &t->own[j];
    if (n + 4 <= max) {
        list[n++] = shared_by_id(OPT_MAX_PIXELS);
        list[n++] = shared_by_id(OPT_STRICT);
        list[n++] = shared_by_id(OPT_HELP);
        list[n++] = shared_by_id(OPT_VERSION);
    }
    return n;
}

static void print_wrapped(const char *text, int indent, int width)
{
    int col = indent;
    const char *p = text;
    while (*p) {
        const char *sp = strchr(p, ' ');
        int len = sp ? (int)(sp - p) : (int)strlen(p);
        if (col + len > width && col > indent) {
            printf("\n%*s", indent, "");
            col = indent;
        }
        printf("%.*s", len, p);
        col += len;
        p += len;
        if (*p == ' ') {
            p++;
            if (*p) {
                putchar(' ');
                col++;
            }
        }
    }
    putchar('\n');
}

static void help(const cli_tool *t)
{
    const cli_option *list[64];
    int n = collect(t, list, 64);
    printf("Usage: %s %s\n%s\n\nOptions:\n", t->name, t->usage, t->summary);
    for (int i = 0; i < n; i++) {
        const cli_option *o = list[i];
        char head[96];
        int k = 0;
        if (o->short_name)
            k = snprintf(head, sizeof head, "  -%c, --%s", o->short_name, o->name);
        else
            k = snprintf(head, sizeof head, "      --%s", o->name);
        if (o->arg)
            snprintf(head + k, sizeof head - (size_t)k, " %s", o->arg);
        printf("%s", head);
        if ((int)strlen(head) >= 28)
            printf("\n%*s", 28, "");
        else
            printf("%*s", 28 - (int)strlen(head), "");
        print_wrapped(o->help ? o->help : "", 28, 79);
    }
    if (t->details)
        printf("\n%s", t->details);
    printf("\nExit status: 0 success, 64 usage error, 65 bad input data, 66 input\n"
           "missing or unreadable, 70 internal error, 73 output cannot be created,\n"
           "74 I/O error, 78 colour configuration error.\n");
}

int cli_parse_int(const char *name, const char *v, int lo, int hi)
{
    char *end;
    errno = 0;
    long x = strtol(v, &end, 10);
    if (errno || end == v || *end || x < lo || x > hi)
        cli_usage_error("--%s: '%s' is not a whole number from %d to %d", name,
                        v, lo, hi);
    return (int)x;
}

static void parse_size(const char *v, cli_opts *o)
{
    char *end;
    long w = strtol(v, &end, 10);
    long h = 0;
    if (*end == 'x' || *end == 'X') {
        char *e2;
        h = strtol(end + 1, &e2, 10);
        end = e2;
        if (h < 1 || h > 1 << 20)
            end = (char *)"bad";
    }
    if (end == v || *end || w < 1 || w > 1 << 20)
        cli_usage_error("--size: '%s' is not N or WIDTHxHEIGHT (1 to %d)", v,
                        1 << 20);
    o->size_w = (int)w;
    o->size_h = (int)h;
}

static void parse_rotate(const char *v, cli_opts *o)
{
    double a[3];
    char tail;
    if (sscanf(v, "%lf,%lf,%lf%c", &a[0], &a[1], &a[2], &tail) != 3)
        cli_usage_error("--rotate: '%s' is not YAW,PITCH,ROLL in degrees", v);
    for (int i = 0; i < 3; i++)
        if (!(a[i] >= -3600 && a[i] <= 3600))
            cli_usage_error("--rotate: '%s' has an angle out of range", v);
    wp_rotation_from_ypr(o->rotation, a[0], a[1], a[2]);
    o->rotated = true;
}

static void apply(const cli_tool *t, cli_opts *o, const cli_option *opt,
                  const char *v)
{
    switch (opt->id) {
    case OPT_SIZE: parse_size(v, o); return;
    case OPT_FILTER:
        if ((o->filter = wp_filter_parse(v)) < 0)
            cli_usage_error("--filter: unknown filter '%s' (ewa, nearest, "
                            "bilinear, bicubic, supersample, lanczos, "
                            "lanczos3, spline16, spline36, spline64)", v);
        return;
    case OPT_SUPERSAMPLE: o->supersample = cli_parse_int("supersample", v, 1, 64); return;
    case OPT_LAYOUT:
        if (!wp_layout_find(v))
            cli_usage_error("--layout: unknown layout '%s' (exr, 6x1, 1x6, 3x2, "
                            "vcross, hcross, faces)", v);
        o->layout = v;
        return;
    case OPT_FACE_ORDER: o->face_order = v; return;
    case OPT_FACE_ROTATION: o->face_rotation = v; return;
    case OPT_ROTATE: parse_rotate(v, o); return;
    case OPT_TYPE:
        if ((o->type = wp_pixeltype_parse(v)) == WP_TYPE_UNKNOWN)
            cli_usage_error("--type: unknown type '%s' (half, float, uint8, uint16)", v);
        return;
    case OPT_COMPRESSION: o->compression = v; return;
    case OPT_FORMAT: o->format = v; return;
    case OPT_CS_IN: o->cs_in = v; return;
    case OPT_CS_OUT: o->cs_out = v; return;
    case OPT_THREADS: o->threads = cli_parse_int("threads", v, 1, 256); return;
    case OPT_QUIET: o->quiet = true; return;
    case OPT_MAX_PIXELS: {
        char *end;
        errno = 0;
        unsigned long long x = strtoull(v, &end, 10);
        if (errno || end == v || *end || v[0] == '-' || x < 1 || x > (1ull << 40))
            cli_usage_error("--max-pixels: '%s' is not a whole number from 1 to %llu", v,
                            1ull << 40);
        o->max_pixels = x;
        return;
    }
    case OPT_STRICT: o->strict = true; return;
    case OPT_HELP: help(t); exit(0);
    case OPT_VERSION: printf("%s (worldproj) %s\n", t->name, WORLDPROJ_VERSION); exit(0);
    case OPT_PROJECTION:
        if (!t->handle || !t->handle(t->ctx, opt->id, v))
            o->projection = v;
        return;
    default:
        if (!t->handle || !t->handle(t->ctx, opt->id, v))
            cli_usage_error("--%s: bad value '%s'", opt->name, v);
        return;
    }
}

/* The temporary output file being written, removed by a fatal signal:
 * the handler may only use async-signal-safe calls (unlink, raise). */
static char temp_name[4096];
static volatile sig_atomic_t temp_set;

static void note_temp(void *user, const char *name)
{
    (void)user;
    temp_set = 0;
    if (name && strlen(name) < sizeof temp_name) {
        memcpy(temp_name, name, strlen(name) + 1);
        temp_set = 1;
    }
}

static void on_signal(int sig)
{
    if (temp_set)
        unlink(temp_name);
    signal(sig, SIG_DFL);
    raise(sig);
}

void cli_write_options(const cli_opts *o, wp_write_options *wo)
{
    wp_write_options_init(wo);
    wo->type = o->type;
    wo->format = o->format;
    wo->compression = o->compression;
    wo->threads = o->threads;
    wo->temp_file = note_temp;
}

void cli_check_output_size(const cli_opts *o, long long w, long long h, int planes)
{
    double px = (double)w * (double)h * planes;
    if (px > (double)o->max_pixels)
        cli_usage_error("output of %lld×%lld%s pixels exceeds --max-pixels %llu", w, h,
                        planes == 6 ? "×6" : "", o->max_pixels);
}

void cli_parse(const cli_tool *t, int argc, char **argv, cli_opts *o)
{
    cli_progname = t->name;
    memset(o, 0, sizeof *o);
    o->filter = t->default_filter ? wp_filter_parse(t->default_filter)
                                  : WP_FILTER_EWA;
    o->supersample = 4;
    o->max_pixels = 1ull << 31;
    wp_rotation_identity(o->rotation);
    static char *none[1];
    o->args = argc > 0 ? calloc((size_t)argc, sizeof *o->args) : NULL;
    if (!o->args)
        o->args = none;
    const cli_option *list[64];
    int n = collect(t, list, 64);
    bool options_done = false;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        if (options_done || a[0] != '-' || a[1] == '\0') {
            if (o->npos == 4 && t->positional >= 0)
                cli_usage_error("too many arguments ('%s')", a);
            if (o->npos < 4)
                o->pos[o->npos] = a;
            o->args[o->npos++] = argv[i];
            continue;
        }
        if (strcmp(a, "--") == 0) {
            options_done = true;
            continue;
        }
        const cli_option *opt = NULL;
        const char *value = NULL;
        if (a[1] == '-') {
            const char *name = a + 2, *eq = strchr(name, '=');
            size_t len = eq ? (size_t)(eq - name) : strlen(name);
            for (int k = 0; k < n && !opt; k++)
                if (strlen(list[k]->name) == len && strncmp(list[k]->name, name, len) == 0)
                    opt = list[k];
            if (!opt)
                cli_usage_error("unknown option '--%.*s'", (int)len, name);
            if (eq) {
                if (!opt->arg)
                    cli_usage_error("option '--%s' takes no value", opt->name);
                value = eq + 1;
            }
        } else {
            for (int k = 0; k < n && !opt; k++)
                if (list[k]->short_name == a[1])
                    opt = list[k];
            if (!opt)
                cli_usage_error("unknown option '-%c'", a[1]);
            if (a[2]) {
                if (!opt->arg)
                    cli_usage_error("option '-%c' takes no value", a[1]);
                value = a + 2;
            }
        }
        if (opt->arg && !value) {
            if (i + 1 >= argc)
                cli_usage_error("option '--%s' needs a value (%s)", opt->name, opt->arg);
            value = argv[++i];
        }
        apply(t, o, opt, value);
    }
    if (t->positional < 0 && o->npos < 1)
        cli_usage_error("expected at least one argument (%s)", t->usage);
    if (t->positional >= 0 && o->npos != t->positional)
        cli_usage_error("expected %d argument%s (%s), got %d", t->positional,
                        t->positional == 1 ? "" : "s", t->usage, o->npos);
    /* The smallest output --size N can mean is a 2N × N latlong. */
    if (o->size_w)
        cli_check_output_size(o, o->size_h ? o->size_w : 2LL * o->size_w,
                              o->size_h ? o->size_h : o->size_w, 1);
    signal(SIGPIPE, SIG_IGN); /* a closed pipe is an error status, quietly */
    const int fatal[] = {SIGINT, SIGTERM, SIGHUP};
    for (int i = 0; i < 3; i++) {
        struct sigaction sa;
        memset(&sa, 0, sizeof sa);
        sa.sa_handler = on_signal;
        sigemptyset(&sa.sa_mask);
        sigaction(fatal[i], &sa, NULL);
    }
}

static int bar_shown = -1;

void cli_progress(void *user, double f)
{
    const cli_opts *o = user;
    if (o && o->quiet)
        return;
    if (bar_shown < 0)
        bar_shown = isatty(2) ? 0 : -2;
    if (bar_shown == -2)
        return;
    int pct = (int)(f * 100 + 0.5);
    if (pct == bar_shown && bar_shown != 0)
        return;
    bar_shown = pct ? pct : 1;
    int fill = pct * 30 / 100;
    fprintf(stderr, "\r%s: [%.*s%*s] %3d%%", cli_progname, fill,
            "##############################", 30 - fill, "", pct);
    fflush(stderr);
}

void cli_progress_done(void)
{
    if (bar_shown > 0)
        fputc('\n', stderr);
    bar_shown = -1;
}

void cli_resample_options(const cli_opts *o, wp_resample_options *r)
{
    wp_resample_options_init(r);
    r->filter = (wp_filter)o->filter;
    r->supersample = o->supersample;
    memcpy(r->rotation, o->rotation, sizeof r->rotation);
    r->threads = o->threads;
    r->progress = cli_progress;
    r->progress_user = (void *)o;
}

const wp_layout *cli_layout(const cli_opts *o, wp_layout *storage)
{
    if (o->face_order || o->face_rotation) {
        int rot[6] = {0};
        const char *order = o->face_order ? o->face_order : "rludfb";
        if (o->face_rotation) {
            char tail;
            if (sscanf(o->face_rotation, "%d,%d,%d,%d,%d,%d%c", &rot[0], &rot[1],
                       &rot[2], &rot[3], &rot[4], &rot[5], &tail) != 6)
                cli_usage_error("--face-rotation: '%s' is not six quarter-turn "
                                "counts separated by commas", o->face_rotation);
        }
        const wp_layout *base = wp_layout_find(o->layout ? o->layout : "6x1");
        wp_error err = {0};
        if (!base || base->separate ||
            wp_layout_custom(storage, base->cols, base->rows, order, rot, &err) != WP_OK)
            cli_usage_error("--face-order/--face-rotation: %s",
                            err.msg[0] ? err.msg : "need a 6x1, 1x6 or 3x2 --layout");
        return storage;
    }
    return o->layout ? wp_layout_find(o->layout) : NULL;
}

wp_status cli_source(const cli_opts *o, wp_image *const images[], int count,
                     const wp_envmap_kind *kind, wp_source **src, wp_error *err)
{
    wp_status s = wp_envmap_source(src, images, count, kind, err);
    if (s == WP_OK && o->filter == WP_FILTER_EWA &&
        (s = wp_source_build_pyramid(*src, err)) != WP_OK) {
        wp_source_destroy(*src);
        *src = NULL;
    }
    return s;
}

wp_source *cli_load(const cli_opts *o, const char *in, const char *projection,
                    const wp_layout *layout, const wp_proj_class *fallback,
                    wp_color **color, wp_image *images[6])
{
    wp_error err = {0};
    wp_source *src = NULL;
    wp_envmap_kind kind;
    int n = 0;
    if (cli_color(o, color, &err) != WP_OK || cli_read(o, *color, in, images, &n, &err) != WP_OK)
        cli_fail(&err);
    if (n == 6)
        layout = wp_layout_find("faces");
    if (wp_envmap_identify(images[0], projection, layout, fallback, &kind, &err) != WP_OK ||
        cli_source(o, images, n, &kind, &src, &err) != WP_OK)
        cli_fail((wp_error_prefix(&err, strcmp(in, "-") ? in : "<stdin>"), &err));
    /* From here on the images serve only as metadata (channel names, type,
     * colour space, attributes): keep that in 1 × 1 copies and free their
     * pixels now, before the output is allocated. The source holds its own
     * planes (taken over or, for a cube split from one image, copied). */
    for (int i = 0; i < n; i++) {
        wp_image *meta;
        if (wp_image_create_like(&meta, images[i], 1, 1, &err) != WP_OK)
            cli_fail(&err);
        wp_image_destroy(images[i]);
        images[i] = meta;
    }
    return src;
}

int cli_convert(const cli_opts *o, const cli_conversion *c, const char *in,
                const char *outp)
{
    wp_error err = {0};
    wp_color *color = NULL;
    wp_image *inputs[6] = {0}, *outputs[6] = {0};
    int nout = 0;
    if (c->out_cls->planes == 6 && o->size_h && o->size_h != o->size_w)
        cli_usage_error("--size: cube faces are square (got %dx%d)", o->size_w, o->size_h);
    wp_source *src = cli_load(o, in, c->in_projection, c->in_layout, c->in_fallback, &color,
                              inputs);
    int w, h;
    wp_envmap_default_size(src, c->out_cls, o->size_w, &w, &h);
    if (o->size_h) {
        w = o->size_w;
        h = o->size_h;
    }
    cli_check_output_size(o, w, h, c->out_cls->planes);
    wp_proj dst;
    wp_resample_options ro;
    cli_resample_options(o, &ro);
    if (wp_proj_init(&dst, c->out_cls, w, h, &err) != WP_OK ||
        wp_envmap_render(src, &dst, c->out_layout, inputs[0], &ro, outputs, &nout, &err) != WP_OK)
        cli_fail(&err);
    cli_progress_done();
    if (cli_write(o, color, outp, outputs, nout, &err) != WP_OK)
        cli_fail(&err);
    for (int i = 0; i < 6; i++) {
        wp_image_destroy(inputs[i]);
        wp_image_destroy(outputs[i]);
    }
    wp_source_destroy(src);
    wp_color_destroy(color);
    return 0;
}

int cli_pow2_face(const wp_source *src, int limit)
{
    int w, h, p = 1;
    wp_envmap_default_size(src, &wp_proj_cube, 0, &w, &h);
    while (p * 2 <= w && p < limit)
        p *= 2;
    return p;
}

bool cli_is_template(const char *path)
{
    return strstr(path, "%s") != NULL;
}

static wp_status expand(char *buf, size_t size, const char *tmpl, const char *tag,
                        wp_error *err)
{
    const char *p = strstr(tmpl, "%s");
    int n = snprintf(buf, size, "%.*s%s%s", (int)(p - tmpl), tmpl, tag, p + 2);
    if (n < 0 || (size_t)n >= size)
        return wp_error_set(err, WP_ERR_USAGE, "%s: name too long", tmpl);
    return WP_OK;
}

wp_status cli_color(const cli_opts *o, wp_color **color, wp_error *err)
{
    wp_status s = wp_color_create(color, NULL, err);
    if (s == WP_OK && o->cs_in)
        s = wp_color_check(*color, o->cs_in, err);
    if (s == WP_OK && o->cs_out)
        s = wp_color_check(*color, o->cs_out, err);
    return s;
}

/* NaN and infinite samples would spread through every filter into the
 * output: they become 0 and are counted in a warning, or with --strict
 * the input is refused. */
static wp_status finite_input(const cli_opts *o, wp_image *img, const char *name,
                              wp_error *err)
{
    unsigned long long bad = 0;
    size_t row = (size_t)img->width * (size_t)img->channels;
    for (int y = 0; y < img->height; y++) {
        float *p = wp_image_pixel(img, 0, y);
        for (size_t i = 0; i < row; i++)
            if (!isfinite(p[i])) {
                bad++;
                p[i] = 0.0f;
            }
    }
    if (bad && o->strict)
        return wp_error_set(err, WP_ERR_DATA, "%s: %llu NaN or infinite samples (--strict)",
                            name, bad);
    if (bad) {
        cli_progress_done();
        fprintf(stderr, "%s: %s: warning: %llu NaN or infinite samples replaced by 0\n",
                cli_progname, name, bad);
    }
    return WP_OK;
}

/* Linearising while decoding (wp_read_options' decode_table): the table
 * for the file's colour space, or the one --colorspace-in names. */
typedef struct decode_ctx {
    const wp_color *color;
    const char *cs_in;
    float *table;
    char from[sizeof((wp_image *)0)->colorspace]; /* what it was converted from; "" if not */
} decode_ctx;

static const float *decode_table(void *user, const wp_image *img, const char **space)
{
    decode_ctx *d = user;
    const char *from = d->cs_in ? d->cs_in : img->colorspace;
    size_t codes = img->type == WP_TYPE_UINT16 ? 65536 : 256;
    if (strlen(from) >= sizeof d->from || !(d->table = malloc(3 * codes * sizeof(float))))
        return NULL;
    if (!wp_color_code_table(d->color, img, from, wp_color_linear_name(d->color), d->table))
        return NULL;
    snprintf(d->from, sizeof d->from, "%s", from);
    *space = wp_color_linear_name(d->color);
    return d->table;
}

static wp_status read_one(const cli_opts *o, const wp_color *color,
                          const char *path, wp_image **img, wp_error *err)
{
    wp_read_options ro;
    wp_read_options_init(&ro);
    ro.max_pixels = o->max_pixels;
    decode_ctx dc = {color, o->cs_in, NULL, ""};
    ro.decode_table = decode_table;
    ro.decode_user = &dc;
    wp_status s = wp_image_read(img, path, &ro, err);
    free(dc.table);
    /* Integer samples are finite whatever they were converted to. */
    if (s == WP_OK && (*img)->type != WP_TYPE_UINT8 && (*img)->type != WP_TYPE_UINT16)
        s = finite_input(o, *img, strcmp(path, "-") ? path : "<stdin>", err);
    if (s != WP_OK) {
        wp_image_destroy(*img);
        *img = NULL;
        return s;
    }
    /* Converted already, or to be converted now from the file's space. */
    const char *from = dc.from;
    if (!*from) {
        if (o->cs_in)
            snprintf((*img)->colorspace, sizeof (*img)->colorspace, "%s", o->cs_in);
        from = (*img)->colorspace;
    }
    /* Remember what the file was encoded in, for re-encoding on output. */
    s = wp_meta_set(&(*img)->meta, "worldproj:source-colorspace", from, err);
    if (s == WP_OK)
        s = wp_color_convert_threads(color, *img, wp_color_linear_name(color), o->threads, err);
    if (s != WP_OK) {
        wp_error_prefix(err, strcmp(path, "-") ? path : "<stdin>");
        wp_image_destroy(*img);
        *img = NULL;
    }
    return s;
}

/* Face file names, OpenGL's axis names: px nx ... as written, and
 * three.js's posx negx ... accepted on reading. */
static const char *const long_tag[6] = {"posx", "negx", "posy", "negy", "posz", "negz"};

wp_status cli_read(const cli_opts *o, const wp_color *color, const char *path,
                   wp_image *images[6], int *count, wp_error *err)
{
    *count = 0;
    if (!cli_is_template(path)) {
        wp_status s = read_one(o, color, path, &images[0], err);
        if (s == WP_OK)
            *count = 1;
        return s;
    }
    const wp_layout *L = wp_layout_find("faces");
    char name[4096];
    const char *const *tags = wp_face_tag;
    if (expand(name, sizeof name, path, long_tag[0], err) == WP_OK &&
        access(name, F_OK) == 0 &&
        expand(name, sizeof name, path, wp_face_tag[0], err) == WP_OK &&
        access(name, F_OK) != 0)
        tags = long_tag;
    for (int f = 0; f < 6; f++) {
        wp_status s = expand(name, sizeof name, path, tags[L->cell[f].col], err);
        if (s == WP_OK)
            s = read_one(o, color, name, &images[f], err);
        if (s != WP_OK) {
            for (int i = 0; i < f; i++)
                wp_image_destroy(images[i]);
            return s;
        }
    }
    *count = 6;
    return WP_OK;
}

static bool is_integer(wp_pixeltype t)
{
    return t == WP_TYPE_UINT8 || t == WP_TYPE_UINT16;
}

static wp_status write_one(const cli_opts *o, const wp_color *color,
                           const char *path, wp_image *img, wp_error *err)
{
    wp_write_options wo;
    cli_write_options(o, &wo);
    wp_pixeltype t = wp_io_output_type(path, o->format, o->type ? o->type : img->type);
    char src_cs_buf[WP_META_VALUE_SIZE] = "";
    const char *src_cs = wp_meta_get(&img->meta, "worldproj:source-colorspace");
    if (src_cs) /* copied: removing the attribute moves the list */
        src_cs = strcpy(src_cs_buf, src_cs);
    const char *lin = wp_color_linear_name(color);
    const char *target = o->cs_out;
    if (!target && is_integer(t))
        target = (src_cs && wp_color_check(color, src_cs, NULL) == WP_OK &&
                  strcasecmp(src_cs, lin) != 0 && strcasecmp(src_cs, "linear") != 0)
                     ? src_cs
                     : "sRGB";
    wp_meta_remove(&img->meta, "worldproj:source-colorspace");
    wp_status s = WP_OK;
    if (target)
        s = wp_color_convert_threads(color, img, target, o->threads, err);
    if (s == WP_OK)
        s = wp_image_write(img, path, &wo, err);
    return s;
}

wp_status cli_write(const cli_opts *o, const wp_color *color, const char *path,
                    wp_image *const images[], int count, wp_error *err)
{
    if (count == 1)
        return write_one(o, color, path, images[0], err);
    if (!cli_is_template(path))
        return wp_error_set(err, WP_ERR_USAGE,
                            "%s: six faces need a name with %%s (e.g. sky_%%s.exr)", path);
    const wp_layout *L = wp_layout_find("faces");
    for (int f = 0; f < count; f++) {
        char name[4096];
        wp_status s = expand(name, sizeof name, path, wp_face_tag[L->cell[f].col], err);
        if (s == WP_OK)
            s = write_one(o, color, name, images[f], err);
        if (s != WP_OK)
            return s;
    }
    return WP_OK;
}
