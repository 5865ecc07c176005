/* wp_fisheye.h — circular fisheye images: lens parameters, finding the
 * image circle, photographs' orientation, and alpha for maps that do not
 * cover the sphere.
 *
 * Lens models are projections (wp_proj.h: equidistant, equisolid,
 * orthographic, stereographic, polynomial), one file each over the shared
 * disc geometry. A point at distance ρ pixels from the circle's centre, in
 * the image direction ψ, shows the direction at angle θ from the optical
 * axis given by the lens law:
 *
 *     equidistant    ρ = R · θ / θmax            (f-θ)
 *     equisolid      ρ = R · sin(θ/2) / sin(θmax/2)
 *     orthographic   ρ = R · sin θ / sin θmax     (θ ≤ 90°)
 *     stereographic  ρ = R · tan(θ/2) / tan(θmax/2)
 *     polynomial     ρ = c1·θ + c2·θ² + … + cn·θⁿ (θ in radians, ρ in
 *                    pixels: a calibration's coefficients, R unused)
 *
 * with θmax = fov / 2 and R the image circle's radius in pixels. Images are
 * seen from inside the world, never mirrored. The optical axis is the
 * zenith (+Y), as for a sky photograph; `north` is the azimuth (from north,
 * +Z, through east, −X) of the image's up direction. With north = 0 the
 * image's top is north and its left is east, as on a sky chart; azimuth
 * runs counter-clockwise in the image. A dome master in fulldome
 * orientation (front at the bottom, right on the right) is north = 180.
 *
 * Parameters live in wp_proj.param[] at the indices below; wp_proj_init
 * leaves them zero, which means: the circle centred in the image with a
 * radius of half the shorter side, a 180° field, north 0 and, for the
 * polynomial, the equidistant law. A lens with coefficients (polynomial,
 * opencv-fisheye, ocamcalib) ignores the radius, but a positive one still
 * marks its centre as given (else it is the image's centre). Centre and radius are in pixels of the
 * plane they were given for (the border rule is clamping, so mip levels
 * never evaluate them).
 */
#ifndef WP_FISHEYE_H
#define WP_FISHEYE_H

#include <stdbool.h>

#include "wp_image.h"
#include "wp_proj.h"

#ifdef __cplusplus
extern "C" {
#endif

enum {
    WP_FISHEYE_CX = 0,     /* centre, pixels from the left edge */
    WP_FISHEYE_CY = 1,     /* centre, pixels from the top edge */
    WP_FISHEYE_RADIUS = 2, /* image circle radius (pixels); ≤ 0: defaults */
    WP_FISHEYE_FOV = 3,    /* field of view, degrees; ≤ 0: 180 */
    WP_FISHEYE_NORTH = 4,  /* azimuth of the image's up direction, degrees */
    WP_FISHEYE_NCOEF = 5,  /* polynomial: number of coefficients (0 … 10) */
    WP_FISHEYE_COEF = 6    /* polynomial: c1 … c10 at 6 … 15 */
};
#define WP_FISHEYE_MAX_COEF 10

typedef struct wp_fisheye {
    double cx, cy, radius; /* radius ≤ 0: centred, half the shorter side */
    double fov;            /* degrees; ≤ 0: 180 */
    double north;          /* degrees */
    int ncoef;
    double coef[WP_FISHEYE_MAX_COEF];
} wp_fisheye;

/* True for the lens classes. */
bool wp_fisheye_is(const wp_proj_class *cls);

/* Stores f in p's parameters (p initialised with a lens class). Checks
 * them: a positive radius, a field from 1° to 360° (orthographic: up to
 * 180°), a polynomial whose radius grows over the whole field. */
wp_status wp_fisheye_set(wp_proj *p, const wp_fisheye *f, wp_error *err);
/* Reads them back with the defaults resolved (radius: for the polynomial,
 * ρ(θmax)). */
void wp_fisheye_get(const wp_proj *p, wp_fisheye *f);

/* An image circle found in a photograph. */
typedef struct wp_circle {
    double cx, cy, radius; /* pixels, area convention */
    double rms;            /* RMS distance of the supporting edge points, px */
    /* The share of the rim, where the frame shows it, on which a sharp
     * edge was found on this circle (0 … 1): 1 for a clean circle, lower
     * where trees, buildings, the ground or a sun hide it. */
    double coverage;
    /* How far the circle can be trusted (0 … 1): the coverage, lowered
     * when the edges scatter about it or the supporting arcs are few. */
    double confidence;
} wp_circle;

/* Below this confidence wp_fisheye_find_circle refuses the circle. */
#define WP_CIRCLE_MIN_CONFIDENCE 0.5

/* Finds the image circle of a circular fisheye: the bright disc in a dark
 * surround. The surround's level and noise are taken from the image's
 * corners (which must be outside the circle). A first circle comes from
 * the first lit pixels of every row and column (from both ends); then the
 * outermost ring that sharp edges (1 to some 30 px wide, so a lens's
 * soft rim counts) draw round most rays is the image circle, refitted on
 * the edge points along 1440 rays that lie on it. It is the edge of what
 * the lens sees, which is the 90° circle only for a 180° lens: a lens
 * that sees past the horizon needs its field (--fov, or a lens file's). A sun, its bloom or a smear column, a halo
 * round the lens, trees, buildings and the ground hiding parts of the rim
 * are each a minority of rays the fit ignores; vignetting only lowers the
 * level inside. Edges on the frame's own border are not the circle's, so
 * circles cut by the frame are found as well.
 *
 * Fills *c (also on WP_ERR_DATA after a fit, for reports). WP_ERR_DATA
 * when there is no dark surround, too few edge points, or the circle is
 * doubtful (confidence below WP_CIRCLE_MIN_CONFIDENCE): the message says
 * so and names --center and --radius. */
wp_status wp_fisheye_find_circle(const wp_image *img, wp_circle *c, wp_error *err);

/* One fixed camera's circle from its frames' own (a batch): the median of
 * the n circles' centres and radii, each taken alone, so that frames whose
 * sun, cloud or darkness misled their fit do not move it (rms 0,
 * coverage and confidence 1; all zero for n = 0). A frame's own circle is
 * off it when wp_circle_distance (the larger of the centres' distance and
 * the radii's difference, px) exceeds wp_circle_tolerance (2 px, or 0.5 %
 * of the radius). */
void wp_circle_median(const wp_circle *c, int n, wp_circle *out);
double wp_circle_distance(const wp_circle *a, const wp_circle *b);
double wp_circle_tolerance(const wp_circle *c);

/* Calibration maps (calib.c): per pixel, the zenith angle and the azimuth
 * (from north, through east) in degrees of what it sees, in the first
 * channel of two images of the photograph's size; a pixel is not
 * calibrated where either is negative, NaN or out of range. */
typedef struct wp_calib_error {
    size_t pixels;           /* calibrated pixels compared (a subsample) */
    double median, p95, max; /* angle between the maps' and the lens's
                                directions, degrees */
} wp_calib_error;

/* Maps read as integers become degrees: value × scale, with the type's
 * largest value (255, 65535) marking pixels not calibrated (NaN), as
 * calibration tools write them. Float maps are multiplied by scale when
 * it is positive and left alone otherwise. WP_ERR_USAGE for an integer
 * map without a scale. */
wp_status wp_calibration_scale(wp_image *map, double scale, wp_error *err);

/* The polynomial lens (centre, north, coefficients, field) that best
 * fits the maps, its axis the zenith; *fit its error against them. */
wp_status wp_calibration_fit(const wp_image *zen, const wp_image *azi, wp_fisheye *f,
                             wp_calib_error *fit, wp_error *err);

/* The error of lens p (bound to the maps' size) against the maps. */
wp_status wp_calibration_measure(const wp_proj *p, const wp_image *zen, const wp_image *azi,
                                 wp_calib_error *out, wp_error *err);

/* Lens files (lensfile.c): a fisheye's geometry as JSON, what every
 * fisheye tool reads (--lens-file) and writes (--write-lens):
 *
 *   { "model": "polynomial",          equidistant, equisolid, orthographic,
 *                                     stereographic or polynomial
 *     "center": [1210.09, 1032.53],   pixels from the top left, area
 *                                     convention (pixel centres at i + ½)
 *     "radius": 825.4,                of the image circle at fov / 2, px
 *     "fov": 180,                     degrees across the circle
 *     "north": 134.96,                azimuth of the image's up direction
 *     "tilt": [0, 0],                 pitch and roll of the camera, degrees,
 *                                     as --rotate 0,PITCH,ROLL corrects it
 *     "coefficients": [c1, c2, …],    polynomial: ρ px = c1·θ + c2·θ² + …
 *     "fit": { … } }                  optional: how well it fits (ignored)
 *
 * Unknown keys are ignored. */
typedef struct wp_lens {
    const wp_proj_class *cls; /* a lens class */
    wp_fisheye f;
    bool center;              /* the file gave the centre */
    double tilt[2];           /* pitch, roll (degrees) */
} wp_lens;

void wp_lens_init(wp_lens *l); /* equidistant, 180°, nothing given */
wp_status wp_lens_parse(wp_lens *l, const char *text, const char *name, wp_error *err);
wp_status wp_lens_read(wp_lens *l, const char *path, wp_error *err);
/* l (and fit, when not NULL, as "fit") as one line of JSON, numbers with
 * `digits` significant digits, into buf (snprintf's rules; returns the
 * length it needs). */
size_t wp_lens_format(const wp_lens *l, const wp_calib_error *fit, int digits, char *buf,
                      size_t size);
/* The lens of a fisheye a worldproj tool made (cube2omnimax's dome
 * masters, envgen's fisheyes): false unless worldproj:projection names a
 * lens. Fills the class, the circle (worldproj:circle, l->center true;
 * else the image's centre and half its shorter side), north, field, the
 * coefficients of a worldproj:lens-file of the same model, and the tilt
 * (worldproj:tilt, a dome's lean toward its front, else the lens file's):
 * the pitch and roll that --rotate 0,PITCH,ROLL gives on reading. */
bool wp_lens_from_meta(const wp_meta *m, int width, int height, wp_lens *l);
/* Writes l (and fit) to path, atomically, with 17 digits. */
wp_status wp_lens_write(const wp_lens *l, const wp_calib_error *fit, const char *path,
                        wp_error *err);

/* The sun's position (sun.c: NREL's SPA, Reda & Andreas 2004, ±0.0003°
 * from the year −2000 to 6000). A time is its civil date and time in a
 * zone `timezone` hours east of UT (0 for UTC), with ΔUT1 = UT1 − UTC
 * (seconds, |ΔUT1| < 1; 0 is within 0.004°) and ΔT = TT − UT1 (seconds;
 * about 69 s in the 2020s). */
typedef struct wp_sun_time {
    int year, month, day, hour, minute;
    double second, timezone, delta_ut1, delta_t;
} wp_sun_time;

typedef struct wp_site {
    double latitude, longitude; /* degrees, north and east positive */
    double elevation;           /* metres */
    double pressure;            /* mbar; ≤ 0: 1010 */
    double temperature;         /* °C; NaN: 10 */
} wp_site;

/* Fills the topocentric zenith angle (refraction included) and the
 * azimuth from north through east, degrees. WP_ERR_USAGE out of range. */
wp_status wp_sun_position(const wp_sun_time *t, const wp_site *site, double *zenith,
                          double *azimuth, wp_error *err);

/* Self-calibration from the sun (suncal.c). wp_sun_find: the sun in a
 * frame, the centroid of the brightest pixels inside circle c when they
 * form one small disc; WP_ERR_DATA when they do not (cloud, no sun). */
wp_status wp_sun_find(const wp_image *img, const wp_circle *c, double *x, double *y,
                      wp_error *err);

/* One frame's sun: where it is in the frame, and where it truly is
 * (wp_sun_position), degrees. */
typedef struct wp_sun_obs {
    double x, y, zenith, azimuth;
} wp_sun_obs;

/* Fits the camera to m sun observations from frames of width × height:
 * the polynomial lens of `degree` (1 … 5) coefficients, its centre, north
 * and tilt (pitch, roll as --rotate 0,PITCH,ROLL corrects it), starting
 * from *lens (centre, north (NaN: unknown, searched), tilt, and its
 * coefficients or, without, the equidistant law of its radius and
 * field); *lens gets the fit and
 * residual[i] (when not NULL) frame i's error in degrees. */
wp_status wp_sun_calibrate(const wp_sun_obs *obs, int m, int width, int height, int degree,
                           wp_lens *lens, double *residual, wp_error *err);

/* The outputs of sky batches (sky.c): the horizon panorama (wp_proj_horizon,
 * a latlong band between two altitudes), the cloud plane (wp_proj_cloudplane,
 * the sky on a horizontal plane `cloud_height` metres up, seen from below:
 * north up, east left) and the keogram's column (wp_proj_meridian). */
typedef struct wp_sky_view {
    const wp_proj_class *cls;
    double altitudes[2];     /* horizon: lower, upper, degrees (0, 45) */
    double cloud_height;     /* cloud plane: metres (1000) */
    double extent;           /* cloud plane: metres across the width; 0: 10 heights */
    double metres_per_pixel; /* cloud plane: 0: extent / width */
} wp_sky_view;

void wp_sky_view_init(wp_sky_view *v, const wp_proj_class *cls);
bool wp_sky_view_is(const wp_proj_class *cls);
/* Binds *out to v's parameters and size: size_w × size_h when given (> 0;
 * the horizon: size_w alone is its height, the width keeping pixels
 * square; the cloud plane: square), else from the cloud plane's extent
 * and metres per pixel, else keeping the resolution of lens (a fisheye
 * projection, or NULL) at the horizon. The meridian is one pixel wide.
 * WP_ERR_USAGE for parameters out of range, naming the option. */
wp_status wp_sky_view_proj(const wp_sky_view *v, const wp_proj *lens, int size_w, int size_h,
                           wp_proj *out, wp_error *err);
/* worldproj:altitudes (horizon: "LOW,HIGH" degrees); worldproj:cloud-height,
 * worldproj:metres-per-pixel and worldproj:extent ("WIDTH,HEIGHT" metres)
 * for the cloud plane. */
wp_status wp_sky_view_tag(const wp_proj *p, wp_meta *meta, wp_error *err);

/* The parameters a horizon band or cloud plane file's metadata give
 * (wp_sky_view_tag's), into param (a wp_proj's or wp_envmap_kind's); the
 * others' untouched, as are those the metadata lack or give out of range. */
void wp_sky_view_from_meta(const wp_meta *m, const wp_proj_class *cls,
                           double param[WP_PROJ_MAX_PARAMS]);

/* A keogram: n columns (renders of wp_proj_meridian, of one height and
 * channel count) side by side in the order of their times (UTC seconds;
 * equal times keep their order). order_out (n ints, may be NULL) gets the
 * column index at each position. Its metadata label the time axis:
 * worldproj:keogram-start, -end (ISO 8601 UTC) and -ticks ("X=TIME,..."
 * for up to five columns, X the column's centre in pixels). */
wp_status wp_keogram_assemble(wp_image **out, wp_image *const columns[], const double times[],
                              int n, int *order_out, wp_error *err);

/* Seconds since 1970-01-01 UTC of t (its timezone applied); and a UTC
 * time as ISO 8601 ("2026-06-21T04:30:05Z", milliseconds when not whole). */
double wp_sun_time_unix(const wp_sun_time *t);
/* A UTC time from a file's name (its directories left out) by a pattern:
 * %Y (4 digits), %m %d %H %M %S (2 each) among literal characters, at the
 * first place in the name where it matches (the fields it lacks: January
 * 1st, 00:00:00). False when it matches nowhere or the pattern has
 * another % field. */
bool wp_time_from_name(const char *path, const char *pattern, wp_sun_time *t);
void wp_time_iso(double unix_seconds, char *buf, size_t size);

/* A photograph's time from its EXIF DateTimeOriginal, with
 * SubSecTimeOriginal's fraction and OffsetTimeOriginal's zone (JPEG or
 * TIFF files): true when it has one; *zoned says whether the offset was
 * there (without it the time is the camera clock's, taken as UTC). */
bool wp_exif_time(const char *path, wp_sun_time *t, bool *zoned);

/* The ground of a cube or panorama made from a sky photograph: out[i]
 * (premultiplied, with alpha 0 where the photograph saw nothing) gains,
 * where its alpha leaves room, the render mirrored[i] of the same output
 * with the photograph reflected in the horizon (its alpha the ground's
 * share of each pixel): the reflection's colour (colour NULL) or the
 * linear colour given (black: 0, 0, 0). */
wp_status wp_ground_composite(wp_image *const out[], wp_image *const mirrored[], int count,
                              const float colour[3], wp_error *err);

/* Adds an alpha channel to img in place (when it has none): 1 where p (of
 * img's size) has a direction at the pixel's centre, 0 elsewhere, with the
 * colour there set to 0 (colour is premultiplied), so that what is
 * rendered from it carries alpha 0 where nothing was seen. No-op when img
 * already has alpha. */
wp_status wp_image_add_coverage_alpha(wp_image *img, const wp_proj *p,
                                      wp_error *err);

/* The EXIF orientation (1 … 8) of a JPEG file, 1 when it has none or is
 * not a JPEG. OpenImageIO reports it on read as "Orientation" but does not
 * apply it; wp_image_reorient does. */
int wp_exif_orientation(const char *path);
/* Turns img (in place) so that orientation `o` (EXIF 1 … 8) becomes 1. */
wp_status wp_image_reorient(wp_image *img, int o, wp_error *err);

#ifdef __cplusplus
}
#endif
#endif
