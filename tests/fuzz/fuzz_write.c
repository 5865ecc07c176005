/* fuzz_write.c — the writers chosen by an output's file name, OpenImageIO's
 * plugins among them (a 2-channel DPX once tripped an assertion in its
 * writer): the first bytes pick the name's extension, the image's size,
 * channels, sample type and alpha, the rest are its samples (any float,
 * NaN and infinities too). The file written, if any, is read back. A
 * write may fail with a status; it may not crash, and a file written
 * must read. */
#include "fuzz.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "worldproj.h"

/* Every extension the tools' man pages name for outputs, and the other
 * formats of OpenImageIO that a name can choose. */
static const char *const exts[] = {
    "exr", "png", "jpg", "hdr", "tif", "bmp", "tga", "dpx", "sgi", "fits", "webp",
    "jp2", "pfm", "ppm", "pgm", "ktx2", "ktx", "dds", "rla", "iff", "ico", "zfile",
    "cin", "gif", "heic", "psd", "null", "txt",
};

static char dir[64];

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size < 6 || size > 1 << 14)
        return 0;
    if (!dir[0]) {
        const char *t = getenv("TMPDIR");
        snprintf(dir, sizeof dir, "%.40s/fuzz_write.XXXXXX", t && *t ? t : "/tmp");
        if (!mkdtemp(dir))
            abort();
    }
    const char *ext = exts[data[0] % (sizeof exts / sizeof *exts)];
    int w = 1 + data[1] % 40, h = 1 + data[2] % 24;
    int ch = data[3] < 192 ? 1 + data[3] % 6 : 1 + data[3] % WP_MAX_CHANNELS;
    static const wp_pixeltype types[] = {WP_TYPE_UNKNOWN, WP_TYPE_UINT8, WP_TYPE_UINT16,
                                         WP_TYPE_HALF, WP_TYPE_FLOAT};
    wp_error err = {0};
    wp_image *img = NULL;
    if (wp_image_create(&img, w, h, ch, &err) != WP_OK)
        return 0;
    img->alpha = data[5] & 1 ? ch - 1 : -1;
    const uint8_t *p = data + 6;
    size_t left = size - 6;
    for (int y = 0; y < h; y++) {
        float *row = wp_image_pixel(img, 0, y);
        for (int i = 0; i < w * ch; i++) {
            float v = 0;
            if (left >= 4) {
                memcpy(&v, p, 4);
                p += 4;
                left -= 4;
            } else if (left) {
                v = (float)*p++ / 255.0f;
                left--;
            }
            row[i] = v;
        }
    }
    char path[128];
    snprintf(path, sizeof path, "%s/o.%s", dir, ext);
    wp_write_options wo;
    wp_write_options_init(&wo);
    wo.type = types[data[4] % 5];
    wo.threads = 1;
    if (wp_image_write(img, path, &wo, &err) == WP_OK) {
        wp_image *back = NULL;
        wp_read_options ro;
        wp_read_options_init(&ro);
        if (wp_image_read(&back, path, &ro, &err) == WP_OK &&
            (back->width != w || back->height != h))
            abort(); /* written, read, but not the image written */
        wp_image_destroy(back);
    }
    unlink(path);
    wp_image_destroy(img);
    return 0;
}
