/* io_pnm.c — Netpbm's PGM and PPM (8- and 16-bit) and the Portable
 * FloatMap (PFM), read and written directly: the formats ffmpeg's
 * image2pipe streams raw frames in (ppm_pipe, pfm_pipe).
 *
 * A header is a magic number (P5 grey, P6 RGB; Pf grey, PF RGB float),
 * then width, height and the largest code (for PFM the scale, negative
 * for little-endian samples) as decimal text separated by white space and
 * '#' comments, then exactly one white-space byte and the samples: PGM/PPM
 * row by row from the top, 16-bit samples big-endian; PFM rows from the
 * bottom up. Integer codes are read as code / max in sRGB (what 8-bit
 * video is), floats as linear. Writing keeps the first three channels
 * (one for grey), drops alpha, and encodes everything in memory before
 * the bytes go to the file or pipe.
 */
#include "io/io_private.h"

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static bool space(unsigned char c)
{
    return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\v' || c == '\f';
}

/* The next decimal field from *p (white space and comments before it). */
static bool field(const unsigned char *b, size_t n, size_t *p, double *v, bool real)
{
    while (*p < n && (space(b[*p]) || b[*p] == '#')) {
        if (b[*p] == '#')
            while (*p < n && b[*p] != '\n')
                (*p)++;
        else
            (*p)++;
    }
    char tok[64];
    size_t k = 0;
    while (*p < n && !space(b[*p]) && b[*p] != '#' && k < sizeof tok - 1)
        tok[k++] = (char)b[(*p)++];
    tok[k] = 0;
    if (!k || (*p < n && !space(b[*p]) && b[*p] != '#'))
        return false;
    char *end;
    *v = real ? strtod(tok, &end) : (double)strtol(tok, &end, 10);
    return *end == 0 && (real || (tok[0] >= '0' && tok[0] <= '9'));
}

int wp__pnm_parse(const unsigned char *b, size_t n, wp__pnm_header *h)
{
    if (n < 2 || b[0] != 'P' || !strchr("56fF", b[1]) || !b[1])
        return -1;
    memset(h, 0, sizeof *h);
    h->pfm = b[1] == 'f' || b[1] == 'F';
    h->channels = b[1] == '6' || b[1] == 'F' ? 3 : 1;
    size_t p = 2;
    double w, ht, m;
    if (!field(b, n, &p, &w, false) || !field(b, n, &p, &ht, false) ||
        !field(b, n, &p, &m, h->pfm))
        return n < 4096 ? 1 : -1; /* 1: the header may go on */
    if (p >= n)
        return 1;
    if (!space(b[p]) || !(w >= 1 && w <= INT32_MAX && ht >= 1 && ht <= INT32_MAX))
        return -1;
    if (h->pfm ? !(isfinite(m) && m != 0) : !(m >= 1 && m <= 65535))
        return -1;
    h->width = (int)w;
    h->height = (int)ht;
    h->little = h->pfm && m < 0;
    h->max = fabs(m);
    h->data_at = p + 1;
    return 0;
}

size_t wp__pnm_sample_bytes(const wp__pnm_header *h)
{
    return h->pfm ? 4 : h->max > 255 ? 2 : 1;
}

static wp_status bad(wp_error *err, const char *name)
{
    return wp_error_set(err, WP_ERR_DATA, "%s: damaged PPM/PFM header", name);
}

wp_status wp__pnm_read(wp_image **out, const unsigned char *data, size_t size,
                       const wp_read_options *opt, const char *name, wp_error *err)
{
    wp__pnm_header h;
    if (wp__pnm_parse(data, size, &h) != 0)
        return bad(err, name);
    size_t row, total, sb = wp__pnm_sample_bytes(&h);
    if (wp_size_mul3(&row, (size_t)h.width, (size_t)h.channels, sb) ||
        wp_size_mul(&total, row, (size_t)h.height) || total > size - h.data_at)
        return wp_error_set(err, WP_ERR_DATA, "%s: truncated: %d×%d samples need more "
                            "than the %zu bytes given", name, h.width, h.height, size);
    wp_status s = wp__io_check_header(h.width, h.height, 1, h.channels, 1.0, size,
                                      opt, name, err);
    wp_image *im = NULL;
    if (s == WP_OK && (s = wp_image_create_padded(&im, h.width, h.height, h.channels,
                                                  WP_IMAGE_PAD, err)) != WP_OK)
        return wp_error_prefix(err, name);
    if (s != WP_OK)
        return s;
    im->type = h.pfm ? WP_TYPE_FLOAT : sb == 2 ? WP_TYPE_UINT16 : WP_TYPE_UINT8;
    wp__colorspace_from_oiio(im->colorspace, sizeof im->colorspace, "", im->type);
    if (h.channels == 1)
        snprintf(im->chname[0], sizeof im->chname[0], "Y");
    /* Integer codes linearised as they are decoded, when the caller can
     * (wp_read_options.decode_table): no second pass over the image. */
    const float *table = NULL;
    const char *space = NULL;
    if (!h.pfm && (h.max == 255 || h.max == 65535) && opt->decode_table &&
        (table = opt->decode_table(opt->decode_user, im, &space)) != NULL)
        snprintf(im->colorspace, sizeof im->colorspace, "%s", space);
    float scale = (float)(1.0 / h.max);
    const int n = h.width * h.channels;
    for (int y = 0; y < h.height; y++) {
        const unsigned char *src = data + h.data_at + row * (size_t)(h.pfm ? h.height - 1 - y : y);
        float *dst = wp_image_pixel(im, 0, y);
        if (sb == 1 && table && h.channels == 3) { /* the common case: 8-bit video frames */
            for (int x = 0; x < h.width; x++, src += 3, dst += 3) {
                dst[0] = table[3 * src[0]];
                dst[1] = table[3 * src[1] + 1];
                dst[2] = table[3 * src[2] + 2];
            }
            continue;
        }
        if (sb == 1 && table) {
            for (int x = 0, C = h.channels; x < h.width; x++, src += C, dst += C)
                for (int c = 0; c < C; c++)
                    dst[c] = table[3 * src[c] + c];
            continue;
        }
        for (int i = 0; i < n; i++, src += sb) {
            if (sb < 4) {
                unsigned code = sb == 1 ? src[0] : (unsigned)(src[0] << 8 | src[1]);
                dst[i] = table ? table[3 * code + (unsigned)(i % h.channels)] : code * scale;
            } else {
                uint32_t u = h.little ? (uint32_t)src[0] | (uint32_t)src[1] << 8 |
                                            (uint32_t)src[2] << 16 | (uint32_t)src[3] << 24
                                      : (uint32_t)src[3] | (uint32_t)src[2] << 8 |
                                            (uint32_t)src[1] << 16 | (uint32_t)src[0] << 24;
                float f;
                memcpy(&f, &u, 4);
                dst[i] = f;
            }
        }
    }
    *out = im;
    return WP_OK;
}

/* The 8-bit code of v, as the general loop below quantises it. */
static inline unsigned char code8(float v)
{
    /* max and min (a NaN gives 0) without a branch or a call, so that
     * rows vectorise */
    float c = v > 0.0f ? v : 0.0f;
    float q = c * 255.0f + 0.5f;
    q = q < 255.5f ? q : 255.5f;
    return (unsigned char)(int)q;
}

static void quantise8(unsigned char *restrict d, const float *restrict s, size_t n)
{
    for (size_t i = 0; i < n; i++)
        d[i] = code8(s[i]);
}

wp_status wp__pnm_write(const wp_image *img, const wp_write_options *opt, bool pfm, int fd,
                        const char *name, wp_error *err)
{
    int ch = img->channels >= 3 ? 3 : 1;
    wp_pixeltype t = pfm ? WP_TYPE_FLOAT : wp__pnm_type(opt->type ? opt->type : img->type);
    size_t sb = pfm ? 4 : t == WP_TYPE_UINT16 ? 2 : 1, row, total;
    char head[96];
    int hn = snprintf(head, sizeof head, "P%c\n%d %d\n%s\n", pfm ? (ch == 3 ? 'F' : 'f')
                                                                 : (ch == 3 ? '6' : '5'),
                      img->width, img->height, pfm ? "-1.0" : sb == 2 ? "65535" : "255");
    if (wp_size_mul3(&row, (size_t)img->width, (size_t)ch, sb) ||
        wp_size_mul(&total, row, (size_t)img->height))
        return wp_error_set(err, WP_ERR_USAGE, "%s: image too large", name);
    unsigned char *buf = malloc(total + (size_t)hn);
    if (!buf)
        return wp_error_set(err, WP_ERR_INTERNAL, "%s: out of memory", name);
    memcpy(buf, head, (size_t)hn);
    float lim = (float)(sb == 2 ? 65535 : 255);
    for (int y = 0; y < img->height; y++) {
        const float *src = wp_image_pixel(img, 0, pfm ? img->height - 1 - y : y);
        unsigned char *d = buf + hn + row * (size_t)y;
        if (!pfm && sb == 1) { /* the common case: 8-bit video frames */
            int C = img->channels;
            if (C == ch) {
                quantise8(d, src, row);
                continue;
            }
            for (int x = 0; x < img->width; x++, src += C)
                for (int c = 0; c < ch; c++)
                    *d++ = code8(src[c]);
            continue;
        }
        for (int x = 0; x < img->width; x++, src += img->channels)
            for (int c = 0; c < ch; c++) {
                float v = src[c];
                if (pfm) {
                    float f;
                    wp__clamp_finite(&f, &v, 1, 3.4028235e38f);
                    uint32_t u;
                    memcpy(&u, &f, 4);
                    for (int k = 0; k < 4; k++)
                        *d++ = (unsigned char)(u >> 8 * k);
                    continue;
                }
                float q = v > 0 ? (v < 1 ? v * lim + 0.5f : lim + 0.5f) : 0.5f;
                unsigned code = (unsigned)q;
                if (sb == 2)
                    *d++ = (unsigned char)(code >> 8);
                *d++ = (unsigned char)code;
            }
    }
    wp_status s = wp__write_bytes(fd, buf, total + (size_t)hn, name, err);
    free(buf);
    return s;
}

wp_pixeltype wp__pnm_type(wp_pixeltype want)
{
    return want == WP_TYPE_UINT16 || want == WP_TYPE_HALF || want == WP_TYPE_FLOAT
               ? WP_TYPE_UINT16
               : WP_TYPE_UINT8;
}
