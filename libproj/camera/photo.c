/* photo.c — what photographs need before they are projections: the EXIF
 * orientation (OpenImageIO reports it as "Orientation" but leaves the
 * pixels as stored), and an alpha channel saying where a map that does not
 * cover the sphere has directions (see wp_fisheye.h).
 *
 * The EXIF reader walks the JPEG's markers to the first APP1 "Exif"
 * segment (or takes a TIFF file's own header) and reads tag 0x0112 of its
 * first IFD, and the times (DateTimeOriginal, SubSecTimeOriginal,
 * OffsetTimeOriginal) of its Exif IFD, in either byte order; it reads at
 * most the file's first 256 KiB and gives 1 (or no time) for anything it
 * does not understand.
 */
#define _POSIX_C_SOURCE 200809L
#include "wp_fisheye.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

wp_status wp_image_add_coverage_alpha(wp_image *img, const wp_proj *p,
                                      wp_error *err)
{
    if (img->alpha >= 0)
        return WP_OK;
    int c = img->channels, c1 = c + 1;
    if (c1 > WP_MAX_CHANNELS)
        return wp_error_set(err, WP_ERR_DATA, "too many channels to add alpha");
    size_t n;
    if (wp_size_mul3(&n, (size_t)img->width, (size_t)img->height, (size_t)c1) ||
        wp_size_mul(&n, n, sizeof(float)))
        return wp_error_set(err, WP_ERR_INTERNAL, "image too large");
    float *data = malloc(n);
    if (!data)
        return wp_error_set(err, WP_ERR_INTERNAL, "out of memory adding alpha");
    for (int y = 0; y < img->height; y++)
        for (int x = 0; x < img->width; x++) {
            const float *s = wp_image_pixel(img, x, y);
            float *d = data + ((size_t)y * (size_t)img->width + (size_t)x) * (size_t)c1;
            double dir[3];
            int inside = wp_proj_to_dir(p, 0, x + 0.5, y + 0.5, dir, NULL);
            for (int k = 0; k < c; k++)
                d[k] = inside ? s[k] : 0.0f;
            d[c] = inside ? 1.0f : 0.0f;
        }
    free(img->mem ? img->mem : img->data);
    img->mem = NULL;
    img->border = 0;
    img->data = data;
    img->channels = c1;
    img->stride = (size_t)img->width * (size_t)c1;
    img->alpha = c;
    snprintf(img->chname[c], sizeof img->chname[c], "A");
    return WP_OK;
}

static unsigned rd16(const unsigned char *p, int le)
{
    return le ? (unsigned)(p[0] | p[1] << 8) : (unsigned)(p[0] << 8 | p[1]);
}

static unsigned long rd32(const unsigned char *p, int le)
{
    return le ? (unsigned long)p[0] | (unsigned long)p[1] << 8 |
                    (unsigned long)p[2] << 16 | (unsigned long)p[3] << 24
              : (unsigned long)p[3] | (unsigned long)p[2] << 8 |
                    (unsigned long)p[1] << 16 | (unsigned long)p[0] << 24;
}

/* The entry of `tag` in the IFD at offset ifd of TIFF block t, or 0. */
static size_t ifd_entry(const unsigned char *t, size_t len, int le, unsigned long ifd,
                        unsigned tag)
{
    if (ifd + 2 > len)
        return 0;
    unsigned count = rd16(t + ifd, le);
    for (unsigned i = 0; i < count; i++) {
        size_t e = ifd + 2 + 12 * (size_t)i;
        if (e + 12 > len)
            return 0;
        if (rd16(t + e, le) == tag)
            return e;
    }
    return 0;
}

static int exif_tiff(const unsigned char *t, size_t len)
{
    if (len < 8)
        return 1;
    int le = t[0] == 'I';
    size_t e = ifd_entry(t, len, le, rd32(t + 4, le), 0x0112);
    if (!e || rd16(t + e + 2, le) != 3)
        return 1;
    unsigned o = rd16(t + e + 8, le);
    return o >= 1 && o <= 8 ? (int)o : 1;
}

/* An ASCII entry's text (at most size − 1 characters) into buf. */
static bool ifd_ascii(const unsigned char *t, size_t len, int le, unsigned long ifd,
                      unsigned tag, char *buf, size_t size)
{
    size_t e = ifd_entry(t, len, le, ifd, tag);
    if (!e || rd16(t + e + 2, le) != 2)
        return false;
    unsigned long n = rd32(t + e + 4, le);
    size_t at = n <= 4 ? e + 8 : rd32(t + e + 8, le);
    if (n == 0 || at > len || n > len - at)
        return false;
    size_t k = n < size ? n : size - 1;
    memcpy(buf, t + at, k);
    buf[k] = 0;
    return true;
}

static bool exif_time(const unsigned char *t, size_t len, wp_sun_time *out, bool *zoned)
{
    if (len < 8)
        return false;
    int le = t[0] == 'I';
    size_t e = ifd_entry(t, len, le, rd32(t + 4, le), 0x8769); /* the Exif IFD */
    if (!e)
        return false;
    unsigned long exif = rd32(t + e + 8, le);
    char dt[32], sub[16], off[16];
    int Y, M, D, h, m, sec, oh, om;
    char sign, tail;
    if (!ifd_ascii(t, len, le, exif, 0x9003, dt, sizeof dt) ||
        sscanf(dt, "%4d:%2d:%2d %2d:%2d:%2d%c", &Y, &M, &D, &h, &m, &sec, &tail) != 6 ||
        M < 1 || M > 12 || D < 1 || D > 31 || h > 23 || m > 59 || sec > 60)
        return false;
    *out = (wp_sun_time){Y, M, D, h, m, sec, 0, 0, 69};
    if (ifd_ascii(t, len, le, exif, 0x9291, sub, sizeof sub)) {
        double scale = 0.1;
        for (const char *p = sub; *p >= '0' && *p <= '9'; p++, scale /= 10)
            out->second += (*p - '0') * scale;
    }
    *zoned = ifd_ascii(t, len, le, exif, 0x9011, off, sizeof off) &&
             sscanf(off, "%c%2d:%2d", &sign, &oh, &om) == 3 && (sign == '+' || sign == '-');
    if (*zoned)
        out->timezone = (sign == '-' ? -1 : 1) * (oh + om / 60.0);
    return true;
}

/* The first 256 KiB of a regular file (not a FIFO: its writer is gone once
 * the image has been read, and opening it again would wait for ever; not a
 * device, which gives other bytes), or NULL. */
static unsigned char *head(const char *path, size_t *n)
{
    int fd = open(path, O_RDONLY | O_NONBLOCK | O_CLOEXEC);
    struct stat st;
    if (fd < 0)
        return NULL;
    FILE *f = fstat(fd, &st) == 0 && S_ISREG(st.st_mode) ? fdopen(fd, "rb") : NULL;
    if (!f) {
        close(fd);
        return NULL;
    }
    enum { MAX = 256 * 1024 };
    unsigned char *b = malloc(MAX);
    *n = b ? fread(b, 1, MAX, f) : 0;
    fclose(f);
    return b;
}

/* The EXIF TIFF block in b: a JPEG's first APP1 "Exif" segment, or a TIFF
 * file itself. */
static const unsigned char *tiff_block(const unsigned char *b, size_t n, size_t *len)
{
    if (n >= 8 && ((b[0] == 'I' && b[1] == 'I' && b[2] == 42 && b[3] == 0) ||
                   (b[0] == 'M' && b[1] == 'M' && b[2] == 0 && b[3] == 42))) {
        *len = n;
        return b;
    }
    if (n < 4 || b[0] != 0xFF || b[1] != 0xD8)
        return NULL;
    size_t i = 2;
    while (i + 4 <= n && b[i] == 0xFF) {
        unsigned m = b[i + 1];
        size_t seg = (size_t)b[i + 2] << 8 | b[i + 3];
        if (m == 0xDA || m == 0xD9 || seg < 2)
            break;
        if (m == 0xE1 && i + 4 + seg - 2 <= n && seg >= 8 &&
            memcmp(b + i + 4, "Exif\0\0", 6) == 0) {
            const unsigned char *t = b + i + 10;
            if (t[0] != 'I' && t[0] != 'M')
                return NULL;
            *len = seg - 8;
            return t;
        }
        i += 2 + seg;
    }
    return NULL;
}

int wp_exif_orientation(const char *path)
{
    size_t n = 0, len = 0;
    unsigned char *b = head(path, &n);
    const unsigned char *t = b ? tiff_block(b, n, &len) : NULL;
    /* A TIFF's orientation is applied by its reader already. */
    int o = t && t != b ? exif_tiff(t, len) : 1;
    free(b);
    return o;
}

bool wp_exif_time(const char *path, wp_sun_time *t, bool *zoned)
{
    size_t n = 0, len = 0;
    unsigned char *b = head(path, &n);
    const unsigned char *tb = b ? tiff_block(b, n, &len) : NULL;
    bool ok = tb && exif_time(tb, len, t, zoned);
    free(b);
    return ok;
}

wp_status wp_image_reorient(wp_image *img, int o, wp_error *err)
{
    if (o <= 1 || o > 8)
        return WP_OK;
    int w = img->width, h = img->height, c = img->channels;
    bool swap = o >= 5;
    int W = swap ? h : w, H = swap ? w : h;
    wp_image *out;
    wp_status s = wp_image_create_like(&out, img, W, H, err);
    if (s != WP_OK)
        return s;
    for (int Y = 0; Y < H; Y++)
        for (int X = 0; X < W; X++) {
            int x, y;
            switch (o) {
            case 2: x = w - 1 - X, y = Y; break;
            case 3: x = w - 1 - X, y = h - 1 - Y; break;
            case 4: x = X, y = h - 1 - Y; break;
            case 5: x = Y, y = X; break;
            case 6: x = Y, y = h - 1 - X; break;
            case 7: x = w - 1 - Y, y = h - 1 - X; break;
            default: x = w - 1 - Y, y = X; break; /* 8 */
            }
            memcpy(wp_image_pixel(out, X, Y), wp_image_pixel(img, x, y),
                   sizeof(float) * (size_t)c);
        }
    /* Swap the pixel storage, keep everything else. */
    float *t = img->data, *m = img->mem;
    img->data = out->data;
    img->mem = NULL;
    img->border = 0;
    out->data = t;
    out->mem = m;
    img->width = W;
    img->height = H;
    img->stride = out->stride;
    wp_image_destroy(out);
    return WP_OK;
}
