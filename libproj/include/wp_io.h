/* wp_io.h — reading and writing image files. OpenEXR, PNG and JPEG are
 * read and written directly (the OpenEXR library, libpng and zlib,
 * libjpeg, with the results OpenImageIO gives); every other format goes
 * through OpenImageIO, in a module loaded on first use (worldproj-oiio.so, found
 * through $WORLDPROJ_OIIO_MODULE, beside the program or library, or in
 * the installed module directory; WP_ERR_CONFIG when it cannot be
 * loaded). The implementation stops every C++ exception at this boundary.
 *
 * "-" names standard input or output: input is read whole (with a size
 * bound) into memory, its format sniffed from its bytes; output is encoded
 * into memory and written only once encoding has succeeded. Files are
 * written to a unique temporary name in the target's directory, flushed,
 * and renamed over the target only when complete, so a failure never
 * leaves a partial or damaged file. Every write is checked (a writer of
 * OpenImageIO's that ignores failures writes through a descriptor that
 * does not, or its file is read back), so a full disk is WP_ERR_IO.
 *
 * What an output name may be, as a shell redirection sees it: a new or
 * existing regular file (replaced, keeping its mode, and its owner where
 * the caller may give it; refused when the caller may not write it); a
 * symbolic link (followed: its final target is replaced, the link stays);
 * a FIFO or a character device (written to as a stream, like standard
 * output, in the format its name or the options say, else EXR).
 * Directories, block devices and sockets are refused (WP_ERR_CANTCREATE).
 *
 * Metadata: the EXR `envmap` attribute maps to "envmap" = "latlong" |
 * "cube"; attributes named "worldproj:*" are carried as strings both ways,
 * in every format that has room for text (wp_io_holds_tags says which);
 * a panorama's GPano XMP (JPEG, PNG, TIFF) is written from "envmap" and
 * the image's size, and read as "GPano:<field>" attributes.
 * The file's pixel type is recorded in img->type, its colour space (as
 * OpenImageIO reports it, "sRGB" for 8-bit JPEG and PNG, "linear" for
 * float formats) in img->colorspace.
 */
#ifndef WP_IO_H
#define WP_IO_H

#include <stdbool.h>

#include "wp_image.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Limits checked against a file's header before any pixel memory is
 * allocated (a bad header gives WP_ERR_DATA). A header claiming far more
 * pixels than its codec could store in the file's bytes is refused too. */
typedef struct wp_read_options {
    unsigned long long max_pixels; /* width × height bound (0: 2^31) */
    size_t max_stdin_bytes;        /* bound on "-" input (0: 4 GiB) */
    int max_side;                  /* width and height bound (0: 2^20) */
    int max_channels;              /* channel bound (0: WP_MAX_CHANNELS) */
    /* Optional (NULL: none): colour converted as samples are decoded, so
     * that no pass over the whole float image is needed afterwards. The
     * built-in PNG and JPEG readers, decoding 8- or 16-bit samples without
     * alpha, call it once with the image they are about to fill (size,
     * channels, type and colour space set; no pixels yet). It returns a
     * table as wp_color_code_table fills it (code k's R, G, B at 3k …
     * 3k+2), valid until the read returns, and sets *space to the colour
     * space of its values, which the image then gets; or NULL, and the
     * samples are code / (codes − 1) in the file's colour space. */
    const float *(*decode_table)(void *user, const wp_image *img, const char **space);
    void *decode_user;
} wp_read_options;

void wp_read_options_init(wp_read_options *opt);

/* Reads the first subimage, top mip level, all channels. Missing or
 * unreadable files give WP_ERR_NOINPUT, damaged ones WP_ERR_DATA; the
 * message starts with the path ("<stdin>" for "-"). */
wp_status wp_image_read(wp_image **out, const char *path,
                        const wp_read_options *opt, wp_error *err);

/* Reads an image file held in memory (size bytes at data), its format
 * sniffed from its magic number, with the same checks as wp_image_read;
 * messages start with name ("<memory>" if NULL). */
wp_status wp_image_read_memory(wp_image **out, const void *data, size_t size,
                               const char *name, const wp_read_options *opt,
                               wp_error *err);

/* Outputs written together: files written with a set in their options
 * stay under their temporary names, complete and flushed, until
 * wp_output_set_commit renames them all (in the order written); destroy
 * removes those not committed. Streams (standard output, FIFOs) are
 * written at once. So a failure on the third of six faces replaces none. */
typedef struct wp_output_set wp_output_set;
/* A stream of images on a file descriptor: PNG, OpenEXR (scanline, one
 * part), PGM/PPM and PFM files one after another, as ffmpeg's image2pipe
 * writes and reads them. Each read takes exactly one image's bytes (the
 * next stays in the descriptor for the next read) and decodes them as
 * wp_image_read_memory does; memory is that of one image. Any other
 * format is read to the end of the stream as one image. The descriptor
 * is the caller's: close does not close it. */
typedef struct wp_stream wp_stream;

wp_status wp_stream_open(wp_stream **out, int fd, const char *name, wp_error *err);
void wp_stream_close(wp_stream *s);
/* True at the end of the stream (blocks for the next byte, which the next
 * read gets). A read error is left for the next read to report. */
bool wp_stream_end(wp_stream *s);
/* The next image; *out NULL (WP_OK) at the end of the stream. Messages
 * start "NAME: frame N:" (frames counted from 0); max_stdin_bytes bounds
 * a frame. */
wp_status wp_stream_read(wp_stream *s, wp_image **out, const wp_read_options *opt,
                         wp_error *err);
/* Images read (or tried) so far. */
int wp_stream_count(const wp_stream *s);
/* Frames on several threads, in order (tools' stream pipeline): the
 * calling thread takes turn k (0, 1, … in the stream's order; NULL: none).
 * wait_read blocks until turn k − 1's read is done (false: an earlier
 * turn failed, do not read); wp_stream_read waits so itself and ends the
 * turn's read, read_done ends it where the frame read nothing. A write
 * to standard output (wp_image_write "-") waits until turn k − 1 is done
 * and is refused (WP_ERR_IO) after a failed turn. turn_done ends the
 * thread's turn, after the previous one, failed or not. */
void wp_stream_turn(wp_stream *s, long k);
bool wp_stream_wait_read(wp_stream *s);
void wp_stream_read_done(wp_stream *s);
void wp_stream_turn_done(wp_stream *s, bool failed);

typedef struct wp_write_options {
    wp_pixeltype type;       /* UNKNOWN: follow img->type (float if unknown too) */
    const char *format;      /* for "-" or to override the extension ("exr", "png", ...); NULL: from the name, EXR for "-" */
    const char *compression; /* EXR: "none", "rle", "zips", "zip", "piz", "pxr24", "b44", "b44a", "dwaa", "dwab" (another is WP_ERR_USAGE); NULL: "piz" (files), "none" (pipes) */
    bool allow_terminal;     /* false: refuse to write binary to a terminal */
    /* Called with the name of each temporary file, exists true as soon as
     * it exists and false once it has been renamed or removed, so that a
     * tool's signal handler can remove it (NULL: no calls). Several may
     * exist at once (a set, threads). */
    void (*temp_file)(void *user, const char *name, bool exists);
    void *temp_user;
    int threads; /* encoding threads where the writer is threaded (PNG); 0: one per core */
    wp_output_set *set; /* NULL: each file renamed when complete */
} wp_write_options;

void wp_write_options_init(wp_write_options *opt);

/* Writes img (float samples, converted to opt->type; values outside the
 * type's range are clamped to its largest finite value). Returns
 * WP_ERR_CANTCREATE when the output cannot be created (no directory,
 * permissions, a directory or device named, a terminal), WP_ERR_IO when
 * writing fails part way (disk full, broken pipe). */
wp_status wp_image_write(const wp_image *img, const char *path,
                         const wp_write_options *opt, wp_error *err);

/* Writes levels[0 … n−1] (each half the size of the one before, rounded
 * down). KTX 2.0 (.ktx2), KTX 1.1 (.ktx) and DDS (.dds) textures hold
 * exactly those levels: a cube when the levels are N × 6N strips in the
 * layout wp_io_cube_layout names ("1x6", KTX's face order and
 * orientation, with the metadata wp_layout_to_meta gives), else a 2D
 * texture; RGBA half, or float for opt->type float, or RGB9E5 for
 * opt->compression "rgb9e5". Other formats: one tiled (64 × 64),
 * mip-mapped file (EXR, TIFF), as
 * OpenImageIO's texture system reads them. OpenEXR's mip-maps go down to
 * 1 × 1: levels past the n given are 2 × 2 box reductions of the last.
 * When levels[0] has "envmap" = "cube" (an N × 6N strip) the file gets the
 * `envmap` cube attribute ("textureformat" "CubeFace Environment") and an
 * N × N display window. Written to a temporary name and renamed when
 * complete; to "-" or another stream through a file in $TMPDIR that has
 * no name (a tiled file is written by seeking), copied once complete. */
wp_status wp_image_write_mipmap(wp_image *const levels[], int n, const char *path,
                                const wp_write_options *opt, wp_error *err);

wp_status wp_output_set_create(wp_output_set **out, wp_error *err);
/* Renames every file of the set over its target, all or none: each
 * existing target is first hard-linked aside, and when a rename fails
 * the ones done are undone, so every target is as it was (WP_ERR_IO, the
 * message names the file). */
wp_status wp_output_set_commit(wp_output_set *set, wp_error *err);
/* Removes the files not committed and frees the set (NULL: nothing). */
void wp_output_set_destroy(wp_output_set *set);

/* The checks a write would make before it writes, made before any work:
 * what the name is (see above: a missing directory, a directory, a file
 * the caller may not write, a terminal for "-"), and for an image
 * (image true) whether its format can be written. WP_ERR_CANTCREATE with
 * the reason. Nothing is created or opened. */
wp_status wp_output_check(const char *path, bool image, const wp_write_options *opt,
                          wp_error *err);

/* Writes size bytes (a text file beside an image) to path by the same
 * rules as an image: "-", a stream, or a temporary file renamed when
 * complete (with opt->set, when the set is committed). */
wp_status wp_output_write_bytes(const void *data, size_t size, const char *path,
                                const wp_write_options *opt, wp_error *err);

/* False when the format of this name (or `format`) cannot hold alpha
 * (JPEG, Radiance HDR, PNM): the caller decides what to write instead. */
bool wp_io_holds_alpha(const char *path, const char *format);

/* False when the format of this name (or `format`) keeps no tags ("envmap",
 * "worldproj:*"): PPM/PFM, DDS, BMP and the other formats OpenImageIO
 * writes without text metadata. EXR (attributes), PNG (text chunks), JPEG
 * and TIFF (XMP), KTX (key/values) and Radiance HDR (header lines) keep
 * them, and JPEG, PNG and TIFF a panorama's GPano XMP. */
bool wp_io_holds_tags(const char *path, const char *format);

/* The pixel type a file of this name (or of `format`, if not NULL) will
 * hold when `requested` is asked for: the nearest the format allows
 * (uint8 for JPEG, float for Radiance HDR, half for integers in EXR, ...).
 * UNKNOWN requested means float. */
wp_pixeltype wp_io_output_type(const char *path, const char *format,
                               wp_pixeltype requested);

/* The cube layout a cube written to this file must be in ("1x6" for
 * KTX and DDS textures, whose faces are fixed by their formats), or NULL
 * when any layout can be written. */
const char *wp_io_cube_layout(const char *path, const char *format);

/* True if files with this name's extension can be written (all but EXR
 * PNG and JPEG ask the OpenImageIO module, loading it). */
bool wp_io_can_write(const char *path);

#ifdef __cplusplus
}
#endif
#endif
