/* fuzz_meta.c — our metadata parsing: the input is lines NAME=VALUE and,
 * the same bytes, an XMP packet (GPano, worldproj's namespace: io/xmp.c),
 * a Radiance header's lines and a TIFF file's tag 700, all set on images of
 * every proportion a world projection can have (2:1, 1:6, 6:1, 3:2, 2:3,
 * crosses, odd ones, GPano crops), then identified (envmap,
 * worldproj:projection, worldproj:layout, worldproj:face-order,
 * worldproj:face-rotation, worldproj:fov, worldproj:circle, GPano's
 * cropped area) and made into a source as a tool would. */
#include "fuzz.h"

#include <string.h>

#include "io/io_private.h"
#include "worldproj.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static const int shape[][2] = {{8, 4}, {2, 12}, {12, 2}, {6, 4}, {4, 6},
                                   {6, 8}, {8, 6}, {5, 3}, {1, 1}, {2, 1},
                                   {3, 2}, {7, 3}, {16, 16}};
    wp_meta meta = {0};
    wp_error err = {0};
    char line[2 * WP_META_VALUE_SIZE];
    size_t i = 0;
    while (i < size && meta.count < WP_META_MAX) {
        size_t n = 0;
        while (i < size && data[i] != '\n' && n + 1 < sizeof line)
            line[n++] = (char)data[i++];
        i++;
        line[n] = '\0';
        char *eq = strchr(line, '=');
        if (!eq)
            continue;
        *eq = '\0';
        (void)wp_meta_set(&meta, line, eq + 1, &err);
    }
    (void)wp__xmp_read((const char *)data, size, &meta, &err);
    (void)wp__hdr_read_tags(data, size, &meta, &err);
    const char *xml;
    size_t xl;
    if (wp__tiff_xmp(data, size, &xml, &xl))
        (void)wp__xmp_read(xml, xl, &meta, &err);
    for (size_t k = 0; k < sizeof shape / sizeof shape[0]; k++) {
        wp_image *img = NULL;
        if (wp_image_create(&img, shape[k][0], shape[k][1], 3, &err) != WP_OK)
            return 0;
        img->meta = meta;
        wp_envmap_kind kind;
        if (wp_envmap_identify(img, NULL, NULL, &wp_proj_latlong, &kind, &err) == WP_OK) {
            wp_source *src = NULL;
            wp_image *imgs[1] = {img};
            if (wp_envmap_source(&src, imgs, 1, &kind, &err) == WP_OK)
                wp_source_destroy(src);
        }
        wp_image_destroy(img);
    }
    return 0;
}
