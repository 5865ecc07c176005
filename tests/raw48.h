/* raw48.h — PRIVATE to tests/: direction-encoded images as raw rgb48le,
 * the form the ffmpeg tests hand to v360 and read back (nothing else is
 * needed to decode them): a direction d is stored as (1 + K·d)/2 in 16
 * bits a component, K a little under 1 because v360's bilinear kernel
 * wraps around at the largest 16-bit value (an axis direction came back
 * as its opposite). Shared by test_layout_ffmpeg.c and test_proj_ffmpeg.c.
 */
#ifndef WP_TESTS_RAW48_H
#define WP_TESTS_RAW48_H

#include <math.h>
#include <stdio.h>

#include "wp_image.h"

#define RAW48_K 0.998

static inline int write_raw(const char *path, const wp_image *img)
{
    FILE *f = fopen(path, "wb");
    if (!f)
        return -1;
    for (int y = 0; y < img->height; y++)
        for (int x = 0; x < img->width; x++) {
            const float *p = wp_image_pixel(img, x, y);
            unsigned char b[6];
            for (int c = 0; c < 3; c++) {
                double v = (1 + RAW48_K * p[c]) / 2;
                long q = lrint(fmin(fmax(v, 0), 1) * 65535);
                b[2 * c] = (unsigned char)(q & 255);
                b[2 * c + 1] = (unsigned char)(q >> 8);
            }
            fwrite(b, 1, 6, f);
        }
    return fclose(f);
}

/* Reads raw rgb48le into a 3-channel image of decoded directions. */
static inline wp_image *read_raw(const char *path, int w, int h)
{
    wp_image *img;
    wp_error err;
    if (wp_image_create(&img, w, h, 3, &err) != WP_OK)
        return NULL;
    FILE *f = fopen(path, "rb");
    if (!f) {
        wp_image_destroy(img);
        return NULL;
    }
    size_t ok = 0;
    for (int y = 0; y < h; y++)
        for (int x = 0; x < w; x++) {
            unsigned char b[6];
            ok += fread(b, 1, 6, f) == 6;
            for (int c = 0; c < 3; c++)
                wp_image_pixel(img, x, y)[c] =
                    (float)(((b[2 * c] | b[2 * c + 1] << 8) / 65535.0 * 2 - 1) / RAW48_K);
        }
    fclose(f);
    if (ok != (size_t)w * (size_t)h) {
        wp_image_destroy(img);
        return NULL;
    }
    return img;
}

#endif
