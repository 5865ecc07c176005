/* io_private.h — private to the I/O module (io.cpp, io_common.c, the
 * codecs and the loadable OpenImageIO backend io_oiio.cpp); not installed.
 *
 * The OpenImageIO backend is a separate shared object, loaded with dlopen
 * the first time a format that the built-in codecs do not handle is read
 * or written: linking OpenImageIO (and the hundreds of libraries it
 * brings) into every program made each start-up cost 0.4 s of dynamic
 * loading. The module exports one symbol, wp__oiio_module, returning the
 * table below; the table's abi field must equal WP__OIIO_ABI, so that a
 * module from another build is refused rather than called wrongly.
 */
#ifndef WP_IO_PRIVATE_H
#define WP_IO_PRIVATE_H

#include <pthread.h>
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "core/pages.h"
#include "wp_io.h"

#ifdef __cplusplus
extern "C" {
#endif

#define WP__OIIO_ABI 2
#define WP__OIIO_MODULE_SYMBOL "wp__oiio_module"

typedef struct wp__oiio_api {
    int abi; /* WP__OIIO_ABI */
    /* Reads the first subimage of size bytes at data in format (an
     * OpenImageIO format name, sniffed from the bytes), with the header
     * checks of wp__io_check_header; sized (if not NULL) is called with
     * the header's size once it has passed them, before the pixels are
     * allocated. Called through wp__oiio_read_child. */
    wp_status (*read)(wp_image **out, const unsigned char *data, size_t size,
                      const char *format, const wp_read_options *opt,
                      void (*sized)(void *user, int width, int height, int channels),
                      void *user, const char *name, wp_error *err);
    /* Encodes img in the format named by what (a format or a file name):
     * into memory and then to fd when the format's writer can, else by
     * name into tname (NULL for a pipe, where that is an error). */
    wp_status (*encode)(const wp_image *img, const char *what,
                        const wp_write_options *opt, bool pipe, int fd,
                        const char *tname, const char *name, wp_error *err);
    /* Writes levels[0 … n−1] (down to 1 × 1) as a tiled mip-map to tname. */
    wp_status (*write_mipmap)(wp_image *const levels[], size_t n, const char *what,
                              const char *tname, const wp_write_options *opt,
                              const char *name, wp_error *err);
    /* UNKNOWN when OpenImageIO cannot write what. */
    wp_pixeltype (*output_type)(const char *what, wp_pixeltype requested);
    /* False when the format named by what has no alpha (Radiance HDR). */
    bool (*holds_alpha)(const char *what);
} wp__oiio_api;

/* The loaded module's table, or NULL with a message naming the module
 * file(s) tried in err (status WP_ERR_CONFIG), prefixed by name. The
 * module is found through $WORLDPROJ_OIIO_MODULE (a file), beside the
 * running program or in the build tree's libproj/ next to it, and in the
 * installed module directory. */
const wp__oiio_api *wp__oiio(const char *name, wp_error *err);

/* Reads size bytes at data in format (an OpenImageIO format name) with
 * api's read in a child process limited in memory, time and descriptors
 * (io_child.c): the child's crash, hang or exhaustion is WP_ERR_DATA
 * naming the file. */
wp_status wp__oiio_read_child(wp_image **out, const wp__oiio_api *api,
                              const unsigned char *data, size_t size, const char *format,
                              const wp_read_options *opt, const char *name, wp_error *err);

/* OpenEXR, read and written directly (io_exr.cpp). Reading takes the whole
 * file in memory; writing goes to fd (a file, seekable) or, for a pipe,
 * into memory and then to fd once complete. */
wp_status wp__exr_read(wp_image **out, const unsigned char *data, size_t size,
                       const wp_read_options *opt, const char *name, wp_error *err);
wp_status wp__exr_write(const wp_image *img, const wp_write_options *opt, bool pipe,
                        int fd, const char *name, wp_error *err);
/* levels[0 … n−1] down to 1 × 1, tiled 64 × 64, to a file. */
wp_status wp__exr_write_mipmap(wp_image *const levels[], size_t n,
                               const wp_write_options *opt, int fd, const char *name,
                               wp_error *err);
/* The pixel type an EXR gets for a requested one: half or float. */
wp_pixeltype wp__exr_type(wp_pixeltype want);

/* JPEG, read and written directly (io_jpeg.c) with the module's results:
 * reading takes the whole file in memory and hands what it does not
 * decode (CMYK, 12-bit) to the module; writing goes to fd as it is
 * encoded or, for a pipe, into memory and then to fd once complete. */
wp_status wp__jpeg_read(wp_image **out, const unsigned char *data, size_t size,
                        const wp_read_options *opt, const char *name, wp_error *err);
wp_status wp__jpeg_write(const wp_image *img, const wp_write_options *opt, bool pipe,
                         int fd, const char *name, wp_error *err);

/* TIFF, read directly (io_tiff.c) with the module's results: what it
 * does not decode (palette, YCbCr, CMYK, other depths) goes to the
 * module. Reading takes the whole file in memory. */
wp_status wp__tiff_read(wp_image **out, const unsigned char *data, size_t size,
                        const wp_read_options *opt, const char *name, wp_error *err);

/* PNG, read and written directly (io_png.c), giving what the module
 * gives. Reading takes the whole file in memory; writing encodes
 * everything (in parallel: threads 0 means one per online core) before
 * writing the bytes to fd, a file or a pipe. */
wp_status wp__png_read(wp_image **out, const unsigned char *data, size_t size,
                       const wp_read_options *opt, const char *name, wp_error *err);
wp_status wp__png_write(const wp_image *img, const wp_write_options *opt, int fd,
                        int threads, const char *name, wp_error *err);
/* The pixel type a PNG gets for a requested one: uint8 or uint16. */
wp_pixeltype wp__png_type(wp_pixeltype want);

/* GPU textures: KTX 2.0 and 1.1 (io_ktx.c) and DDS (io_dds.c), written
 * and read directly. A texture is a cube (each level an N × 6N strip in
 * the 1x6 layout: KTX's face order and orientation, metadata saying so) or
 * a 2D image; its texels RGBA half, RGBA float or RGB9E5. */
typedef enum wp__gpu_format { WP__GPU_RGBA16F, WP__GPU_RGBA32F, WP__GPU_RGB9E5 } wp__gpu_format;

typedef struct wp__gpu_texture {
    int faces;          /* 6 (cube) or 1 */
    int width, height;  /* one face of level 0 */
    size_t levels;
    wp__gpu_format format;
} wp__gpu_texture;

/* The texture levels[0 … n−1] make (each half the one before, rounded
 * down, at least 1), its format from opt (type float: RGBA32F, else
 * RGBA16F; compression "rgb9e5"); WP_ERR_USAGE for a cube in another
 * layout than 1x6, levels of the wrong size or another compression. */
wp_status wp__gpu_plan(const wp_image *const levels[], size_t n, const wp_write_options *opt,
                       wp__gpu_texture *t, const char *name, wp_error *err);
size_t wp__gpu_texel_bytes(wp__gpu_format f);
/* One face of a level: its size, its bytes (tightly packed rows). */
void wp__gpu_level_size(const wp__gpu_texture *t, size_t level, int *w, int *h);
size_t wp__gpu_face_bytes(const wp__gpu_texture *t, size_t level);
/* Face `face` of level image img, packed into dst. */
void wp__gpu_pack(const wp__gpu_texture *t, const wp_image *img, int face, unsigned char *dst);
/* A level read back: faces face_stride bytes apart at src, into a new
 * image (a 1x6 cube with its metadata, or 2D). */
wp_status wp__gpu_unpack(const wp__gpu_texture *t, size_t level, const unsigned char *src,
                         size_t face_stride, wp_image **out, const char *name, wp_error *err);

/* levels[0 … n−1] as exactly those levels, to fd (encoded in memory first). */
wp_status wp__ktx2_write(const wp_image *const levels[], size_t n, const wp_write_options *opt,
                         int fd, const char *name, wp_error *err);
wp_status wp__ktx1_write(const wp_image *const levels[], size_t n, const wp_write_options *opt,
                         int fd, const char *name, wp_error *err);
wp_status wp__dds_write(const wp_image *const levels[], size_t n, const wp_write_options *opt,
                        int fd, const char *name, wp_error *err);
/* Level `level` of a KTX (1.1 or 2.0) or DDS file of the formats written
 * here; the plain readers read level 0. */
wp_status wp__ktx_read_level(wp_image **out, const unsigned char *data, size_t size,
                             size_t level, const wp_read_options *opt, const char *name,
                             wp_error *err);
wp_status wp__ktx_read(wp_image **out, const unsigned char *data, size_t size,
                       const wp_read_options *opt, const char *name, wp_error *err);
wp_status wp__dds_read_level(wp_image **out, const unsigned char *data, size_t size,
                             size_t level, const wp_read_options *opt, const char *name,
                             wp_error *err);
wp_status wp__dds_read(wp_image **out, const unsigned char *data, size_t size,
                       const wp_read_options *opt, const char *name, wp_error *err);
/* True for a DDS file wp__dds_read reads (the others go to the module). */
bool wp__dds_is_ours(const unsigned char *data, size_t size);

/* Little-endian fields. */
static inline void wp__put16(unsigned char *p, uint32_t v)
{
    p[0] = (unsigned char)v;
    p[1] = (unsigned char)(v >> 8);
}
static inline void wp__put32(unsigned char *p, uint32_t v)
{
    wp__put16(p, v & 0xffff);
    wp__put16(p + 2, v >> 16);
}
static inline void wp__put64(unsigned char *p, uint64_t v)
{
    wp__put32(p, (uint32_t)v);
    wp__put32(p + 4, (uint32_t)(v >> 32));
}
static inline uint32_t wp__get32(const unsigned char *p)
{
    return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}
static inline uint64_t wp__get64(const unsigned char *p)
{
    return wp__get32(p) | (uint64_t)wp__get32(p + 4) << 32;
}
/* PGM/PPM (P5, P6) and PFM (Pf, PF), read and written directly
 * (io_pnm.c). The header's fields, the first sample at data_at. */
typedef struct wp__pnm_header {
    bool pfm, little;
    int channels, width, height;
    double max; /* largest code, or |scale| for PFM */
    size_t data_at;
} wp__pnm_header;
/* Parses the header at the start of n bytes: 0 when complete, 1 when
 * the bytes end inside what may be a header, −1 when it is none. */
int wp__pnm_parse(const unsigned char *b, size_t n, wp__pnm_header *h);
/* Bytes of one sample: 1, 2 (16-bit) or 4 (PFM). */
size_t wp__pnm_sample_bytes(const wp__pnm_header *h);
wp_status wp__pnm_read(wp_image **out, const unsigned char *data, size_t size,
                       const wp_read_options *opt, const char *name, wp_error *err);
/* PFM when pfm, else PGM/PPM of 8 or 16 bits (wp__pnm_type). */
wp_status wp__pnm_write(const wp_image *img, const wp_write_options *opt, bool pfm, int fd,
                        const char *name, wp_error *err);
wp_pixeltype wp__pnm_type(wp_pixeltype want);

/* Whether the first n bytes of an input are a format of the allow-list
 * (io.cpp), and the refusal that names the formats read (WP_ERR_DATA). */
bool wp__io_allowed(const unsigned char *b, size_t n);
/* Turns of frames in flight (turns.c, for wp_stream's): reads done up
 * to read_next − 1, turns done up to done_next − 1, turns after
 * cancel_at cancelled. take gives the calling thread turn k of s (NULL:
 * none); the others act for the thread's turn, and do nothing for a
 * thread without one of s. wp__turn_write (io.cpp, before writing to
 * standard output) waits for the turns before the thread's to be done,
 * false when its turn is cancelled. */
typedef struct wp__turns {
    pthread_mutex_t lock;
    pthread_cond_t moved;
    long read_next, done_next, cancel_at;
} wp__turns;
void wp__turns_init(wp__turns *s);
void wp__turns_destroy(wp__turns *s);
void wp__turn_take(wp__turns *s, long k);
bool wp__turn_wait_read(wp__turns *s);
void wp__turn_read_done(wp__turns *s, bool failed); /* failed: cancels the later turns, waits for the earlier */
void wp__turn_done(wp__turns *s, bool failed);
bool wp__turn_write(void);
wp_status wp__io_not_allowed(const char *name, wp_error *err);

/* Header checks made before any pixel memory is allocated: size, depth,
 * channel count against opt's limits, and (when file_bytes is known) a
 * claimed pixel count beyond max_per_byte pixels a byte of file, tiled
 * files included (each tile is compressed as a strip is). */
wp_status wp__io_check_header(int width, int height, int depth, int channels,
                              double max_per_byte,
                              unsigned long long file_bytes,
                              const wp_read_options *opt, const char *name,
                              wp_error *err);

/* OpenImageIO's colour space names (oiio:ColorSpace) to ours and back:
 * the linear ones are "linear" here and "Linear" there, our "gamma22" is
 * its "GammaCorrected2.2"; any other name passes through. An empty name
 * read is "sRGB" for integer samples (type uint8 or uint16), else
 * "linear". from writes into dst (n bytes); to returns a name. */
void wp__colorspace_from_oiio(char *dst, size_t n, const char *cs, wp_pixeltype type);
const char *wp__colorspace_to_oiio(const char *cs);

/* n samples clamped into dst: NaN becomes 0, the rest within ±lim. */
void wp__clamp_finite(float *dst, const float *src, size_t n, float lim);

/* A growable byte buffer (free(data) releases it). It grows with
 * realloc, which moves large blocks by remapping their pages rather than
 * copying them (a pipe's whole image passes through one). */
typedef struct wp__bytes {
    unsigned char *data;
    size_t size, cap;
} wp__bytes;

/* Room for at least `need` bytes (growing geometrically); -1 when memory
 * is exhausted. */
int wp__bytes_reserve(wp__bytes *b, size_t need);

/* Writes all of buf to fd, retrying short writes; -1 with errno set. */
int wp__write_all(int fd, const void *buf, size_t n);

/* Writes all of buf to fd or records the failure ("NAME: write failed:
 * ...", WP_ERR_IO, err->sys_errno set, so that a tool can end quietly on
 * EPIPE). */
wp_status wp__write_bytes(int fd, const void *buf, size_t n, const char *name,
                          wp_error *err);

/* Records a write failure of errno value e as wp__write_bytes does. */
wp_status wp__write_failed(wp_error *err, const char *name, int e);

/* The mode a newly created file gets: 0666 less the umask. */
unsigned wp__new_file_mode(void);

/* XMP packets (xmp.c), shared by the formats that carry them. */
#define WP__XMP_NS "urn:worldproj:xmp:1.0/"
/* JPEG's APP1 segment of an XMP packet opens with this (29 bytes with its NUL). */
#define WP__XMP_JPEG_HEADER "http://ns.adobe.com/xap/1.0/"
/* The packet for img: GPano for a latlong ("envmap" = "latlong", a whole
 * panorama of the image's size) and, with tags, "envmap" and every
 * "worldproj:*" attribute in worldproj's namespace. *out (malloc'd, NUL
 * terminated, *len bytes) is NULL when there is nothing to say. */
wp_status wp__xmp_make(const wp_image *img, bool tags, char **out, size_t *len,
                       wp_error *err);
/* Adds a packet's GPano fields ("GPano:<field>"), worldproj's
 * ("worldproj:*", "envmap") to meta; everything else is ignored, and
 * damaged markup ends the scan with what came before it. */
wp_status wp__xmp_read(const char *xml, size_t len, wp_meta *meta, wp_error *err);
/* The XMP packet (tag 700) in the first directory of a classic TIFF
 * file's n bytes at d: false when there is none. */
bool wp__tiff_xmp(const unsigned char *d, size_t n, const char **xml, size_t *len);
/* Sets (or replaces) tag 700 of the first directory of the classic TIFF
 * file open read-write as fd. */
wp_status wp__tiff_set_xmp(int fd, const char *xml, size_t len, const char *name,
                           wp_error *err);
/* A Radiance HDR file's n bytes at in with meta's tags added to its
 * header as lines "worldproj:NAME=VALUE" (*out malloc'd); and those lines
 * of a file's header read back into meta. */
wp_status wp__hdr_add_tags(const wp_meta *meta, const unsigned char *in, size_t n,
                           unsigned char **out, size_t *out_len, wp_error *err);
wp_status wp__hdr_read_tags(const unsigned char *d, size_t n, wp_meta *meta, wp_error *err);

#ifdef __cplusplus
}

#include <exception>
#include <new>

/* Runs f, turning any C++ exception into a status at the C boundary. */
template <class F> wp_status wp__guarded(const char *name, wp_error *err, F f)
{
    try {
        return f();
    } catch (const std::bad_alloc &) {
        return wp_error_set(err, WP_ERR_INTERNAL, "%s: out of memory", name);
    } catch (const std::exception &e) {
        return wp_error_set(err, WP_ERR_INTERNAL, "%s: %s", name, e.what());
    } catch (...) {
        return wp_error_set(err, WP_ERR_INTERNAL, "%s: unknown exception", name);
    }
}
#endif
#endif
