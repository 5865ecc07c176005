/* wp_scene.h — built-in environments: analytic functions of direction.
 *
 * envgen writes them in any projection; tests and benchmarks use them as
 * ground truth, since their value is known for every direction.
 *
 *   grid        orientation chart: each axis's region in its own colour,
 *               latitude/longitude lines every 15°, the labels +X −X +Y −Y
 *               +Z −Z written upright (seen from inside) on their axes
 *   sky         analytic daylight sky: blue zenith, pale horizon, a glow
 *               and a small very bright sun, brown ground below
 *   gradient    elevation colour gradient from a small colour table
 *               (the paper's "cheap chrome")
 *   directions  each direction's own (x, y, z) as its colour (geometry
 *               tests: every pixel says where it looks)
 *   detail      fine detail for filtering benchmarks: a smooth sky
 *               (0.2 … 1) carrying a direction-space checkerboard of
 *               0.3° checks (in latitude and longitude within 60° of the
 *               horizon, in the gnomonic plane of each pole beyond),
 *               latitude and longitude lines every 10°, 0.1° wide, and
 *               five small suns (radius 0.25°, radiance 100) about 1°
 *               from a cube edge, a cube corner, the latlong seam and a
 *               pole, and one on the horizon. Its peak is 100, so a linear scale fits it in
 *               16-bit integers without losing the sky.
 */
#ifndef WP_SCENE_H
#define WP_SCENE_H

#include "wp_error.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum wp_scene_kind {
    WP_SCENE_GRID,
    WP_SCENE_SKY,
    WP_SCENE_GRADIENT,
    WP_SCENE_DIRECTIONS,
    WP_SCENE_DETAIL,
    WP_SCENE_COUNT
} wp_scene_kind;

#define WP_GRADIENT_MAX 16

typedef struct wp_gradient_stop {
    double elevation; /* degrees, −90 … 90, increasing through the table */
    float rgb[3];
} wp_gradient_stop;

typedef struct wp_scene {
    wp_scene_kind kind;
    double sun_dir[3];     /* unit vector toward the sun */
    double sun_radius;     /* angular radius, degrees */
    float sun_radiance;    /* radiance inside the disc */
    int stops;
    wp_gradient_stop stop[WP_GRADIENT_MAX];
} wp_scene;

const char *wp_scene_name(wp_scene_kind k);
int wp_scene_parse(const char *name); /* -1 if unknown */

/* Defaults: sun at azimuth 135°, elevation 30°, radius 0.27°, radiance
 * 20000; the built-in colour table. */
void wp_scene_init(wp_scene *s, wp_scene_kind kind);

/* Azimuth in degrees from north (+Z) through east (−X), elevation above
 * the horizon. */
void wp_scene_set_sun(wp_scene *s, double azimuth, double elevation);
void wp_direction_from_azel(double dir[3], double azimuth, double elevation);

/* The scene's RGB radiance in a unit direction (a wp_direction_fn with the
 * scene as its user pointer). */
void wp_scene_eval(const void *scene, const double dir[3], float *rgb);

/* The detail scene's small suns: up to max unit directions into dirs;
 * returns how many there are and sets *radius to their angular radius in
 * radians (for measurements that must tell a seam from a sun). */
int wp_scene_detail_suns(double dirs[][3], int max, double *radius);

/* The colour table's value at an elevation in degrees. */
void wp_gradient_eval(const wp_scene *s, double elevation, float rgb[3]);

#ifdef __cplusplus
}
#endif
#endif
