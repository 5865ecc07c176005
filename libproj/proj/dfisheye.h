/* dfisheye.h — PRIVATE to libproj: what the blending of a dual fisheye's
 * two lenses (envmap/blend.c) needs of proj_dfisheye.c.
 */
#ifndef WP_DFISHEYE_PRIVATE_H
#define WP_DFISHEYE_PRIVATE_H

#include "wp_proj.h"

/* param[] index: 0 both lenses, 1 the left one only, 2 the right one. */
#define WP__DFISHEYE_ONLY 15

/* The angle (radians) of pixel position (x, y)'s direction from the axis
 * of the lens whose half holds it, and that lens's half field of view in
 * *half_field; −1 where the position has no direction. */
double wp__dfisheye_reach(const wp_proj *p, double x, double y, double *half_field);

#endif
