/* orient.c — mirroring and transposing images in pixel space (FFmpeg
 * v360's ih_flip / iv_flip / in_trans / out_trans act on the picture, not
 * on directions). A flip swaps pixels in place; a transpose makes a new
 * image, since its rows are the old columns.
 */
#include "wp_image.h"

#include <string.h>

static void swap_pixels(float *a, float *b, int channels)
{
    for (int c = 0; c < channels; c++) {
        float t = a[c];
        a[c] = b[c];
        b[c] = t;
    }
}

void wp_image_flip(wp_image *img, bool horizontal, bool vertical)
{
    int w = img->width, h = img->height, ch = img->channels;
    if (horizontal)
        for (int y = 0; y < h; y++)
            for (int x = 0; x < w / 2; x++)
                swap_pixels(wp_image_pixel(img, x, y), wp_image_pixel(img, w - 1 - x, y), ch);
    if (vertical)
        for (int y = 0; y < h / 2; y++)
            for (int x = 0; x < w; x++)
                swap_pixels(wp_image_pixel(img, x, y), wp_image_pixel(img, x, h - 1 - y), ch);
}

wp_status wp_image_transpose(wp_image **out, const wp_image *img, int border,
                             wp_error *err)
{
    wp_status s = wp_image_create_padded_like(out, img, img->height, img->width,
                                              border, err);
    if (s != WP_OK)
        return s;
    size_t bytes = sizeof(float) * (size_t)img->channels;
    for (int y = 0; y < img->height; y++)
        for (int x = 0; x < img->width; x++)
            memcpy(wp_image_pixel(*out, y, x), wp_image_pixel(img, x, y), bytes);
    return WP_OK;
}
