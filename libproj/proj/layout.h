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

/* The sums that judge one cube edge of an image of n × n cells: the edge
 * between face a->face (held by cell a) and face b->face (cell b), which
 * must be neighbours on the cube. Along the edge, at most `samples` points
 * (all n when 0): *cross gains |p − q| for the pixels p, q just either side
 * of the edge, *within gains (|p − p'| + |q − q'|) / 2 for p', q' the next
 * pixels inward in their own cells. Differences are of the colour channels
 * (alpha skipped) compressed by log(1 + x), so that one bright light does
 * not outweigh a whole edge. */
void wp__layout_edge(const wp_image *img, int n, const wp_layout_cell *a,
                     const wp_layout_cell *b, int samples, double *cross,
                     double *within);

/* Turns a cell's (U, V) one clockwise quarter turn of the picture. */
void wp__layout_turn(wp_layout_cell *c);

#endif
