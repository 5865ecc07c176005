/* layout.h — PRIVATE to libproj: where a cube layout puts each face's
 * pixels in the image it joins (layout.c), so that the engine
 * (sampling/resample.c) renders straight into a file's image.
 */
#ifndef WP_LAYOUT_PRIVATE_H
#define WP_LAYOUT_PRIVATE_H

#include <stddef.h>

#include "wp_layout.h"

/* Where the engine writes plane pl's pixel (x, y): base + x·dx + y·dy
 * floats, channels consecutive. A plain image has dx = channels and
 * dy = stride; a cube face inside a layout's joined image (or a face file
 * in its own orientation) has the signed steps of its cell, so the engine
 * renders straight into the file image with no copy (wp__layout_map). */
typedef struct wp__out_map {
    float *base;
    ptrdiff_t dx, dy;
} wp__out_map;

/* The map of face f into img: the joined image of layout L, or for a
 * separate layout that face's own file (layout.c). */
wp_status wp__layout_map(const wp_layout *L, int f, const wp_image *img,
                         wp__out_map *map, wp_error *err);

#endif
