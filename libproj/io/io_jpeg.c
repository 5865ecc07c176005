/* io_jpeg.c — JPEG read and written directly with libjpeg (libjpeg-turbo's
 * classic API), without the OpenImageIO module: loading that module cost
 * each process about 0.3 s and 120 MB before a JPEG pixel was decoded.
 *
 * The result is the one the module gives, bit for bit (tests/test_jpeg.c
 * compares them): libjpeg's default decoding (islow DCT, fancy
 * upsampling), gray as one channel "Y", YCbCr and RGB files as R, G, B,
 * every sample v · (1/255) in float, type uint8, colour space "sRGB", and
 * the metadata of the first XMP packet (GPano, `envmap` and `worldproj:`
 * attributes: xmp.c), found by walking the segments before the first
 * scan in the file's bytes (the EXIF orientation is photo.c's business).
 * What the module reads that
 * this file does not (CMYK and YCCK, 12-bit samples, unusual component
 * sets) is handed to it.
 *
 * Hostile input: the frame header is checked (wp__io_check_header, with
 * the module's bound for JPEG) before libjpeg allocates for the image,
 * which for a progressive file means the whole coefficient array. libjpeg
 * stops on an error through error_exit, which here jumps back to the
 * reader with libjpeg's message; it prints nothing. A warning (corrupt or
 * missing entropy data, which libjpeg would paper over with grey) fails
 * the read as it does in the module: a damaged image is not an image.
 * No marker is saved, so a file full of them costs no memory.
 *
 * Writing follows OpenImageIO 2.4's JPEG writer byte for byte: quality
 * 98 (N for a compression option "jpeg:N"), 4:2:0 chroma, a JFIF header
 * and the small Exif block it writes (colour space 1 for sRGB), samples
 * clamped to [0, 1] (NaN as 0) and rounded, alpha dropped, one row at a
 * time from the float image; then, for an image with metadata, an APP1
 * segment holding its XMP packet (GPano for a panorama, worldproj's tags),
 * which OpenImageIO's writer does not write. A file is written as it is encoded; a pipe
 * gets the bytes once complete.
 */
#include "io/io_private.h"

#include <errno.h>
#include <math.h>
#include <setjmp.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include <jerror.h>
#include <jpeglib.h>

/* io_oiio.cpp's max_pixels_per_byte for JPEG: baseline and progressive
 * JPEG spend at least a bit per 8 × 8 block, so even a constant image
 * stays well under 10^4 pixels a byte. */
#define JPEG_MAX_PIXELS_PER_BYTE 1e4

/* OpenImageIO 2.4's JPEG quality, unless the compression option says
 * "jpeg:N". */
#define JPEG_QUALITY 98

/* ---- libjpeg's errors, quietly ---------------------------------------- */

typedef struct quiet_err {
    struct jpeg_error_mgr mgr;
    jmp_buf jump;
    int write_errno;           /* a failed write by the destination */
    char msg[JMSG_LENGTH_MAX]; /* the error, or the first warning */
} quiet_err;

static void on_error(j_common_ptr c)
{
    quiet_err *q = (quiet_err *)c->err;
    c->err->format_message(c, q->msg);
    longjmp(q->jump, 1);
}

/* Warnings (level < 0) are counted and the first kept; trace messages
 * are dropped. Nothing reaches standard error. */
static void on_message(j_common_ptr c, int level)
{
    quiet_err *q = (quiet_err *)c->err;
    if (level < 0 && q->mgr.num_warnings++ == 0)
        c->err->format_message(c, q->msg);
}

static void no_output(j_common_ptr c)
{
    (void)c;
}

static struct jpeg_error_mgr *quiet_errors(quiet_err *q)
{
    jpeg_std_error(&q->mgr);
    q->mgr.error_exit = on_error;
    q->mgr.emit_message = on_message;
    q->mgr.output_message = no_output;
    q->write_errno = 0;
    q->msg[0] = '\0';
    return &q->mgr;
}

/* ---- reading ---------------------------------------------------------- */

/* A progressive file has about ten scans; each scan costs a pass over the
 * whole coefficient array, so a 250 KB file of 20,000 scans cost 45 s.
 * 500 is the bound libjpeg-turbo's documentation calls reasonable
 * (TJPARAM_SCANLIMIT; djpeg -maxscans). */
#define JPEG_MAX_SCANS 500

static void count_scans(j_common_ptr c)
{
    j_decompress_ptr ci = (j_decompress_ptr)c;
    if (ci->input_scan_number > JPEG_MAX_SCANS) {
        quiet_err *q = (quiet_err *)c->err;
        snprintf(q->msg, sizeof q->msg, "more than %d scans", JPEG_MAX_SCANS);
        longjmp(q->jump, 1);
    }
}

/* What the module reads and this file does not: colour spaces other than
 * gray and YCbCr/RGB, and 12-bit samples (libjpeg refuses those in the
 * header, before allocating). */
static bool module_reads(const quiet_err *q, const struct jpeg_decompress_struct *ci,
                         bool header_read)
{
    if (!header_read)
        return q->mgr.msg_code == JERR_BAD_PRECISION;
    bool gray = ci->jpeg_color_space == JCS_GRAYSCALE && ci->num_components == 1;
    bool rgb = (ci->jpeg_color_space == JCS_YCbCr || ci->jpeg_color_space == JCS_RGB) &&
               ci->num_components == 3;
    return !gray && !rgb;
}

static bool find_xmp(const unsigned char *d, size_t n, const char **xml, size_t *len);

/* The module's pixels, and the XMP packet read here as for the files this
 * file decodes (OpenImageIO keeps only the XMP properties it knows, not
 * GPano's or worldproj's). */
static wp_status read_with_module(wp_image **out, const unsigned char *data, size_t size,
                                  const wp_read_options *opt, const char *name, wp_error *err)
{
    const wp__oiio_api *oiio = wp__oiio(name, err);
    if (!oiio)
        return WP_ERR_CONFIG;
    wp_status s = wp__oiio_read_child(out, oiio, data, size, "jpeg", opt, name, err);
    const char *xml;
    size_t xl;
    if (s == WP_OK && find_xmp(data, size, &xml, &xl) &&
        (s = wp__xmp_read(xml, xl, &(*out)->meta, err)) != WP_OK) {
        wp_error_prefix(err, name);
        wp_image_destroy(*out);
        *out = NULL;
    }
    return s;
}

/* A progressive (or other multi-scan) file is decoded whole into libjpeg's
 * coefficient arrays, which it zeroes row by row during the first scan:
 * tens of megabytes of fresh 4 KiB pages, a page fault each, on the
 * serial path (on a virtual machine the faults cost more than the
 * zeroing). The arrays are found through the memory manager's public
 * methods (each is one block of rows, libjpeg's alloc_barray, under its 1
 * GB chunk) and marked for transparent huge pages as image.c marks
 * images, before the first scan touches them. */
typedef struct coef_arrays {
    jvirt_barray_ptr (*request)(j_common_ptr, int, boolean, JDIMENSION, JDIMENSION,
                                JDIMENSION);
    void (*realize)(j_common_ptr);
    int n;
    jvirt_barray_ptr array[MAX_COMPONENTS];
    size_t bytes[MAX_COMPONENTS];
} coef_arrays;

static jvirt_barray_ptr request_barray(j_common_ptr c, int pool, boolean pre_zero,
                                       JDIMENSION blocksperrow, JDIMENSION rows,
                                       JDIMENSION maxaccess)
{
    coef_arrays *ca = c->client_data;
    jvirt_barray_ptr a = ca->request(c, pool, pre_zero, blocksperrow, rows, maxaccess);
    if (pre_zero && ca->n < MAX_COMPONENTS) { /* (reading row 0 of another would fail) */
        ca->array[ca->n] = a;
        ca->bytes[ca->n++] = (size_t)blocksperrow * rows * sizeof(JBLOCK);
    }
    return a;
}

static void realize_arrays(j_common_ptr c)
{
    coef_arrays *ca = c->client_data;
    ca->realize(c);
    for (int i = 0; i < ca->n; i++) {
        if (ca->bytes[i] < ((size_t)4 << 20) || ca->bytes[i] > 500000000u)
            continue;
        JBLOCKARRAY rows = c->mem->access_virt_barray(c, ca->array[i], 0, 1, FALSE);
        wp__advise_huge(rows[0], ca->bytes[i]);
    }
}

/* Decodes rows a few at a time into an 8-bit band and converts them into
 * the float image while they are in cache: through the caller's colour
 * table when there is one (wp_read_options' decode_table), else as the
 * module converts, v · (1/255) in float (a loop the compiler vectorises;
 * a 256-entry table cost 3 instructions a sample). */
static void decode_rows(struct jpeg_decompress_struct *ci, wp_image *img, unsigned char *band,
                        int band_rows, const float *lut)
{
    size_t row = (size_t)ci->output_width * (size_t)ci->output_components;
    JSAMPROW ptr[16];
    for (int i = 0; i < band_rows; i++)
        ptr[i] = band + row * (size_t)i;
    while (ci->output_scanline < ci->output_height) {
        int y0 = (int)ci->output_scanline;
        int n = (int)jpeg_read_scanlines(ci, ptr, (JDIMENSION)band_rows);
        for (int k = 0; k < n; k++) {
            float *dst = wp_image_pixel(img, 0, y0 + k);
            const unsigned char *src = ptr[k];
            if (!lut)
                for (size_t i = 0; i < row; i++)
                    dst[i] = (float)src[i] * (1.0f / 255.0f);
            else if (ci->output_components == 1)
                for (size_t i = 0; i < row; i++)
                    dst[i] = lut[3 * (size_t)src[i]];
            else
                for (size_t i = 0; i < row; i += 3)
                    for (size_t c = 0; c < 3; c++)
                        dst[i + c] = lut[3 * (size_t)src[i + c] + c];
        }
    }
}

/* The first XMP packet among the segments before the first scan of a
 * JPEG's n bytes at d (each segment's length checked against the file). */
static bool find_xmp(const unsigned char *d, size_t n, const char **xml, size_t *len)
{
    static const char head[] = WP__XMP_JPEG_HEADER; /* and its NUL */
    size_t i = 2;
    if (n < 4 || d[0] != 0xFF || d[1] != 0xD8)
        return false;
    while (i + 4 <= n && d[i] == 0xFF) {
        unsigned m = d[i + 1];
        if (m == 0xFF) { /* fill byte */
            i++;
            continue;
        }
        if (m == 0xDA || m == 0xD9) /* the first scan, or the end */
            return false;
        size_t seg = (size_t)d[i + 2] << 8 | d[i + 3];
        if (seg < 2 || n - i - 2 < seg)
            return false;
        if (m == 0xE1 && seg - 2 > sizeof head && memcmp(d + i + 4, head, sizeof head) == 0) {
            *xml = (const char *)d + i + 4 + sizeof head;
            *len = seg - 2 - sizeof head;
            return true;
        }
        i += 2 + seg;
    }
    return false;
}

/* The image is allocated, and its pages populated by another thread,
 * before jpeg_start_decompress, which for a progressive file decodes every
 * scan (the longest serial step of a read). */
wp_status wp__jpeg_read(wp_image **out, const unsigned char *data, size_t size,
                        const wp_read_options *opt, const char *name, wp_error *err)
{
    *out = NULL;
    struct jpeg_decompress_struct ci;
    quiet_err q;
    wp_image *volatile img = NULL;
    unsigned char *volatile band = NULL;
    volatile bool header_read = false, started = false;
    ci.err = quiet_errors(&q);
    if (setjmp(q.jump)) {
        bool fallback = !started && module_reads(&q, &ci, header_read);
        jpeg_destroy_decompress(&ci);
        wp_image_destroy(img);
        free(band);
        if (fallback)
            return read_with_module(out, data, size, opt, name, err);
        return wp_error_set(err, WP_ERR_DATA, "%s: %sJPEG error: %s", name,
                            started ? "damaged image data: " : "", q.msg);
    }
    jpeg_create_decompress(&ci);
    struct jpeg_progress_mgr scans = {count_scans, 0, 0, 0, 0};
    ci.progress = &scans;
    coef_arrays ca = {ci.mem->request_virt_barray, ci.mem->realize_virt_arrays, 0, {0}, {0}};
    ci.client_data = &ca;
    ci.mem->request_virt_barray = request_barray;
    ci.mem->realize_virt_arrays = realize_arrays;
    jpeg_mem_src(&ci, data, (unsigned long)size);
    jpeg_read_header(&ci, TRUE);
    header_read = true;
    if (module_reads(&q, &ci, true)) {
        jpeg_destroy_decompress(&ci);
        return read_with_module(out, data, size, opt, name, err);
    }
    int channels = ci.num_components;
    wp_status s = wp__io_check_header((int)ci.image_width, (int)ci.image_height, 1, channels,
                                      JPEG_MAX_PIXELS_PER_BYTE, size, opt, name, err);
    const float *lut = NULL;
    if (s == WP_OK) {
        ci.out_color_space = channels == 1 ? JCS_GRAYSCALE : JCS_RGB;
        jpeg_calc_output_dimensions(&ci);
        wp_image *im = NULL;
        s = wp_image_create_padded(&im, (int)ci.output_width, (int)ci.output_height, channels,
                                   WP_IMAGE_PAD, err);
        img = im;
        if (s != WP_OK)
            wp_error_prefix(err, name);
    }
    if (s == WP_OK) {
        img->type = WP_TYPE_UINT8;
        img->alpha = -1;
        snprintf(img->colorspace, sizeof img->colorspace, "sRGB");
        const char *xml;
        size_t xl;
        if (find_xmp(data, size, &xml, &xl) &&
            (s = wp__xmp_read(xml, xl, &img->meta, err)) != WP_OK)
            wp_error_prefix(err, name);
    }
    if (s == WP_OK) {
        const char *space = NULL;
        if (opt->decode_table && (lut = opt->decode_table(opt->decode_user, img, &space)))
            snprintf(img->colorspace, sizeof img->colorspace, "%s", space);
        started = true; /* a progressive file is decoded whole here */
        jpeg_start_decompress(&ci);
    }
    const int band_rows = 16;
    size_t band_bytes;
    if (s == WP_OK &&
        (wp_size_mul3(&band_bytes, ci.output_width, (size_t)channels, (size_t)band_rows) ||
         !(band = malloc(band_bytes))))
        s = wp_error_set(err, WP_ERR_INTERNAL, "%s: out of memory", name);
    if (s == WP_OK) {
        decode_rows(&ci, img, band, band_rows, lut);
        if (q.mgr.num_warnings > 0)
            s = wp_error_set(err, WP_ERR_DATA, "%s: damaged image data: JPEG error: %s", name,
                             q.msg);
    }
    /* The module does not look past the last row either: whatever follows
     * it (even a missing end marker) does not change the image. */
    jpeg_destroy_decompress(&ci);
    free(band);
    if (s != WP_OK) {
        wp_image_destroy(img);
        return s;
    }
    *out = img;
    return WP_OK;
}

/* ---- writing ---------------------------------------------------------- */

/* libjpeg's output: a file is written as the buffer fills; a pipe's bytes
 * are kept until the image is complete. */
typedef struct dest {
    struct jpeg_destination_mgr mgr;
    bool pipe;
    int fd;
    wp__bytes whole;            /* a pipe's bytes */
    unsigned char buf[1 << 16]; /* a file's next bytes */
} dest;

static void dest_init(j_compress_ptr c)
{
    dest *d = (dest *)c->dest;
    d->mgr.next_output_byte = d->buf;
    d->mgr.free_in_buffer = sizeof d->buf;
}

/* Moves n bytes of the buffer out; on failure jumps to the writer's
 * error path with errno kept. */
static void dest_flush(j_compress_ptr c, size_t n)
{
    dest *d = (dest *)c->dest;
    int failed = 0;
    if (d->pipe) {
        if (wp__bytes_reserve(&d->whole, d->whole.size + n) != 0)
            failed = ENOMEM;
        else {
            memcpy(d->whole.data + d->whole.size, d->buf, n);
            d->whole.size += n;
        }
    } else if (wp__write_all(d->fd, d->buf, n) != 0)
        failed = errno ? errno : EIO;
    if (failed) {
        quiet_err *q = (quiet_err *)c->err;
        q->write_errno = failed;
        longjmp(q->jump, 1);
    }
    dest_init(c);
}

static boolean dest_empty(j_compress_ptr c)
{
    dest_flush(c, sizeof((dest *)c->dest)->buf);
    return TRUE;
}

static void dest_term(j_compress_ptr c)
{
    dest *d = (dest *)c->dest;
    dest_flush(c, sizeof d->buf - d->mgr.free_in_buffer);
}

/* OpenImageIO's Exif APP1 segment: an empty first IFD, or for sRGB an
 * Exif IFD holding ExifVersion 0230, ComponentsConfiguration, FlashPix
 * version 0100 and ColorSpace 1 (sRGB); one IFD entry a line. */
/* clang-format off */
static const unsigned char exif_none[] = {
    'E', 'x', 'i', 'f', 0, 0, 'I', 'I', 42, 0, 8, 0, 0, 0, 0, 0, 0, 0, 0, 0};
static const unsigned char exif_srgb[] = {
    'E', 'x', 'i', 'f', 0, 0, 'I', 'I', 42, 0, 8, 0, 0, 0,
    1, 0, 0x69, 0x87, 4, 0, 1, 0, 0, 0, 26, 0, 0, 0, 0, 0, 0, 0,
    4, 0,
    0x00, 0x90, 7, 0, 4, 0, 0, 0, '0', '2', '3', '0',
    0x01, 0x91, 7, 0, 4, 0, 0, 0, 1, 2, 3, 0,
    0x00, 0xa0, 7, 0, 4, 0, 0, 0, '0', '1', '0', '0',
    0x01, 0xa0, 3, 0, 1, 0, 0, 0, 1, 0, 0, 0,
    0, 0, 0, 0};
/* clang-format on */

/* One row of samples quantised as OpenImageIO converts float to uint8:
 * clamped to [0, 1] (NaN as 0), times 255, rounded half away from zero
 * (roundf; v · 255 + 0.5 truncated is not the same, 0.49999997 + 0.5 is
 * 1 in float). The fraction is exact, so comparing it with ½ rounds as
 * roundf does, without a library call per sample. */
static void quantise_row(unsigned char *dst, const float *src, int width, int channels, int keep)
{
    for (int x = 0; x < width; x++, src += channels)
        for (int c = 0; c < keep; c++) {
            float v = src[c];
            v = isnan(v) ? 0.0f : v < 0.0f ? 0.0f : v > 1.0f ? 1.0f : v;
            float s = v * 255.0f;
            int t = (int)s;
            *dst++ = (unsigned char)(t + (s - (float)t >= 0.5f));
        }
}

/* The quality OpenImageIO takes from a compression name: the number
 * after "jpeg:" (0 when there is none) within 1 to 100, and the default
 * for "jpeg" and for other names, which are not JPEG's. */
static int quality(const char *compression)
{
    if (!compression || strncasecmp(compression, "jpeg:", 5) != 0)
        return JPEG_QUALITY;
    long q = strtol(compression + 5, NULL, 10);
    return q < 1 ? 1 : q > 100 ? 100 : (int)q;
}

wp_status wp__jpeg_write(const wp_image *img, const wp_write_options *opt, bool pipe, int fd,
                         const char *name, wp_error *err)
{
    int C = img->channels;
    if (C != 1 && C != 3 && !(C == 4 && img->alpha == 3))
        return wp_error_set(err, WP_ERR_CANTCREATE, "%s: JPEG holds 1 or 3 channels, not %d", name,
                            C);
    if (img->width > JPEG_MAX_DIMENSION || img->height > JPEG_MAX_DIMENSION)
        return wp_error_set(err, WP_ERR_CANTCREATE,
                            "%s: JPEG images are at most %d pixels a side, not %d×%d", name,
                            (int)JPEG_MAX_DIMENSION, img->width, img->height);
    int keep = C == 1 ? 1 : 3;
    /* The XMP segment: its header, then the packet. */
    char *packet;
    size_t plen;
    wp_status s = wp__xmp_make(img, true, &packet, &plen, err);
    if (s != WP_OK)
        return wp_error_prefix(err, name);
    const size_t hl = sizeof WP__XMP_JPEG_HEADER;
    if (packet && plen > 65533 - hl) {
        free(packet);
        return wp_error_set(err, WP_ERR_CANTCREATE,
                            "%s: the metadata is too long for a JPEG's XMP segment", name);
    }
    unsigned char *volatile seg = packet ? malloc(hl + plen) : NULL;
    if (seg) {
        memcpy(seg, WP__XMP_JPEG_HEADER, hl);
        memcpy(seg + hl, packet, plen);
    }
    bool has_xmp = packet != NULL;
    free(packet);
    struct jpeg_compress_struct ci;
    quiet_err q;
    dest *volatile d = calloc(1, sizeof(dest));
    unsigned char *volatile row = malloc((size_t)img->width * (size_t)keep);
    if (!d || !row || (has_xmp && !seg)) {
        free(d);
        free(row);
        free(seg);
        return wp_error_set(err, WP_ERR_INTERNAL, "%s: out of memory", name);
    }
    ci.err = quiet_errors(&q);
    if (setjmp(q.jump)) {
        jpeg_destroy_compress(&ci);
        free(d->whole.data);
        free(d);
        free(row);
        free(seg);
        if (q.write_errno == ENOMEM)
            return wp_error_set(err, WP_ERR_INTERNAL, "%s: out of memory", name);
        if (q.write_errno)
            return wp__write_failed(err, name, q.write_errno);
        return wp_error_set(err, WP_ERR_INTERNAL, "%s: JPEG error: %s", name, q.msg);
    }
    jpeg_create_compress(&ci);
    d->pipe = pipe;
    d->fd = fd;
    d->mgr.init_destination = dest_init;
    d->mgr.empty_output_buffer = dest_empty;
    d->mgr.term_destination = dest_term;
    ci.dest = &d->mgr;
    ci.image_width = (JDIMENSION)img->width;
    ci.image_height = (JDIMENSION)img->height;
    ci.input_components = keep;
    ci.in_color_space = keep == 1 ? JCS_GRAYSCALE : JCS_RGB;
    jpeg_set_defaults(&ci);
    jpeg_set_quality(&ci, quality(opt->compression), TRUE);
    jpeg_start_compress(&ci, TRUE);
    if (strcasecmp(img->colorspace, "sRGB") == 0)
        jpeg_write_marker(&ci, JPEG_APP0 + 1, exif_srgb, sizeof exif_srgb);
    else
        jpeg_write_marker(&ci, JPEG_APP0 + 1, exif_none, sizeof exif_none);
    if (seg)
        jpeg_write_marker(&ci, JPEG_APP0 + 1, seg, (unsigned)(hl + plen));
    JSAMPROW rows[1] = {row};
    for (int y = 0; y < img->height; y++) {
        quantise_row(row, wp_image_pixel(img, 0, y), img->width, C, keep);
        jpeg_write_scanlines(&ci, rows, 1);
    }
    jpeg_finish_compress(&ci);
    jpeg_destroy_compress(&ci);
    free(seg);
    if (pipe)
        s = wp__write_bytes(fd, d->whole.data, d->whole.size, name, err);
    free(d->whole.data);
    free(d);
    free(row);
    return s;
}
