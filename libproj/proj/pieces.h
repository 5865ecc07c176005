/* pieces.h — PRIVATE to libproj: a one-plane layout's pieces as planes
 * (wp_proj_class.pieces), the geometry EAC, the barrel and the split
 * barrel share (pieces.c).
 *
 * Plane k of a pieces projection q, at (x, y) of its w × h, shows the
 * layout's position (X, Y) = (x·P/w + dx_k, y·Q/h + dy_k), P × Q the
 * planes' size when made, through piece k's map continued past the
 * piece's edges (the layout's `dir`, which never switches piece), so
 * that a plane of any size (a mip level) is the same map. Its inverse is
 * the layout's from_dir, the piece the one holding the position found
 * there. q's param: [0], [1] the layout's size, [2], [3] P and Q, [4 + k]
 * and [10 + k] piece k's dx and dy.
 */
#ifndef WP_PIECES_H
#define WP_PIECES_H

#include <math.h>

#include "wp_proj.h"

/* A pieces class's `law`. */
typedef struct wp__piecewise {
    const wp_proj_class *layout;
    /* Piece k's map at the layout's position (X, Y), J as to_dir's. */
    bool (*dir)(const wp_proj *layout, int k, double X, double Y, double d[3],
                double J[3][2]);
    /* The piece holding (X, Y), a position the layout's from_dir gave. */
    int (*piece_of)(const wp_proj *layout, double X, double Y);
} wp__piecewise;

/* q as cls (a pieces class) for layout p and its pieces pc[], the
 * planes as large as the largest piece. */
void wp__pieces_make(const wp_proj_class *cls, const wp_proj *p, const wp_piece pc[],
                     wp_proj *q);
/* The first pixel whose centre is at a or beyond: a piece whose pixels
 * are those with centres in [a, b) starts at wp__span_start(a) and ends
 * before wp__span_start(b). */
static inline int wp__span_start(double a)
{
    return (int)ceil(a - 0.5);
}

/* The pieces classes' to_dir and from_dir. */
bool wp__pieces_to_dir(const wp_proj *q, int plane, double x, double y, double d[3],
                       double J[3][2]);
bool wp__pieces_from_dir(const wp_proj *q, const double d[3], int *plane, double *x,
                         double *y, double J[2][3]);

#endif
