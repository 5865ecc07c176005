/* seq.h — frame sequences and streams for every tool: frame numbers in
 * names, --frames ranges, camera paths and shutters, resuming, running
 * frames in parallel with a progress bar, image streams on standard input
 * and output, batch names, and a conversion's exported maps.
 *
 * A name holds a frame number as a run of '#' (one digit each, zero
 * padded: sky.####.exr → sky.0007.exr) or as printf's %d / %0Nd; "%s"
 * stays for cube faces (sky.%s.####.exr), "%%" is a per cent sign.
 *
 * A camera path is a text file of keyframes, one per line:
 *
 *     FRAME YAW PITCH ROLL       (degrees, as --rotate; '#' starts a comment)
 *
 * with frames increasing. The orientation between keyframes follows the
 * shortest rotation at constant speed (slerp); before the first and after
 * the last keyframe the nearest segment's rotation continues, so a
 * shutter open past the last frame still sees the camera move. A path
 * with one keyframe is a still camera. Orientations are functions of a
 * real frame time, so motion blur asks for frame + shutter.
 */
#ifndef WP_TOOLS_SEQ_H
#define WP_TOOLS_SEQ_H

#include "cli.h"

#include <stddef.h>

/* True when a name holds a frame number. */
bool seq_has_number(const char *name);
/* The name for a frame; false when it does not fit. */
bool seq_name(char *buf, size_t size, const char *pattern, int frame);

/* A batch output name: `tmpl` with {name} replaced by the input's file
 * name without directory and extension, {n} by index (malloc'd; NULL when
 * memory is short). */
char *seq_batch_name(const char *tmpl, const char *in, int index);

typedef struct seq_key {
    double frame;
    double R[3][3];
} seq_key;

typedef struct seq_path {
    int count;
    seq_key *key;
} seq_path;

/* Frame numbers run from 0 to SEQ_MAX_FRAME (--frames, camera paths). */
#define SEQ_MAX_FRAME 9999999

/* Reads a camera path; WP_ERR_NOINPUT/WP_ERR_DATA with the file and line
 * named. Keyframes must lie from 0 to SEQ_MAX_FRAME and hold at least one
 * whole frame between the first and the last. */
wp_status seq_path_read(seq_path *p, const char *path, wp_error *err);
/* The same from size bytes of text, messages naming `name`. */
wp_status seq_path_parse(seq_path *p, const char *text, size_t size, const char *name,
                         wp_error *err);
void seq_path_free(seq_path *p);
/* The orientation at a (real) frame time. */
void seq_path_at(const seq_path *p, double t, double R[3][3]);

/* The camera's orientation at frame time t: the path's (identity without
 * one) followed by `offset` (--rotate, in the camera's frame). */
void seq_orientation(const seq_path *p, double t, const double offset[3][3],
                     double R[3][3]);

/* An input ready to render: its source, images and colour configuration. */
typedef struct seq_input {
    wp_source *src;
    wp_image *img[6];
    wp_color *color;
    wp_envmap_kind kind; /* what it was identified as */
    int size[2];         /* of its (first) file */
} seq_input;

/* Loads the input of frame `frame` (`pattern` with the number put in; the
 * name itself when it has none) as cli_load does, with the user's
 * --from and --in-layout; exits through cli_fail on any error. */
void seq_input_load(const cli_opts *o, const char *pattern, int frame,
                    const wp_proj_class *fallback, seq_input *in);
void seq_input_free(seq_input *in);

/* A number option value from lo to hi, else a usage error. */
double seq_number(const char *name, const char *value, double lo, double hi);

/* What the frame tools share on their command lines: the shared options
 * they take (seq_shared, for cli_tool.shared, with --from and --in-layout
 * for the input), the rows of their option tables for the sequence
 * (SEQ_OPTIONS and the others below, placed in the tool's table), and
 * seq_handle for those. */
enum { OPT_SEQ_PATH = OPT_TOOL_BASE + 50, OPT_SEQ_FRAMES, OPT_SEQ_SKIP, OPT_SEQ_MAP,
       OPT_SEQ_FFMPEG_MAPS, OPT_SEQ_SHUTTER, OPT_SEQ_SHUTTER_AT };
extern const int seq_shared[];

#define SEQ_RANGE_OPTIONS                                                        \
    {OPT_SEQ_FRAMES, "frames", 0, "A-B",                                         \
     "frames A to B: # or %04d in the OUTPUT (and a numbered INPUT) name is "    \
     "the frame number (with a stream on standard input: the first number "     \
     "and the last frame read)"},                                                \
    {OPT_SEQ_SKIP, "skip-existing", 0, NULL,                                     \
     "leave frames whose output exists (resume an interrupted run)"}
#define SEQ_OPTIONS                                                              \
    {OPT_SEQ_PATH, "path", 0, "FILE",                                            \
     "camera path: lines FRAME YAW PITCH ROLL, slerped between keyframes "       \
     "(the orientation of each frame, before --rotate; without --frames its "    \
     "keyframes' whole frames)"},                                                \
    SEQ_RANGE_OPTIONS
#define SEQ_SHUTTER_OPTIONS                                                      \
    {OPT_SEQ_SHUTTER, "shutter", 0, "S",                                         \
     "motion blur: the shutter stays open S frame intervals (0 to 1, default "   \
     "0) while the camera moves along the path"},                                \
    {OPT_SEQ_SHUTTER_AT, "shutter-at", 0, "WHEN",                                \
     "where the open shutter lies around the frame's time t: start (t to t+S, "  \
     "the default), centre (t-S/2 to t+S/2) or end (t-S to t)"}
#define SEQ_MAP_OPTIONS                                                          \
    {OPT_SEQ_MAP, "write-map", 0, "FILE",                                        \
     "also write the mapping as an ST map: a float EXR holding for each output " \
     "pixel the source position in the input file, (x, y) / size with the "      \
     "origin at the bottom left (Nuke's STMap), and A = 1 where it has one"},    \
    {OPT_SEQ_FFMPEG_MAPS, "write-ffmpeg-maps", 0, "PREFIX",                      \
     "also write the mapping as PREFIX_x.pgm and PREFIX_y.pgm, 16-bit source "   \
     "pixel indices for ffmpeg's remap filter (65535 where there is no source)"}

typedef struct seq_opts {
    bool range; /* --frames given */
    int first, last;
    bool skip_existing;
    const char *path; /* --path FILE, or NULL */
    const char *map, *ffmpeg_maps; /* --write-map, --write-ffmpeg-maps */
    double shutter;    /* --shutter S */
    double shutter_at; /* --shutter-at: the opening, S times this before t (0, ½, 1) */
} seq_opts;

/* The camera's orientations while the shutter is open for frame t: R0 at
 * the opening, R1 at the closing (seq_orientation at t − shutter_at·S and
 * S later). False when the camera does not move (no
 * shutter, or no path that turns): then R0 is the frame's orientation. */
bool seq_shutter(const seq_opts *s, const seq_path *p, double t, const double offset[3][3],
                 double R0[3][3], double R1[3][3]);

/* Handles --path, --frames A-B (or a single frame A), --skip-existing,
 * the shutter and the map options; false for other options. Usage errors
 * exit. */
bool seq_handle(seq_opts *s, int id, const char *value);

/* One frame: render frame `frame` into `out` (its name), using `threads`
 * threads; `progress` says whether it may show the per-frame bar. */
typedef wp_status (*seq_frame_fn)(void *ctx, int frame, const char *out,
                                  int threads, bool progress, wp_error *err);

/* Standard input is a stream of frames (wp_stream) when INPUT is "-" and
 * OUTPUT is "-" or there is no camera path (with one, standard input is
 * the still world the path looks at): every image read is a frame,
 * numbered from the --frames start (0), in order, two in flight (one
 * read while the one before is converted and written; each with every
 * thread; --threads 1: one at a time), until the stream ends or the
 * --frames end is passed. Several frames need an OUTPUT with a number, or "-". */
bool seq_is_stream(const seq_opts *s, const char *in, const char *out);

/* Runs the frames first … last (the --frames range, else the path's
 * keyframes, else the single frame 0) of `out_pattern`: refuses several
 * frames into a name without a number, skips frames whose output exists
 * with --skip-existing, stops before starting when an input frame of
 * `in_pattern` (a name with a number; may be NULL) is missing, naming
 * it, and runs the rest in parallel (frames on worker threads, the
 * threads left over inside each frame) with a bar of frames done, rate
 * and time left. Returns the exit status; the first failure's message is
 * printed, and frames already written stay (a rerun with --skip-existing
 * resumes). */
int seq_run(cli_opts *o, const seq_opts *s, const seq_path *path,
            const char *in_pattern, const char *out_pattern, seq_frame_fn fn,
            void *ctx);

/* The whole run of a frame tool after parsing: reads the camera path
 * (--path) into *path, loads the input once into *still when INPUT has no
 * frame number (else each frame loads its own with seq_input_load), runs
 * the frames (seq_run) and frees all. Returns the exit status. */
int seq_main(cli_opts *o, const seq_opts *s, seq_path *path, seq_input *still,
             seq_frame_fn fn);

/* The end of a frame: writes out[] (count images) to `outp` when st is
 * WP_OK, destroys them, and frees the frame's input *cur unless it is the
 * one loaded once (*still). Returns st, or the write's status. */
wp_status seq_frame_done(const cli_opts *o, wp_status st, const char *outp,
                         wp_image *out[6], int count, seq_input *cur,
                         const seq_input *still, wp_error *err);

/* The maps of a conversion (--write-map, --write-ffmpeg-maps) when asked
 * for: the source position of every pixel of dst (in out_layout, rotated
 * as ro says) in the input file of `size` that was identified as `kind`,
 * found by the engine itself from an input holding its own positions.
 * The names may hold a frame number: frame's maps (frames with the same
 * unnumbered names write the same file, each complete). */
wp_status seq_write_maps(const cli_opts *o, const seq_opts *s, const wp_envmap_kind *kind,
                         const int size[2], const wp_proj *dst, const wp_layout *out_layout,
                         const wp_resample_options *ro, int frame, wp_error *err);

/* A conversion tool's whole run (latlong2cube, cube2latlong): one file, a
 * numbered sequence (seq_run) or a stream, each frame read, converted as
 * cli_conversion says and written; the maps once, from the first frame.
 * Returns the exit status. */
int seq_convert(cli_opts *o, const seq_opts *s, const cli_conversion *c);

#endif
