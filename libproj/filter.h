/* filter.h — PRIVATE to libproj: the reconstruction filters over a padded
 * plane. Each reads pixels around (x, y) (continuous, centres at i + ½),
 * clamping its reads to the plane's border, and writes plane->channels
 * floats. None knows which projection the plane belongs to.
 */
#ifndef WP_FILTER_H
#define WP_FILTER_H

#include "wp_resample.h"

#define WP__BORDER 4 /* border width of every padded plane */

void wp__filter_nearest(const wp_plane *p, double x, double y, float *out);
void wp__filter_bilinear(const wp_plane *p, double x, double y, float *out);
void wp__filter_bicubic(const wp_plane *p, double x, double y, float *out);

#endif
