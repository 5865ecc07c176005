/* cli.h — what every tool shares: the option table with its help text,
 * parsing, --help and --version, the progress bar, reading inputs into
 * linear light and writing outputs, and the one-line error exit.
 *
 * A tool lists the shared options it takes (by id) and its own, calls
 * cli_parse, then does its work through the library and cli_read /
 * cli_write. Messages are "tool: FILE: problem" on standard error.
 */
#ifndef WP_TOOLS_CLI_H
#define WP_TOOLS_CLI_H

#include <stdbool.h>

#include "worldproj.h"

enum cli_opt_id {
    OPT_SIZE = 1,
    OPT_FILTER,
    OPT_SUPERSAMPLE,
    OPT_LAYOUT,
    OPT_FACE_ORDER,
    OPT_FACE_ROTATION,
    OPT_PROJECTION,
    OPT_ROTATE,
    OPT_TYPE,
    OPT_COMPRESSION,
    OPT_FORMAT,
    OPT_CS_IN,
    OPT_CS_OUT,
    OPT_THREADS,
    OPT_QUIET,
    OPT_HELP,
    OPT_VERSION,
    OPT_MAX_PIXELS, /* every tool has these two, as --help and --version */
    OPT_STRICT,
    /* What the input and the output are, spelled the same in every tool
     * (a tool keeps its older spellings as aliases, cli_tool.aliases). */
    OPT_FROM,             /* --from: the input's projection */
    OPT_TO,               /* --to: the output's projection */
    OPT_IN_LAYOUT,        /* --in-layout: the input's cube layout */
    OPT_OUT_LAYOUT,       /* --out-layout: the output's cube layout */
    OPT_IN_FACE_ORDER,
    OPT_IN_FACE_ROTATION,
    OPT_OUT_FACE_ORDER,
    OPT_OUT_FACE_ROTATION,
    OPT_VERBOSE,          /* --verbose: what each input was identified as */
    /* v360's cube padding, flips and transposes (in_pad, out_pad, ih_flip,
     * iv_flip, h_flip, v_flip, d_flip, in_trans, out_trans) */
    OPT_IN_PAD,
    OPT_OUT_PAD,
    OPT_IN_FLIP,
    OPT_OUT_FLIP,
    OPT_IN_TRANSPOSE,
    OPT_OUT_TRANSPOSE,
    OPT_TOOL_BASE = 100 /* tools number their own options from here */
};

/* The cube-cell and picture options, in a tool's shared list wherever a
 * cube or a layout is read (CLI_IN_GEOMETRY: cli_read and cli_source apply
 * them) or written (CLI_OUT_GEOMETRY: cli_out_layout / cli_out_padded,
 * cli_resample_options and cli_write apply them). */
#define CLI_IN_GEOMETRY OPT_IN_PAD, OPT_IN_FLIP, OPT_IN_TRANSPOSE
#define CLI_OUT_GEOMETRY OPT_OUT_PAD, OPT_OUT_FLIP, OPT_OUT_TRANSPOSE

typedef struct cli_option {
    int id;
    const char *name; /* long name, without "--" */
    char short_name;  /* 0 for none */
    const char *arg;  /* argument's name in help, NULL for a flag */
    const char *help;
} cli_option;

/* Another spelling of an option: the name (and short letter) a tool used
 * before the shared spelling, kept so that old command lines still work;
 * --help shows it beside the option. */
typedef struct cli_alias {
    const char *name; /* long name without "--", or NULL */
    char short_name;  /* 0 for none */
    int id;           /* the option it stands for */
} cli_alias;

/* The older spellings shared by tools that read an environment and write
 * frames (-p, --projection: --from; -l, --layout: --in-layout; the face
 * order and rotation: the input's), and by tools that only write one
 * (-p, --projection: --to; -l, --layout: --out-layout; the output's). */
extern const cli_alias cli_input_aliases[], cli_output_aliases[];

typedef struct cli_tool {
    const char *name;
    const char *summary;  /* one line */
    const char *usage;    /* after the tool's name, e.g. "[options] INPUT OUTPUT" */
    const char *details;  /* paragraphs after the options, may be NULL */
    const int *shared;    /* shared option ids, 0-terminated */
    const cli_option *own;/* the tool's options, {0}-terminated; may be NULL */
    int positional;       /* number of positional arguments required;
                             -1: one or more (all in cli_opts.args) */
    const char *default_filter; /* NULL: ewa */
    /* Called for the tool's own options; returns false (after printing
     * with cli_usage_error) for a bad value. */
    bool (*handle)(void *ctx, int id, const char *value);
    void *ctx;
    const cli_alias *aliases; /* {0}-terminated; may be NULL */
} cli_tool;

typedef struct cli_opts {
    int size_w, size_h; /* 0: default; size_h 0 with size_w set: one number */
    int filter;
    int supersample;
    const char *layout, *face_order, *face_rotation;
    const char *projection;
    double rotation[3][3];
    bool rotated;
    wp_pixeltype type;
    const char *compression, *format;
    const char *cs_in, *cs_out;
    int threads;
    bool quiet;
    unsigned long long max_pixels; /* --max-pixels: inputs and outputs */
    bool strict;                   /* --strict: refuse non-finite samples */
    /* --from, --to, --in-layout, ... (the legacy fields above also get
     * the value of whichever of them names a projection or a layout). */
    const char *from, *to, *in_layout, *out_layout;
    const char *in_face_order, *in_face_rotation, *out_face_order, *out_face_rotation;
    bool verbose;
    double in_pad, out_pad;          /* -1: not given */
    bool in_hflip, in_vflip;         /* --in-flip: the picture, as read */
    bool out_flip[3];                /* --out-flip: mirrors x, y, z */
    bool in_transpose, out_transpose;
    const char *pos[4];
    int npos;
    char **args;  /* every positional argument, in order (npos of them) */
    wp_stream *stdin_stream; /* set (seq.c): "-" reads its next image */
} cli_opts;

extern const char *cli_progname;

/* Parses argv; prints help or version and exits 0 when asked; prints a
 * usage error and exits 64 on a bad command line. */
void cli_parse(const cli_tool *tool, int argc, char **argv, cli_opts *o);

/* Prints "tool: message" and a hint to try --help, exits 64. */
_Noreturn void cli_usage_error(const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 1, 2)))
#endif
    ;

/* Prints "tool: message" and exits with the status's code. */
_Noreturn void cli_fail(const wp_error *err);

/* Prints "tool: message" (nothing for a closed output pipe, EPIPE) and
 * returns the status's exit code. */
int cli_report(const wp_error *err);

/* Progress bar on standard error when it is a terminal and not --quiet. */
void cli_progress(void *user, double fraction);
void cli_progress_done(void);

/* Write options from the command line (type, format, compression), with
 * the hook that lets a signal remove the temporary file being written. */
void cli_write_options(const cli_opts *o, wp_write_options *wo);

/* Refuses (a usage error, 64) an output of w × h × planes pixels beyond
 * --max-pixels, before it is allocated. */
void cli_check_output_size(const cli_opts *o, long long w, long long h, int planes);

/* Resample options from the command line (filter, rotation, threads,
 * progress). */
void cli_resample_options(const cli_opts *o, wp_resample_options *r);

/* The cube layout the command line names (NULL if none named): --layout,
 * or --face-order/--face-rotation for a custom grid. */
const wp_layout *cli_layout(const cli_opts *o, wp_layout *storage);

/* The input's and the output's cube layout as --in-layout /
 * --in-face-order / --in-face-rotation (or the --out- ones) name it; NULL
 * when none is named. A face order takes its grid from the layout named
 * (6x1 when none): 6x1, 1x6, 3x2, 2x3, 4x3 (as hcross) or 3x4 (vcross). */
const wp_layout *cli_in_layout(const cli_opts *o, wp_layout *storage);
const wp_layout *cli_out_layout(const cli_opts *o, wp_layout *storage);
/* L with --out-pad applied (a copy in storage when the pad changes it);
 * for tools that choose a default layout after cli_out_layout. */
const wp_layout *cli_out_padded(const cli_opts *o, const wp_layout *L,
                                wp_layout *storage);
/* A usage error (64) for --out-pad on an output of projection cls that
 * has no cube cells (v360 ignores out_pad there). */
void cli_check_out_pad(const cli_opts *o, const wp_proj_class *cls);

/* Reads an input ("-" for standard input; a name with %s reads the six
 * faces px nx py ny pz nz) into linear light: images[] gets 1 or 6 images,
 * *count says which. */
wp_status cli_read(const cli_opts *o, const wp_color *color, const char *path,
                   wp_image *images[6], int *count, wp_error *err);

/* Writes 1 image, or 6 faces through a %s template, after encoding to the
 * output colour space when the file's type is an integer one. */
wp_status cli_write(const cli_opts *o, const wp_color *color, const char *path,
                    wp_image *const images[], int count, wp_error *err);

/* cli_write, with the files left for `set` to commit (NULL: committed
 * before returning; six faces always together). */
wp_status cli_write_set(const cli_opts *o, const wp_color *color, const char *path,
                        wp_image *const images[], int count, wp_output_set *set,
                        wp_error *err);

/* The checks writing `path` would make (wp_output_check; a %s template by
 * its first face), to be made before any work: cli_check_outputs exits
 * through cli_fail when one fails. image false: a text file. */
wp_status cli_check_output(const cli_opts *o, const char *path, bool image, wp_error *err);
void cli_check_outputs(const cli_opts *o, const char *path);
void cli_check_outputs_as(const cli_opts *o, const char *path, bool image);

/* A source from the input images (wp_envmap_source), with the mip pyramid
 * the EWA filter reads when that is the filter. */
wp_status cli_source(const cli_opts *o, wp_image *const images[], int count,
                     const wp_envmap_kind *kind, wp_source **src, wp_error *err);

/* Reads INPUT and makes a source of it: the colour configuration (into
 * *color), reading into linear light (images[], 1 or 6), identification
 * (`projection` and `layout`, NULL for --from and --in-layout, else the
 * file's metadata, else its content: wp_envmap_identify_image, reported
 * on standard error with --verbose; `fallback` is unused), and the source with its mip
 * pyramid when the filter is EWA. Exits through cli_fail on any error;
 * the caller frees *color, images[] and the source. */
wp_source *cli_load(const cli_opts *o, const char *in, const char *projection,
                    const wp_layout *layout, const wp_proj_class *fallback,
                    wp_color **color, wp_image *images[6]);

/* cli_load, also giving what the input was identified as and the size of
 * its (first) file. */
wp_source *cli_load_kind(const cli_opts *o, const char *in, const char *projection,
                         const wp_layout *layout, const wp_proj_class *fallback,
                         wp_color **color, wp_image *images[6], wp_envmap_kind *kind,
                         int size[2]);

/* A whole number option value from lo to hi, else a usage error. */
int cli_parse_int(const char *name, const char *value, int lo, int hi);

/* A conversion from one world projection to another: what the tool knows
 * beyond the command line. */
typedef struct cli_conversion {
    const wp_proj_class *in_fallback; /* the input's projection when its
                                         metadata says nothing */
    const char *in_projection;        /* named by the user, or NULL */
    const wp_layout *in_layout;       /* named by the user, or NULL */
    const wp_proj_class *out_cls;
    const wp_layout *out_layout;      /* for a cube output */
} cli_conversion;

/* Loads the colour configuration and checks --colorspace-in/-out. */
wp_status cli_color(const cli_opts *o, wp_color **color, wp_error *err);

/* The largest power of two not above src's natural cube face, at most
 * limit: a face for mip-mapped cubes. */
int cli_pow2_face(const wp_source *src, int limit);

/* True when a name is a six-file template. */
bool cli_is_template(const char *path);

#endif
