/* stream.c — images one after another on a file descriptor (wp_stream,
 * in wp_io.h): the streams ffmpeg's image2pipe writes and reads.
 *
 * A pipe cannot be rewound, so each read takes exactly the bytes of one
 * image and no more, walking the format's own structure: PNG's chunks up
 * to IEND; an OpenEXR file's header, its offset table (one entry per
 * chunk: the data window's lines over the compression's lines a chunk)
 * and then each chunk by the size it starts with; a PGM/PPM/PFM header
 * and then width × height × channels samples. The bytes go to
 * wp_image_read_memory, so a frame is checked and decoded as a file would
 * be, and freed with the next one: memory is that of one frame. A format
 * without such a structure (JPEG, TIFF, ...) is read to the end of the
 * stream as one image, once its first bytes show it is on io.cpp's
 * allow-list. wp_stream_end peeks one byte (kept for the next
 * read) to tell a clean end from a next frame.
 *
 * Frames in flight on several threads (tools/seq.c) keep their order by
 * the stream's turns (turns.c).
 */
#include "io/io_private.h"

#include <errno.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

struct wp_stream {
    int fd;
    char name[256];
    int count;            /* images read */
    int ahead;            /* a peeked byte, or -1 */
    wp__bytes buf;        /* the frame being read */
    size_t max;           /* bytes a frame may have */
    wp__turns turns;      /* frames in flight (turns.c) */
};

void wp_stream_turn(wp_stream *s, long k)
{
    wp__turn_take(s ? &s->turns : NULL, k);
}

bool wp_stream_wait_read(wp_stream *s)
{
    return wp__turn_wait_read(&s->turns);
}

void wp_stream_read_done(wp_stream *s)
{
    wp__turn_read_done(&s->turns, false);
}

void wp_stream_turn_done(wp_stream *s, bool failed)
{
    wp__turn_done(&s->turns, failed);
}

wp_status wp_stream_open(wp_stream **out, int fd, const char *name, wp_error *err)
{
    wp_stream *s = calloc(1, sizeof *s);
    if (!s)
        return wp_error_set(err, WP_ERR_INTERNAL, "out of memory");
    s->fd = fd;
    s->ahead = -1;
    wp__turns_init(&s->turns);
    snprintf(s->name, sizeof s->name, "%s", name ? name : "<stdin>");
    *out = s;
    return WP_OK;
}

void wp_stream_close(wp_stream *s)
{
    if (!s)
        return;
    free(s->buf.data);
    wp__turns_destroy(&s->turns);
    free(s);
}

int wp_stream_count(const wp_stream *s)
{
    return s->count;
}

/* Reads n more bytes onto the frame; 0, or −1 at the end of the stream
 * (errno 0) or on an error (errno set). */
static int take(wp_stream *s, size_t n)
{
    if (n > s->max || s->buf.size > s->max - n) {
        errno = EFBIG;
        return -1;
    }
    /* The buffer grows with the bytes that arrive, not with what a header
     * claims: a few bytes claiming gigabytes cost a few bytes. */
    const size_t step = (size_t)1 << 22;
    if (n && s->ahead >= 0) {
        if (wp__bytes_reserve(&s->buf, s->buf.size + 1) != 0) {
            errno = ENOMEM;
            return -1;
        }
        s->buf.data[s->buf.size++] = (unsigned char)s->ahead;
        s->ahead = -1;
        n--;
    }
    while (n) {
        size_t want = n < step ? n : step;
        if (s->buf.cap - s->buf.size < want &&
            wp__bytes_reserve(&s->buf, s->buf.size + want) != 0) {
            errno = ENOMEM;
            return -1;
        }
        ssize_t got = read(s->fd, s->buf.data + s->buf.size, want);
        if (got < 0 && errno == EINTR)
            continue;
        if (got <= 0) {
            if (got == 0)
                errno = 0;
            return -1;
        }
        n -= (size_t)got;
        s->buf.size += (size_t)got;
    }
    return 0;
}

bool wp_stream_end(wp_stream *s)
{
    if (s->ahead >= 0)
        return false;
    unsigned char c;
    for (;;) {
        ssize_t got = read(s->fd, &c, 1);
        if (got < 0 && errno == EINTR)
            continue;
        if (got <= 0)
            return got == 0; /* an error is for the next read to report */
        s->ahead = c;
        return false;
    }
}

static uint32_t be32(const unsigned char *p)
{
    return (uint32_t)p[0] << 24 | (uint32_t)p[1] << 16 | (uint32_t)p[2] << 8 | p[3];
}

static uint32_t le32(const unsigned char *p)
{
    return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}

static int png_frame(wp_stream *s)
{
    if (take(s, 4) != 0) /* the rest of the signature */
        return -1;
    for (;;) {
        size_t at = s->buf.size;
        if (take(s, 8) != 0)
            return -1;
        uint32_t len = be32(s->buf.data + at);
        bool iend = memcmp(s->buf.data + at + 4, "IEND", 4) == 0;
        if (len > 0x7fffffffu) {
            errno = EINVAL;
            return -1;
        }
        if (take(s, (size_t)len + 4) != 0)
            return -1;
        if (iend)
            return 0;
    }
}

/* A NUL-terminated string of at most 255 bytes onto the frame; its
 * length, or −1. */
static int exr_string(wp_stream *s)
{
    for (int n = 0; n < 256; n++) {
        if (take(s, 1) != 0)
            return -1;
        if (s->buf.data[s->buf.size - 1] == 0)
            return n;
    }
    errno = EINVAL;
    return -1;
}

/* Lines a chunk holds for each OpenEXR compression (0 none … 9 DWAB). */
static const int exr_lines[] = {1, 1, 1, 16, 32, 16, 32, 32, 32, 256};

static int exr_frame(wp_stream *s)
{
    if (take(s, 4) != 0) /* the version and flags */
        return -1;
    uint32_t flags = le32(s->buf.data + 4);
    if (flags & (0x200 | 0x800 | 0x1000)) { /* tiled, deep, multi-part */
        errno = ENOTSUP;
        return -1;
    }
    int32_t ymin = 0, ymax = -1;
    int compression = -1;
    for (;;) {
        size_t at = s->buf.size;
        int n = exr_string(s);
        if (n < 0)
            return -1;
        if (n == 0)
            break; /* the end of the header */
        char attr[256];
        memcpy(attr, s->buf.data + at, (size_t)n + 1);
        if (exr_string(s) < 0 || take(s, 4) != 0)
            return -1;
        uint32_t size = le32(s->buf.data + s->buf.size - 4);
        if (size > (1u << 24)) {
            errno = EINVAL;
            return -1;
        }
        size_t v = s->buf.size;
        if (take(s, size) != 0)
            return -1;
        if (strcmp(attr, "dataWindow") == 0 && size == 16) {
            ymin = (int32_t)le32(s->buf.data + v + 4);
            ymax = (int32_t)le32(s->buf.data + v + 12);
        } else if (strcmp(attr, "compression") == 0 && size == 1) {
            compression = s->buf.data[v];
        }
    }
    if (compression < 0 || compression > 9 || ymax < ymin) {
        errno = EINVAL;
        return -1;
    }
    long long lines = (long long)ymax - ymin + 1;
    long long chunks = (lines + exr_lines[compression] - 1) / exr_lines[compression];
    if (chunks > (1 << 24) || take(s, (size_t)chunks * 8) != 0)
        return -1;
    for (long long i = 0; i < chunks; i++) {
        if (take(s, 8) != 0)
            return -1;
        uint32_t size = le32(s->buf.data + s->buf.size - 4);
        if (size > 0x7fffffffu) {
            errno = EINVAL;
            return -1;
        }
        if (take(s, size) != 0)
            return -1;
    }
    return 0;
}

static int pnm_frame(wp_stream *s)
{
    wp__pnm_header h;
    int r;
    while ((r = wp__pnm_parse(s->buf.data, s->buf.size, &h)) == 1)
        if (take(s, 1) != 0)
            return -1;
    size_t row, total;
    if (r < 0 || wp_size_mul3(&row, (size_t)h.width, (size_t)h.channels,
                              wp__pnm_sample_bytes(&h)) ||
        wp_size_mul(&total, row, (size_t)h.height)) {
        errno = EINVAL;
        return -1;
    }
    return take(s, total);
}

/* The rest of the stream, for formats that do not say where they end. */
static int rest(wp_stream *s)
{
    for (;;) {
        size_t before = s->buf.size;
        if (take(s, 1) != 0)
            return s->buf.size == before && errno == 0 ? 0 : -1;
        size_t chunk = (size_t)1 << 16;
        if (wp__bytes_reserve(&s->buf, s->buf.size + chunk) != 0) {
            errno = ENOMEM;
            return -1;
        }
        ssize_t got = read(s->fd, s->buf.data + s->buf.size, chunk);
        if (got < 0 && errno != EINTR)
            return -1;
        if (got == 0)
            return 0;
        if (got > 0)
            s->buf.size += (size_t)got;
        if (s->buf.size > s->max) {
            errno = EFBIG;
            return -1;
        }
    }
}

static wp_status read_frame(wp_stream *s, wp_image **out, const wp_read_options *opt,
                            wp_error *err);

wp_status wp_stream_read(wp_stream *s, wp_image **out, const wp_read_options *opt,
                         wp_error *err)
{
    *out = NULL;
    if (!wp_stream_wait_read(s))
        return wp_error_set(err, WP_ERR_IO, "%s: not read: an earlier frame failed",
                            s->name);
    wp_status st = read_frame(s, out, opt, err);
    /* A frame that cannot be read cancels the later ones before their
     * reads: the stream is lost, and serially they would not be read. */
    wp__turn_read_done(&s->turns, st != WP_OK);
    return st;
}

static wp_status read_frame(wp_stream *s, wp_image **out, const wp_read_options *opt,
                            wp_error *err)
{
    wp_read_options o;
    wp_read_options_init(&o);
    if (opt)
        o = *opt;
    s->max = o.max_stdin_bytes ? o.max_stdin_bytes : (size_t)4 << 30;
    s->buf.size = 0;
    if (wp_stream_end(s))
        return WP_OK;
    int frame = s->count++;
    int r = take(s, 4);
    const unsigned char *b = s->buf.data;
    if (r == 0) {
        if (memcmp(b, "\x89PNG", 4) == 0)
            r = png_frame(s);
        else if (memcmp(b, "\x76\x2f\x31\x01", 4) == 0)
            r = exr_frame(s);
        else if (b[0] == 'P' && strchr("56fF", b[1]) && b[1])
            r = pnm_frame(s);
        else {
            /* Any other format must be one of the allow-list's, known by
             * its first bytes, before the rest is read (a stream of zeros
             * is refused at once). A shorter image is sniffed whole. */
            int k = take(s, 60);
            if ((k == 0 || errno == 0) && !wp__io_allowed(s->buf.data, s->buf.size)) {
                char name[300];
                snprintf(name, sizeof name, "%s: frame %d", s->name, frame);
                return wp__io_not_allowed(name, err);
            }
            r = k != 0 && errno != 0 ? k : rest(s);
        }
    }
    if (r != 0) {
        int e = errno;
        if (e == 0)
            return wp_error_set(err, WP_ERR_DATA, "%s: frame %d: the stream ends inside it",
                                s->name, frame);
        if (e == EFBIG)
            return wp_error_set(err, WP_ERR_DATA, "%s: frame %d: larger than %zu bytes",
                                s->name, frame, s->max);
        if (e == ENOTSUP)
            return wp_error_set(err, WP_ERR_DATA,
                                "%s: frame %d: tiled, deep or multi-part OpenEXR cannot be "
                                "streamed", s->name, frame);
        if (e == EINVAL)
            return wp_error_set(err, WP_ERR_DATA, "%s: frame %d: damaged image structure",
                                s->name, frame);
        return wp_error_set(err, e == ENOMEM ? WP_ERR_INTERNAL : WP_ERR_IO,
                            "%s: frame %d: %s", s->name, frame, strerror(e));
    }
    char name[300];
    snprintf(name, sizeof name, "%s: frame %d", s->name, frame);
    return wp_image_read_memory(out, s->buf.data, s->buf.size, name, &o, err);
}
