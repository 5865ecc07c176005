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
#include <pthread.h>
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
     "(default zip: lossless; for float, the quicker of zip and piz to write; "
     "none on standard output)"},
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
    {OPT_FROM, "from", 0, "NAME",
     "input projection: latlong, equalarea, cube, angular, mirrorball, "
     "halfcube, ... (default: the file's metadata, else identified from its "
     "content; see --verbose)"},
    {OPT_TO, "to", 0, "NAME", "output projection"},
    {OPT_IN_LAYOUT, "in-layout", 0, "NAME",
     "input cube layout: exr, 6x1, 1x6, 3x2, vcross, hcross, faces, the "
     "grid 2x3, 4x3 or 3x4 of --in-face-order, or a grid spelled cell by cell "
     "such as the tee 4x3:u.../lfrb/d... (default: the file's metadata, "
     "else identified from its content)"},
    {OPT_OUT_LAYOUT, "out-layout", 0, "NAME",
     "output cube layout: exr (the default), 6x1, 1x6, 3x2, vcross, hcross, "
     "faces, the grid of --out-face-order, or a grid spelled cell by cell, "
     "e.g. 4x3:u.../lfrb/d..."},
    {OPT_IN_FACE_ORDER, "in-face-order", 0, "ORDER",
     "input cells' faces, row by row, as letters of rludfb (FFmpeg's "
     "in_forder), '.' for an empty cell of a 4x3 or 3x4 grid"},
    {OPT_IN_FACE_ROTATION, "in-face-rotation", 0, "R,R,R,R,R,R",
     "quarter turns of each input face, in the order of --in-face-order "
     "(FFmpeg's in_frot; default 0,0,0,0,0,0)"},
    {OPT_OUT_FACE_ORDER, "out-face-order", 0, "ORDER",
     "output cells' faces, row by row, as letters of rludfb (FFmpeg's "
     "out_forder)"},
    {OPT_OUT_FACE_ROTATION, "out-face-rotation", 0, "R,R,R,R,R,R",
     "quarter turns of each output face (FFmpeg's out_frot)"},
    {OPT_VERBOSE, "verbose", 'v', NULL,
     "say what each input was identified as, and why"},
    {OPT_IN_PAD, "in-pad", 0, "FRACTION",
     "the input cube's cells have a rim of this fraction of the cell (half "
     "on each side) continuing each face beyond its edges, as FFmpeg's "
     "in_pad (0 to 0.5; default: the file's metadata, else 0)"},
    {OPT_OUT_PAD, "out-pad", 0, "FRACTION",
     "give the output cube's cells such a rim, as FFmpeg's out_pad (default 0)"},
    {OPT_IN_FLIP, "in-flip", 0, "h|v|hv",
     "the input picture is mirrored left for right (h) and/or top for bottom "
     "(v), as FFmpeg's ih_flip, iv_flip"},
    {OPT_OUT_FLIP, "out-flip", 0, "[h][v][d]",
     "mirror the output's world in x (h), y (v) and/or depth z (d), as "
     "FFmpeg's h_flip, v_flip, d_flip"},
    {OPT_IN_TRANSPOSE, "in-transpose", 0, NULL,
     "the input picture is transposed (rows for columns), as FFmpeg's in_trans"},
    {OPT_OUT_TRANSPOSE, "out-transpose", 0, NULL,
     "write the output picture transposed, as FFmpeg's out_trans"},
    {0, NULL, 0, NULL, NULL},
};

const cli_alias cli_input_aliases[] = {
    {"projection", 'p', OPT_FROM},
    {"layout", 'l', OPT_IN_LAYOUT},
    {"face-order", 0, OPT_IN_FACE_ORDER},
    {"face-rotation", 0, OPT_IN_FACE_ROTATION},
    {NULL, 0, 0},
};

const cli_alias cli_output_aliases[] = {
    {"projection", 'p', OPT_TO},
    {"layout", 'l', OPT_OUT_LAYOUT},
    {"face-order", 0, OPT_OUT_FACE_ORDER},
    {"face-rotation", 0, OPT_OUT_FACE_ROTATION},
    {NULL, 0, 0},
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

int cli_report(const wp_error *err)
{
    cli_progress_done();
    /* The reader of standard output has gone: that is its choice, not
     * something to report (as a tool killed by SIGPIPE would not). */
    if (err->status == WP_ERR_IO && err->sys_errno == EPIPE)
        return wp_status_exit_code(WP_ERR_IO);
    fprintf(stderr, "%s: %s\n", cli_progname, err->msg[0] ? err->msg : "failed");
    return wp_status_exit_code(err->status ? err->status : WP_ERR_INTERNAL);
}

_Noreturn void cli_fail(const wp_error *err)
{
    exit(cli_report(err));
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

/* The short letter of an option, its own or an alias's. */
static char short_of(const cli_tool *t, const cli_option *o)
{
    if (o->short_name || !t->aliases)
        return o->short_name;
    for (int i = 0; t->aliases[i].id; i++)
        if (t->aliases[i].id == o->id && t->aliases[i].short_name)
            return t->aliases[i].short_name;
    return 0;
}

/* An option's help with its older spellings after it. */
static const char *help_text(const cli_tool *t, const cli_option *o, char *buf,
                             size_t size)
{
    const char *text = o->help ? o->help : "";
    size_t used = (size_t)snprintf(buf, size, "%s", text);
    int names = 0;
    for (int i = 0; t->aliases && t->aliases[i].id && used < size; i++)
        if (t->aliases[i].id == o->id && t->aliases[i].name)
            used += (size_t)snprintf(buf + used, size - used, "%s--%s",
                                     names++ ? ", " : " (also ", t->aliases[i].name);
    if (names && used < size)
        snprintf(buf + used, size - used, ")");
    return buf;
}

static void help(const cli_tool *t)
{
    const cli_option *list[64];
    int n = collect(t, list, 64);
    printf("Usage: %s %s\n%s\n\nOptions:\n", t->name, t->usage, t->summary);
    for (int i = 0; i < n; i++) {
        const cli_option *o = list[i];
        char head[96], text[1024];
        int k = 0;
        char sn = short_of(t, o);
        if (sn)
            k = snprintf(head, sizeof head, "  -%c, --%s", sn, o->name);
        else
            k = snprintf(head, sizeof head, "      --%s", o->name);
        if (o->arg)
            snprintf(head + k, sizeof head - (size_t)k, " %s", o->arg);
        printf("%s", head);
        if ((int)strlen(head) >= 28)
            printf("\n%*s", 28, "");
        else
            printf("%*s", 28 - (int)strlen(head), "");
        print_wrapped(help_text(t, o, text, sizeof text), 28, 79);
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
    case OPT_LAYOUT: o->layout = v; return; /* checked by cli_layout */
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
    case OPT_FROM:
    case OPT_TO:
        if (t->handle && t->handle(t->ctx, opt->id, v))
            return;
        if (!wp_proj_find(v))
            cli_usage_error("--%s: unknown projection '%s' (latlong, equalarea, cube, "
                            "angular, mirrorball, halfcube, ...)", opt->name, v);
        *(opt->id == OPT_FROM ? &o->from : &o->to) = v;
        o->projection = v;
        return;
    case OPT_IN_LAYOUT:
    case OPT_OUT_LAYOUT:
        if (t->handle && t->handle(t->ctx, opt->id, v))
            return;
        *(opt->id == OPT_IN_LAYOUT ? &o->in_layout : &o->out_layout) = v;
        o->layout = v;
        return;
    case OPT_IN_FACE_ORDER: o->in_face_order = o->face_order = v; return;
    case OPT_IN_FACE_ROTATION: o->in_face_rotation = o->face_rotation = v; return;
    case OPT_OUT_FACE_ORDER: o->out_face_order = o->face_order = v; return;
    case OPT_OUT_FACE_ROTATION: o->out_face_rotation = o->face_rotation = v; return;
    case OPT_VERBOSE: o->verbose = true; return;
    case OPT_IN_PAD:
    case OPT_OUT_PAD: {
        char *end;
        double x = strtod(v, &end);
        if (end == v || *end || !(x >= 0 && x <= WP_LAYOUT_MAX_PAD))
            cli_usage_error("--%s: '%s' is not a fraction of the face from 0 to %g",
                            opt->name, v, WP_LAYOUT_MAX_PAD);
        *(opt->id == OPT_IN_PAD ? &o->in_pad : &o->out_pad) = x;
        return;
    }
    case OPT_IN_FLIP:
        if (!*v || strspn(v, "hv") != strlen(v) || strlen(v) > 2 || (v[1] && v[0] == v[1]))
            cli_usage_error("--in-flip: '%s' is not h, v or hv", v);
        o->in_hflip = strchr(v, 'h') != NULL;
        o->in_vflip = strchr(v, 'v') != NULL;
        return;
    case OPT_OUT_FLIP:
        if (!*v || strspn(v, "hvd") != strlen(v) || strlen(v) > 3)
            cli_usage_error("--out-flip: '%s' is not some of h, v and d", v);
        for (int k = 0; k < 3; k++)
            o->out_flip[k] = strchr(v, "hvd"[k]) != NULL;
        return;
    case OPT_IN_TRANSPOSE: o->in_transpose = true; return;
    case OPT_OUT_TRANSPOSE: o->out_transpose = true; return;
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

/* The temporary output files that exist, removed by a fatal signal: a
 * slot per file (several at once: threads, a set of faces). The handler
 * may only use async-signal-safe calls (unlink, raise) and reads the
 * slots without a lock: a slot is marked in use only once its name is
 * complete, and unmarked before the name changes. */
#define TEMP_SLOTS 256
static char temp_name[TEMP_SLOTS][4096];
static volatile sig_atomic_t temp_used[TEMP_SLOTS];
static pthread_mutex_t temp_lock = PTHREAD_MUTEX_INITIALIZER;

static void note_temp(void *user, const char *name, bool exists)
{
    (void)user;
    size_t n = strlen(name);
    if (n >= sizeof temp_name[0])
        return;
    pthread_mutex_lock(&temp_lock);
    for (int i = 0; i < TEMP_SLOTS; i++)
        if (exists ? !temp_used[i] : temp_used[i] && strcmp(temp_name[i], name) == 0) {
            if (exists)
                memcpy(temp_name[i], name, n + 1);
            temp_used[i] = exists;
            break;
        }
    pthread_mutex_unlock(&temp_lock);
}

static void remove_temps(void)
{
    for (int i = 0; i < TEMP_SLOTS; i++)
        if (temp_used[i])
            unlink(temp_name[i]);
}

static void on_signal(int sig)
{
    remove_temps();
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

static const cli_option *by_id(const cli_option *const *list, int n, int id)
{
    for (int k = 0; k < n; k++)
        if (list[k]->id == id)
            return list[k];
    return NULL;
}

void cli_parse(const cli_tool *t, int argc, char **argv, cli_opts *o)
{
    cli_progname = t->name;
    memset(o, 0, sizeof *o);
    o->filter = t->default_filter ? wp_filter_parse(t->default_filter)
                                  : WP_FILTER_EWA;
    o->supersample = 4;
    o->max_pixels = 1ull << 31;
    o->in_pad = o->out_pad = -1;
    wp_rotation_identity(o->rotation);
    /* The positional arguments are gathered at the front of argv itself
     * (each at or before its own place, so nothing unread is overwritten):
     * nothing to allocate, nothing to free. */
    static char *none[1];
    o->args = argc > 1 ? argv + 1 : none;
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
            for (int k = 0; !opt && t->aliases && t->aliases[k].id; k++)
                if (t->aliases[k].name && strlen(t->aliases[k].name) == len &&
                    strncmp(t->aliases[k].name, name, len) == 0)
                    opt = by_id(list, n, t->aliases[k].id);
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
            for (int k = 0; !opt && t->aliases && t->aliases[k].id; k++)
                if (t->aliases[k].short_name == a[1])
                    opt = by_id(list, n, t->aliases[k].id);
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
    /* Beyond the file size limit a write fails with EFBIG (an error status,
     * the temporary file removed) rather than killing us. */
    signal(SIGXFSZ, SIG_IGN);
    /* cli_fail exits with files of an uncommitted set still there. */
    atexit(remove_temps);
    /* SIGABRT too: a library's failed assertion (an OpenImageIO writer's)
     * still leaves no temporary file. */
    const int fatal[] = {SIGINT, SIGTERM, SIGHUP, SIGABRT};
    for (int i = 0; i < 4; i++) {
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
    /* --out-flip mirrors the direction after the rotation, as v360 does:
     * the input is sampled at M·R·d. */
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3 && o->out_flip[i]; j++)
            r->rotation[i][j] = -r->rotation[i][j];
    r->threads = o->threads;
    r->progress = cli_progress;
    r->progress_user = (void *)o;
}

/* The layout a name, a face order and rotations give; `side` is "" for
 * the legacy options, "in-" or "out-", for the messages. */
static const wp_layout *make_layout(const char *name, const char *order,
                                    const char *rotation, const char *side,
                                    wp_layout *storage)
{
    if (name && strchr(name, ':')) { /* a grid spelled cell by cell */
        wp_error err = {0};
        if (order || rotation)
            cli_usage_error("--%slayout %s names every cell's face and turn: no "
                            "--%sface-order or --%sface-rotation with it", side, name,
                            side, side);
        if (wp_layout_parse(storage, name, &err) != WP_OK)
            cli_usage_error("--%slayout: %s", side, err.msg);
        return storage;
    }
    if (order || rotation) {
        int rot[6] = {0};
        if (!order)
            order = "rludfb";
        if (rotation) {
            char tail;
            if (sscanf(rotation, "%d,%d,%d,%d,%d,%d%c", &rot[0], &rot[1], &rot[2],
                       &rot[3], &rot[4], &rot[5], &tail) != 6)
                cli_usage_error("--%sface-rotation: '%s' is not six quarter-turn "
                                "counts separated by commas", side, rotation);
        }
        int cols = 6, rows = 1;
        const wp_layout *base = name ? wp_layout_find(name) : NULL;
        if (base && !base->separate) {
            cols = base->cols;
            rows = base->rows;
        } else if (name && (sscanf(name, "%dx%d", &cols, &rows) != 2 || base)) {
            cli_usage_error("--%sface-order/--%sface-rotation: need a 6x1, 1x6, 3x2, "
                            "2x3, 4x3 or 3x4 --%slayout, not '%s'", side, side,
                            side[0] ? side : "", name);
        }
        wp_error err = {0};
        if (wp_layout_custom(storage, cols, rows, order, rot, &err) != WP_OK)
            cli_usage_error("--%sface-order/--%sface-rotation: %s", side, side, err.msg);
        return storage;
    }
    if (!name)
        return NULL;
    const wp_layout *L = wp_layout_find(name);
    if (!L)
        cli_usage_error("--%slayout: unknown layout '%s' (exr, 6x1, 1x6, 3x2, vcross, "
                        "hcross, faces; a grid such as 4x3 needs --%sface-order)",
                        side, name, side);
    return L;
}

const wp_layout *cli_layout(const cli_opts *o, wp_layout *storage)
{
    return make_layout(o->layout, o->face_order, o->face_rotation, "", storage);
}

const wp_layout *cli_in_layout(const cli_opts *o, wp_layout *storage)
{
    return make_layout(o->in_layout, o->in_face_order, o->in_face_rotation, "in-",
                       storage);
}

const wp_layout *cli_out_layout(const cli_opts *o, wp_layout *storage)
{
    const wp_layout *L = make_layout(o->out_layout, o->out_face_order,
                                     o->out_face_rotation, "out-", storage);
    return L ? cli_out_padded(o, L, storage) : NULL;
}

void cli_check_out_pad(const cli_opts *o, const wp_proj_class *cls)
{
    if (o->out_pad > 0 && cls->planes != 6)
        cli_usage_error("--out-pad: a %s output has no cube cells to pad", cls->name);
}

const wp_layout *cli_out_padded(const cli_opts *o, const wp_layout *L,
                                wp_layout *storage)
{
    if (!L || o->out_pad < 0 || L->pad == o->out_pad)
        return L;
    if (L->separate)
        cli_usage_error("--out-pad: the faces layout has no cells to pad");
    if (L != storage)
        *storage = *L;
    storage->pad = o->out_pad;
    return storage;
}

wp_status cli_source(const cli_opts *o, wp_image *const images[], int count,
                     const wp_envmap_kind *kind, wp_source **src, wp_error *err)
{
    wp_envmap_kind k = *kind; /* --in-pad: a property of the cube's cells */
    if (o->in_pad > 0 && (k.cls->planes != 6 || k.layout.separate))
        return wp_error_set(err, WP_ERR_USAGE,
                            "--in-pad: a %s has no cube cells to pad (v360 "
                            "ignores in_pad there too)",
                            k.cls->planes != 6 ? k.cls->name : "faces layout");
    if (k.cls->planes == 6 && o->in_pad >= 0 && !k.layout.separate)
        k.layout.pad = o->in_pad;
    wp_status s = wp_envmap_source(src, images, count, &k, err);
    if (s == WP_OK && o->filter == WP_FILTER_EWA &&
        (s = wp_source_plan_pyramid(*src, err)) != WP_OK) {
        wp_source_destroy(*src);
        *src = NULL;
    }
    return s;
}

/* --verbose: what the input was identified as, and why. */
static void say_identity(const char *name, const wp_envmap_identity *id)
{
    char what[96], option[128];
    wp_envmap_describe(&id->kind, what, sizeof what, option, sizeof option);
    fprintf(stderr, "%s: %s: %s, by %s: %s", cli_progname, name, what, id->how, id->why);
    if (!strcmp(id->how, "content") && isfinite(id->margin))
        fprintf(stderr, " [next candidate %.1f× worse]", id->margin);
    fputc('\n', stderr);
}

wp_source *cli_load(const cli_opts *o, const char *in, const char *projection,
                    const wp_layout *layout, const wp_proj_class *fallback,
                    wp_color **color, wp_image *images[6])
{
    wp_envmap_kind kind;
    int size[2];
    return cli_load_kind(o, in, projection, layout, fallback, color, images, &kind, size);
}

wp_source *cli_load_kind(const cli_opts *o, const char *in, const char *projection,
                         const wp_layout *layout, const wp_proj_class *fallback,
                         wp_color **color, wp_image *images[6], wp_envmap_kind *kind,
                         int size[2])
{
    (void)fallback; /* the content decides, the same in every tool */
    wp_error err = {0};
    wp_source *src = NULL;
    int n = 0;
    const char *name = strcmp(in, "-") ? in : "<stdin>";
    if (cli_color(o, color, &err) != WP_OK || cli_read(o, *color, in, images, &n, &err) != WP_OK)
        cli_fail(&err);
    wp_layout named;
    if (!projection)
        projection = o->from;
    if (!layout)
        layout = cli_in_layout(o, &named);
    if (n == 6)
        layout = wp_layout_find("faces");
    wp_envmap_identity *id = malloc(sizeof *id);
    if (!id) {
        wp_error_set(&err, WP_ERR_INTERNAL, "out of memory");
        cli_fail(&err);
    }
    wp_status s = wp_envmap_identify_image(images[0], projection, layout, id, &err);
    if (s == WP_OK && o->verbose)
        say_identity(name, id);
    *kind = id->kind;
    size[0] = images[0]->width;
    size[1] = images[0]->height;
    free(id);
    if (s == WP_OK && (s = cli_source(o, images, n, kind, &src, &err)) == WP_ERR_DATA &&
        (projection || (layout && n != 6)) && !strstr(err.msg, "--")) {
        /* What the user named does not fit: say which option named it. */
        char msg[sizeof err.msg];
        snprintf(msg, sizeof msg, "%.440s (as %s named it)", err.msg,
                 layout && n != 6 ? "--in-layout" : "--from");
        memcpy(err.msg, msg, sizeof msg);
    }
    if (s != WP_OK)
        cli_fail((wp_error_prefix(&err, name), &err));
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
    wp_status s = o->stdin_stream && !strcmp(path, "-")
                      ? wp_stream_read(o->stdin_stream, img, &ro, err)
                      : wp_image_read(img, path, &ro, err);
    if (s == WP_OK && !*img)
        s = wp_error_set(err, WP_ERR_DATA, "<stdin>: no image left in the stream");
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
        /* The picture as v360's ih_flip / iv_flip / in_trans take it (a
         * cube's as a whole too, as FFmpeg 5.1 does), before it is
         * identified. */
        if (s == WP_OK)
            wp_image_flip(images[0], o->in_hflip, o->in_vflip);
        if (s == WP_OK && o->in_transpose) {
            wp_image *t;
            s = wp_image_transpose(&t, images[0], WP_IMAGE_PAD, err);
            wp_image_destroy(images[0]);
            images[0] = s == WP_OK ? t : NULL;
        }
        if (s == WP_OK)
            *count = 1;
        return s;
    }
    if (o->in_transpose)
        return wp_error_set(err, WP_ERR_USAGE,
                            "%s: --in-transpose takes one picture, not six face files",
                            path);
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
        if (s == WP_OK)
            wp_image_flip(images[f], o->in_hflip, o->in_vflip);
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

/* A format without alpha (JPEG, Radiance HDR) gets the other channels:
 * with a warning when alpha held anything but 1 (--background, where a
 * tool has it, has made it 1). */
static wp_status drop_alpha(wp_image **img, const char *path, wp_error *err)
{
    wp_image *a = *img;
    if (a->alpha < 0 || a->channels < 2)
        return WP_OK;
    bool opaque = true;
    for (int y = 0; y < a->height && opaque; y++)
        for (int x = 0; x < a->width; x++)
            if (wp_image_pixel(a, x, y)[a->alpha] != 1.0f) {
                opaque = false;
                break;
            }
    wp_image *rgb;
    wp_status s = wp_image_create(&rgb, a->width, a->height, a->channels - 1, err);
    if (s != WP_OK)
        return s;
    rgb->type = a->type;
    rgb->alpha = -1;
    memcpy(rgb->colorspace, a->colorspace, sizeof rgb->colorspace);
    rgb->meta = a->meta;
    for (int c = 0, k = 0; c < a->channels; c++)
        if (c != a->alpha)
            memcpy(rgb->chname[k++], a->chname[c], sizeof rgb->chname[0]);
    for (int y = 0; y < a->height; y++) {
        const float *p = wp_image_pixel(a, 0, y);
        float *q = wp_image_pixel(rgb, 0, y);
        for (int x = 0; x < a->width; x++, p += a->channels)
            for (int c = 0; c < a->channels; c++)
                if (c != a->alpha)
                    *q++ = p[c];
    }
    if (!opaque) {
        cli_progress_done();
        fprintf(stderr, "%s: %s: warning: the format holds no alpha: RGB written, the "
                        "coverage dropped\n", cli_progname, strcmp(path, "-") ? path : "<stdout>");
    }
    *img = rgb;
    return WP_OK;
}

/* A file written in a format that keeps no tags (PPM, PFM, DDS, BMP, ...):
 * a warning, once a run, naming the tags that say how to read the image
 * and the options that give them back on reading. A latlong and an exr
 * cube are not named (their 2:1 and 1:6 shapes say them), nor is anything
 * written to a stream (image2pipe's PPM frames are read with options
 * anyway). */
static void warn_lost_tags(const char *path, const char *format, const wp_image *img)
{
    static bool warned;
    if (warned || !strcmp(path, "-") || wp_io_holds_tags(path, format))
        return;
    char lost[512] = "";
    size_t used = 0;
    const char *proj = wp_meta_get(&img->meta, "worldproj:projection");
    const char *layout = wp_meta_get(&img->meta, "worldproj:layout");
    const char *fixed = wp_io_cube_layout(path, format);
    bool cube_file = fixed && proj && !strcmp(proj, "cube") && layout && !strcmp(layout, fixed);
    if (cube_file)
        proj = layout = NULL;
    /* What says how to read the pixels (not what made them: scene, ...). */
    static const char *const reading[] = {
        "projection", "layout", "face-order", "face-rotation", "fov", "circle",
        "lens", "north", "tilt", "stereo", "lens-file", "cube-pad", "pannini"};
    for (int i = 0; i < img->meta.count && used + 1 < sizeof lost; i++) {
        const wp_attr *a = &img->meta.attr[i];
        bool keep = false; /* "envmap": a latlong's 2:1, an exr cube's 1:6 say it */
        for (size_t r = 0; !keep && r < sizeof reading / sizeof reading[0]; r++)
            keep = !strncmp(a->name, "worldproj:", 10) && !strcmp(a->name + 10, reading[r]);
        /* A DDS cube map says it is one (the 1x6 layout of texture files). */
        if (cube_file && (!strcmp(a->name, "worldproj:projection") ||
                          !strcmp(a->name, "worldproj:layout")))
            keep = false;
        if (!keep)
            continue;
        int k = snprintf(lost + used, sizeof lost - used, "%s%s=%s", used ? ", " : "",
                         a->name, a->value);
        if (k < 0)
            break;
        used += (size_t)k < sizeof lost - used ? (size_t)k : sizeof lost - used - 1;
    }
    if (!used)
        return;
    warned = true;
    char hint[160] = "";
    if (proj)
        snprintf(hint, sizeof hint, " (--from %s%s%s names it on reading)", proj,
                 layout ? " --in-layout " : "", layout ? layout : "");
    cli_progress_done();
    fprintf(stderr, "%s: %s: warning: the format keeps no metadata: %s lost%s\n",
            cli_progname, path, lost, hint);
}

static wp_status write_one(const cli_opts *o, const wp_color *color,
                           const char *path, wp_image *img, wp_output_set *set,
                           wp_error *err)
{
    wp_write_options wo;
    cli_write_options(o, &wo);
    wo.set = set;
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
    wp_image *out = img;
    if (img->alpha >= 0 && !wp_io_holds_alpha(path, o->format))
        s = drop_alpha(&out, path, err);
    if (s == WP_OK && target)
        s = wp_color_convert_threads(color, out, target, o->threads, err);
    if (s == WP_OK)
        s = wp_image_write(out, path, &wo, err);
    if (s == WP_OK)
        warn_lost_tags(path, o->format, out);
    if (out != img)
        wp_image_destroy(out);
    return s;
}

wp_status cli_write_set(const cli_opts *o, const wp_color *color, const char *path,
                        wp_image *const images[], int count, wp_output_set *set,
                        wp_error *err)
{
    if (o->out_transpose) {
        wp_image *t[6] = {NULL};
        wp_status s = WP_OK;
        for (int i = 0; i < count && s == WP_OK; i++)
            s = wp_image_transpose(&t[i], images[i], 0, err);
        if (s == WP_OK) {
            cli_opts plain = *o;
            plain.out_transpose = false;
            s = cli_write_set(&plain, color, path, t, count, set, err);
        }
        for (int i = 0; i < count; i++)
            wp_image_destroy(t[i]);
        return s;
    }
    if (count == 1)
        return write_one(o, color, path, images[0], set, err);
    if (!cli_is_template(path))
        return wp_error_set(err, WP_ERR_USAGE,
                            "%s: six faces need a name with %%s (e.g. sky_%%s.exr)", path);
    /* The six faces replace the old ones together or not at all. */
    wp_output_set *own = NULL;
    wp_status s = set ? WP_OK : wp_output_set_create(&own, err);
    const wp_layout *L = wp_layout_find("faces");
    for (int f = 0; f < count && s == WP_OK; f++) {
        char name[4096];
        s = expand(name, sizeof name, path, wp_face_tag[L->cell[f].col], err);
        if (s == WP_OK)
            s = write_one(o, color, name, images[f], set ? set : own, err);
    }
    if (s == WP_OK && own)
        s = wp_output_set_commit(own, err);
    wp_output_set_destroy(own);
    return s;
}

wp_status cli_write(const cli_opts *o, const wp_color *color, const char *path,
                    wp_image *const images[], int count, wp_error *err)
{
    return cli_write_set(o, color, path, images, count, NULL, err);
}

wp_status cli_check_output(const cli_opts *o, const char *path, bool image, wp_error *err)
{
    wp_write_options wo;
    cli_write_options(o, &wo);
    char name[4096];
    if (cli_is_template(path)) { /* the six faces: the first stands for them */
        wp_status s = expand(name, sizeof name, path, wp_face_tag[0], err);
        if (s != WP_OK)
            return s;
        path = name;
    }
    return wp_output_check(path, image, &wo, err);
}

void cli_check_outputs_as(const cli_opts *o, const char *path, bool image)
{
    wp_error err = {0};
    if (cli_check_output(o, path, image, &err) != WP_OK)
        cli_fail(&err);
}

void cli_check_outputs(const cli_opts *o, const char *path)
{
    cli_check_outputs_as(o, path, true);
}
