/* wp_layout.h — cube layouts: where each face sits in a file, and how it
 * is turned.
 *
 * Every layout is a row of one table (layout.c). A layout is a grid of
 * cols × rows cells of N × N pixels; each of the six faces occupies one
 * cell, and the cell's pixels are described by two world vectors: with u, v
 * ∈ [−1, 1] running left→right and top→bottom across the cell, the cell
 * shows direction F + u·U + v·V (F the face's axis). In memory a cube is
 * six faces in the order +X −X +Y −Y +Z −Z, each oriented as OpenEXR's
 * ImfEnvmap.h draws it (see wp_proj.h); assembling and disassembling is a
 * per-cell quarter-turn or flip between the two orientations.
 *
 * Layouts other than `exr` follow the tools that define them, brought into
 * our world by one rule: their front face lands at the centre of a
 * latitude-longitude panorama, their right face to its right, and nothing is
 * mirrored. Front is +Z, right −X, left +X, back −Z, up +Y, down −Y.
 *
 *   exr     N×6N strip, faces +X −X +Y −Y +Z −Z top to bottom (ImfEnvmap.h)
 *   6x1     FFmpeg v360 c6x1, face order r l u d f b
 *   1x6     FFmpeg v360 c1x6
 *   3x2     FFmpeg v360 c3x2
 *   vcross  3N×4N vertical cross of HDRShop (back face turned 180°)
 *   hcross  4N×3N horizontal cross
 *   faces   six files px nx py ny pz nz, oriented as OpenGL cube maps
 *   custom  a strip or grid with FFmpeg-style face order and rotations
 */
#ifndef WP_LAYOUT_H
#define WP_LAYOUT_H

#include <stdbool.h>

#include "wp_image.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct wp_layout_cell {
    int face;              /* WP_FACE_PX ... WP_FACE_NZ */
    int col, row;          /* cell position in the grid; for `faces`, col
                              is the index in wp_face_tag of the file that
                              holds the face and row is 0 */
    signed char U[3], V[3];/* world vectors of the cell's right and down */
} wp_layout_cell;

typedef struct wp_layout {
    char name[16];
    int cols, rows;        /* grid size in faces (1 × 1 for `faces`) */
    bool separate;         /* six files rather than one image */
    wp_layout_cell cell[6];/* indexed by face */
    /* Cube padding, FFmpeg v360's in_pad / out_pad: the fraction of each
     * cell (0 ≤ pad ≤ 0.5) that is a rim continuing the face's plane
     * beyond its edges, half of it on each side; the face's 90° fill the
     * central 1 − pad. 0 in every built-in layout. Recorded in metadata
     * as "worldproj:cube-pad". The cube projection takes it as its
     * param[0] (proj_cube.c). */
    double pad;
} wp_layout;

/* The largest pad accepted. */
#define WP_LAYOUT_MAX_PAD 0.5

/* The built-in layouts by name ("exr", "6x1", ...); NULL if unknown. */
const wp_layout *wp_layout_find(const char *name);
/* NULL-terminated list of the built-in layouts. */
const wp_layout *const *wp_layout_all(void);

/* A strip or grid in the manner of FFmpeg's in_forder / in_frot: order is
 * six letters of "rludfb" naming the face in each cell, read row by row
 * across a cols × rows grid (6×1, 1×6, 3×2 or 2×3); rot[i] is the number of
 * quarter turns (clockwise, as FFmpeg counts them) of cell i relative to
 * v360's own orientation for that face. */
wp_status wp_layout_custom(wp_layout *out, int cols, int rows,
                           const char *order, const int rot[6], wp_error *err);

/* A grid layout spelled cell by cell, as the tools' --in-layout and
 * --out-layout take it: "COLSxROWS:ROW/ROW/...", each ROW its cells left
 * to right: a letter of rludfb for a face, optionally followed by a digit
 * 0-3, its quarter turns clockwise from v360's orientation of that face
 * (as --face-rotation counts them), or '.' for an empty cell. A face
 * without a digit is turned so that it joins the faces beside it in the
 * grid across their shared cube edge, as the crosses do; the front face
 * f, without a digit, stays upright. So "4x3:.u../lfrb/.d.." is hcross,
 * "3x4:.u./lfr/.d./.b." vcross, and "4x3:u.../lfrb/d..." the horizontal
 * tee with the up and down faces at the left face. The grids are those of
 * wp_layout_custom. A usage error, naming the problem, for a bad spec. */
wp_status wp_layout_parse(wp_layout *out, const char *spec, wp_error *err);

/* Which layout an image holds: from its metadata ("envmap" = "cube" means
 * `exr`; "worldproj:layout" names any layout, with "worldproj:face-order"
 * and "worldproj:face-rotation" for custom ones), else from its
 * proportions (1:6 exr, 6:1 6x1, 3:2 3x2, 3:4 vcross, 4:3 hcross). Fails
 * with WP_ERR_DATA, naming the size, when nothing fits. */
wp_status wp_layout_detect(const wp_image *img, wp_layout *out, wp_error *err);

/* How well the content of img joins across the twelve cube edges that
 * layout L implies: the pixels just either side of each edge (in the two
 * cells that hold its faces, wherever those lie in the image) are compared,
 * and the sum of their differences is divided by the sum of each pixel's
 * difference from its neighbour one step inside its own face. About 1 when
 * L is the image's layout (an edge is like any other pair of neighbours);
 * several times more with a face misplaced, turned or mirrored; NAN when
 * the image does not vary there (nothing to judge by). At most `samples`
 * points along each edge (0: every pixel). The image must have L's
 * proportions. */
wp_status wp_layout_continuity(const wp_image *img, const wp_layout *L,
                               int samples, double *score, wp_error *err);

/* Face size of an image in a layout, or an error naming the expected and
 * actual sizes if the image has the wrong shape. */
wp_status wp_layout_face_size(const wp_layout *L, int width, int height,
                              int *n, wp_error *err);

/* Split an image in layout L into six N × N faces in ImfEnvmap order and
 * orientation (faces[i] created here, with WP_IMAGE_PAD pixels of room so
 * that a source can use them in place; destroy each). */
wp_status wp_layout_split(const wp_image *img, const wp_layout *L,
                          wp_image *faces[6], wp_error *err);

/* Assemble six faces into one image in layout L (not for `faces`:
 * use wp_layout_face_for_file per file). Cells no face covers are zero. */
wp_status wp_layout_join(wp_image *const faces[6], const wp_layout *L,
                         wp_image **out, wp_error *err);

/* For separate-file layouts: turn one face from ImfEnvmap orientation into
 * the file's orientation (to_file = true) or back. */
wp_status wp_layout_orient_face(const wp_image *face, const wp_layout *L,
                                int f, bool to_file, wp_image **out,
                                wp_error *err);

/* The file-name tags of the `faces` layout, "px" "nx" "py" "ny" "pz" "nz",
 * in OpenGL's axes: face f is in the file wp_face_tag[L->cell[f].col] (our
 * +X face, whose GL name is −X, in "nx"). */
extern const char *const wp_face_tag[6];

/* Records the layout in meta ("envmap" = "cube" for exr; otherwise
 * "worldproj:projection" = "cube" and "worldproj:layout"). */
wp_status wp_layout_to_meta(const wp_layout *L, wp_meta *meta, wp_error *err);

#ifdef __cplusplus
}
#endif
#endif
