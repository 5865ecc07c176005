/* io_common.c — what the built-in codecs and the OpenImageIO module share:
 * the header checks made before allocating, clamping samples for output,
 * and writing whole buffers. Compiled into the library and into the
 * module alike (it holds no state).
 */
#include "io/io_private.h"

#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <unistd.h>

wp_status wp__io_check_header(int width, int height, int depth, int channels,
                              double max_per_byte,
                              unsigned long long file_bytes,
                              const wp_read_options *opt, const char *name,
                              wp_error *err)
{
    if (width <= 0 || height <= 0 || depth <= 0)
        return wp_error_set(err, WP_ERR_DATA, "%s: image size %d×%d is empty",
                            name, width, height);
    if (depth > 1)
        return wp_error_set(err, WP_ERR_DATA,
                            "%s: volume images (depth %d) are not supported",
                            name, depth);
    if (channels < 1 || channels > opt->max_channels)
        return wp_error_set(err, WP_ERR_DATA,
                            "%s: %d channels (1 to %d are supported)", name,
                            channels, opt->max_channels);
    if (width > opt->max_side || height > opt->max_side)
        return wp_error_set(err, WP_ERR_DATA,
                            "%s: image size %d×%d exceeds the limit of %d "
                            "pixels a side",
                            name, width, height, opt->max_side);
    unsigned long long pixels = (unsigned long long)width * (unsigned long long)height;
    if (pixels > opt->max_pixels)
        return wp_error_set(err, WP_ERR_DATA,
                            "%s: image size %d×%d exceeds the limit of %llu "
                            "pixels",
                            name, width, height, opt->max_pixels);
    if (file_bytes > 0 && (double)pixels > max_per_byte * (double)file_bytes)
        return wp_error_set(err, WP_ERR_DATA,
                            "%s: header claims %d×%d pixels in a file of only "
                            "%llu bytes",
                            name, width, height, file_bytes);
    return WP_OK;
}

void wp__colorspace_from_oiio(char *dst, size_t n, const char *cs, wp_pixeltype type)
{
    if (!cs[0])
        cs = type == WP_TYPE_UINT8 || type == WP_TYPE_UINT16 ? "sRGB" : "linear";
    else if (strcasecmp(cs, "linear") == 0 || strcasecmp(cs, "scene_linear") == 0)
        cs = "linear";
    else if (strcasecmp(cs, "GammaCorrected2.2") == 0)
        cs = "gamma22";
    snprintf(dst, n, "%s", cs);
}

const char *wp__colorspace_to_oiio(const char *cs)
{
    if (strcasecmp(cs, "linear") == 0 || strcasecmp(cs, "scene_linear") == 0)
        return "Linear";
    if (strcasecmp(cs, "gamma22") == 0)
        return "GammaCorrected2.2";
    return cs;
}

void wp__clamp_finite(float *dst, const float *src, size_t n, float lim)
{
    for (size_t i = 0; i < n; i++) {
        float v = src[i];
        dst[i] = isnan(v) ? 0.0f : v < -lim ? -lim : v > lim ? lim : v;
    }
}

int wp__bytes_reserve(wp__bytes *b, size_t need)
{
    if (need <= b->cap)
        return 0;
    size_t cap = b->cap * 2 > need ? b->cap * 2 : need;
    if (cap < ((size_t)1 << 20))
        cap = (size_t)1 << 20;
    unsigned char *p = realloc(b->data, cap);
    if (!p)
        return -1;
    b->data = p;
    b->cap = cap;
    return 0;
}

int wp__write_all(int fd, const void *buf, size_t n)
{
    const unsigned char *p = buf;
    while (n > 0) {
        ssize_t w = write(fd, p, n);
        if (w < 0) {
            if (errno == EINTR)
                continue;
            return -1;
        }
        if (w == 0) {
            errno = EIO;
            return -1;
        }
        p += w;
        n -= (size_t)w;
    }
    return 0;
}

wp_status wp__write_failed(wp_error *err, const char *name, int e)
{
    wp_error_set(err, WP_ERR_IO, "%s: write failed: %s", name, strerror(e));
    if (err)
        err->sys_errno = e;
    return WP_ERR_IO;
}

wp_status wp__write_bytes(int fd, const void *buf, size_t n, const char *name,
                          wp_error *err)
{
    return wp__write_all(fd, buf, n) == 0 ? WP_OK : wp__write_failed(err, name, errno);
}

/* umask(2) cannot be read without setting it (racy in a threaded
 * program): /proc/self/status has it. */
unsigned wp__new_file_mode(void)
{
    unsigned mask = 022;
    FILE *f = fopen("/proc/self/status", "re");
    if (f) {
        char line[128];
        while (fgets(line, sizeof line, f)) {
            unsigned m;
            if (sscanf(line, "Umask: %o", &m) == 1) {
                mask = m;
                break;
            }
        }
        fclose(f);
    }
    return 0666 & ~mask;
}

