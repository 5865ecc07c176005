/* solve.h — PRIVATE to camera/: the small linear solve the lens fits
 * share (calib.c: the calibration maps' polynomial; suncal.c: the sun's
 * Levenberg–Marquardt steps).
 */
#ifndef WP_CAMERA_SOLVE_H
#define WP_CAMERA_SOLVE_H

#include <stdbool.h>

/* Solves the n × n system A x = b (A row-major, n·n values) by Gaussian
 * elimination with partial pivoting, x into b; false when singular. A and
 * b are destroyed. Defined in calib.c. */
bool wp__solve(int n, double *A, double *b);

#endif
