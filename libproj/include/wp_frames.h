/* wp_frames.h — frames of animation from a world projection: dome and
 * Omnimax fisheye frames, camera orientations along a path, and motion
 * blur of perspective backgrounds (Greene 1986, §5; Greene & Heckbert
 * 1986).
 *
 * Dome frames. A dome master (and an Omnimax frame) is a fisheye image
 * whose circle's centre is the dome's axis: the zenith for a level dome.
 * Fulldome practice puts the front (+Z) at the bottom of the frame and its
 * right (−X) on the right, seen from inside; the spring line (the
 * horizon of a level 180° dome) is the circle's rim. In the dome's own
 * frame a point at angle θ from the axis (the lens law gives θ from the
 * distance to the circle's centre, wp_fisheye.h) in the image direction
 * (a right, b up, unit length) looks at
 *
 *     local = (−a·sin θ, cos θ, −b·sin θ)
 *
 * and the world direction is R·local with R = V·Rx(tilt): Rx(tilt) tips
 * the axis from the zenith toward the front by `tilt` degrees (a tilted
 * Omnimax dome: the front of the dome goes down), and V is the view's
 * orientation (wp_rotation_from_ypr).
 *
 * Motion blur. A camera turning from orientation R0 (the frame's) to R1
 * (the orientation a shutter interval later) during the exposure sees in
 * each pixel the average, over the interval, of what the pixel's
 * footprint covers: a region swept along an arc whose length depends on
 * the pixel (a rolling camera sweeps short arcs near the roll axis, long
 * ones at the frame's edge: a space-variant filter). The orientation
 * moves along the shortest rotation from R0 to R1 at constant angular
 * speed (slerp); each pixel sums n EWA footprints (wp_source_sample_
 * footprint) at the orientations of times (k + ½)/n, n chosen per pixel so
 * that consecutive footprints are at most half a pixel apart along the
 * arc (a power of two, at most WP_BLUR_MAX_SAMPLES): the average of n
 * instantaneous EWA frames, evaluated only where a pixel moves.
 */
#ifndef WP_FRAMES_H
#define WP_FRAMES_H

#include "wp_fisheye.h"
#include "wp_resample.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Interpolates orientations along the shortest rotation from R0 (t = 0)
 * to R1 (t = 1) at constant angular speed; t outside [0, 1] continues the
 * same rotation. */
void wp_rotation_slerp(double R[3][3], const double R0[3][3],
                       const double R1[3][3], double t);

typedef struct wp_dome {
    const wp_proj_class *lens; /* a fisheye class; NULL: equidistant */
    wp_fisheye f;              /* field, circle (radius ≤ 0: centred and
                                  inscribed), polynomial; f.north is set
                                  by wp_dome_bind */
    double tilt;               /* degrees, axis from the zenith toward +Z */
} wp_dome;

/* Presets: "domemaster" (a square frame, the 180° circle inscribed and
 * centred, no tilt: *height = width) and "omnimax" (the 15/70 film
 * frame's proportions, 70.41 × 52.63 mm, *height = width · 52.63/70.41;
 * a 180° equidistant circle as wide as the frame, touching the frame's
 * bottom edge, so that the front and the sides reach the rim and the back
 * of the circle is cut off by the top of the frame). Fills d and
 * *height for a frame `width` pixels wide. WP_ERR_USAGE for another name. */
wp_status wp_dome_preset(wp_dome *d, const char *name, int width, int *height,
                         wp_error *err);

/* Binds a dome to a frame of width × height: *out is its lens projection
 * (fulldome orientation: north 180), R the rotation V·Rx(tilt) for the
 * engine (output direction → world). */
wp_status wp_dome_bind(const wp_dome *d, int width, int height,
                       const double view[3][3], wp_proj *out, double R[3][3],
                       wp_error *err);

#define WP_BLUR_MAX_SAMPLES 256

/* Renders src into dst (one plane per image of out[], as wp_resample) with
 * motion blur: the camera's orientation opens at opt->rotation and closes
 * at R1. opt->filter filters each footprint (EWA: the default of the
 * tools; EWA on an image source needs its pyramid). With R1 equal to
 * opt->rotation the result is wp_resample's. */
wp_status wp_resample_motion(const wp_source *src, const wp_proj *dst,
                             const double R1[3][3], wp_image *const out[],
                             const wp_resample_options *opt, wp_error *err);

#ifdef __cplusplus
}
#endif
#endif
