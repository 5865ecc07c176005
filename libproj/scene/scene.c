/* scene.c — the built-in environments (see wp_scene.h).
 *
 * The grid's labels are drawn with a 5 × 7 bitmap font in the plane
 * tangent to each axis, oriented as that cube face is seen from inside in
 * OpenEXR's layout, so a correct conversion shows every label upright and
 * unmirrored and a wrong one shows it turned or flipped.
 */
#include "wp_scene.h"

#include <math.h>
#include <string.h>

static const char *const names[WP_SCENE_COUNT] = {"grid", "sky", "gradient",
                                                  "directions", "detail"};

const char *wp_scene_name(wp_scene_kind k)
{
    return (unsigned)k < WP_SCENE_COUNT ? names[k] : "unknown";
}

int wp_scene_parse(const char *name)
{
    for (int i = 0; i < WP_SCENE_COUNT; i++)
        if (strcmp(name, names[i]) == 0)
            return i;
    return -1;
}

static const wp_gradient_stop default_stops[] = {
    {-90, {0.04f, 0.03f, 0.02f}}, {-10, {0.30f, 0.24f, 0.18f}},
    {0, {0.95f, 0.88f, 0.75f}},   {6, {0.75f, 0.82f, 0.95f}},
    {90, {0.10f, 0.22f, 0.65f}},
};

void wp_direction_from_azel(double d[3], double az, double el)
{
    double a = az * M_PI / 180, e = el * M_PI / 180;
    d[0] = -sin(a) * cos(e);
    d[1] = sin(e);
    d[2] = cos(a) * cos(e);
}

void wp_scene_set_sun(wp_scene *s, double azimuth, double elevation)
{
    wp_direction_from_azel(s->sun_dir, azimuth, elevation);
}

void wp_scene_init(wp_scene *s, wp_scene_kind kind)
{
    memset(s, 0, sizeof *s);
    s->kind = kind;
    wp_scene_set_sun(s, 135, 30);
    s->sun_radius = 0.27;
    s->sun_radiance = 20000;
    s->stops = (int)(sizeof default_stops / sizeof default_stops[0]);
    memcpy(s->stop, default_stops, sizeof default_stops);
}

void wp_gradient_eval(const wp_scene *s, double el, float rgb[3])
{
    const wp_gradient_stop *st = s->stop;
    int n = s->stops;
    if (el <= st[0].elevation) {
        memcpy(rgb, st[0].rgb, sizeof st[0].rgb);
        return;
    }
    for (int i = 1; i < n; i++) {
        if (el <= st[i].elevation) {
            double t = (el - st[i - 1].elevation) /
                       (st[i].elevation - st[i - 1].elevation);
            for (int c = 0; c < 3; c++)
                rgb[c] = (float)((1 - t) * st[i - 1].rgb[c] + t * st[i].rgb[c]);
            return;
        }
    }
    memcpy(rgb, st[n - 1].rgb, sizeof st[0].rgb);
}

/* Glyphs 5 wide, 7 tall, top row first, bit 4 the leftmost column. */
static const unsigned char glyph_plus[7] = {0x00, 0x04, 0x04, 0x1f, 0x04, 0x04, 0x00};
static const unsigned char glyph_minus[7] = {0x00, 0x00, 0x00, 0x1f, 0x00, 0x00, 0x00};
static const unsigned char glyph_x[7] = {0x11, 0x11, 0x0a, 0x04, 0x0a, 0x11, 0x11};
static const unsigned char glyph_y[7] = {0x11, 0x11, 0x0a, 0x04, 0x04, 0x04, 0x04};
static const unsigned char glyph_z[7] = {0x1f, 0x01, 0x02, 0x04, 0x08, 0x10, 0x1f};

/* Axis, right and up of each face's label, as the face is seen from inside
 * in OpenEXR's layout (right = U, up = −V of wp_proj.h's table). */
static const double label_frame[6][3][3] = {
    {{1, 0, 0}, {0, 0, 1}, {0, 1, 0}},   {{-1, 0, 0}, {0, 0, -1}, {0, 1, 0}},
    {{0, 1, 0}, {1, 0, 0}, {0, 0, 1}},   {{0, -1, 0}, {1, 0, 0}, {0, 0, -1}},
    {{0, 0, 1}, {-1, 0, 0}, {0, 1, 0}},  {{0, 0, -1}, {1, 0, 0}, {0, 1, 0}},
};

static const float axis_colour[6][3] = {
    {0.80f, 0.15f, 0.12f}, {0.10f, 0.55f, 0.55f}, {0.20f, 0.70f, 0.20f},
    {0.55f, 0.15f, 0.55f}, {0.15f, 0.30f, 0.85f}, {0.65f, 0.60f, 0.10f},
};

#define CELL 0.03 /* glyph cell size in tangent units (≈ 1.7°) */

/* 1 for ink, 0 for the label's dark box, -1 outside the label. */
static int label_ink(int face, const double d[3])
{
    const double(*fr)[3] = label_frame[face];
    double ma = d[0] * fr[0][0] + d[1] * fr[0][1] + d[2] * fr[0][2];
    if (ma <= 0)
        return -1;
    double s = (d[0] * fr[1][0] + d[1] * fr[1][1] + d[2] * fr[1][2]) / ma;
    double t = (d[0] * fr[2][0] + d[1] * fr[2][1] + d[2] * fr[2][2]) / ma;
    /* Two glyphs and a one-column gap: 11 × 7 cells, with a margin of 1. */
    double gx = s / CELL + 5.5, gy = 3.5 - t / CELL;
    if (gx < -1 || gx >= 12 || gy < -1 || gy >= 8)
        return -1;
    if (gx < 0 || gy < 0 || gx >= 11 || gy >= 7)
        return 0;
    int col = (int)gx, row = (int)gy;
    const unsigned char *g;
    if (col < 5)
        g = (face & 1) ? glyph_minus : glyph_plus;
    else if (col == 5)
        return 0;
    else {
        g = face < 2 ? glyph_x : (face < 4 ? glyph_y : glyph_z);
        col -= 6;
    }
    return (g[row] >> (4 - col)) & 1;
}

static void grid(const double d[3], float *rgb)
{
    double ax = fabs(d[0]), ay = fabs(d[1]), az = fabs(d[2]);
    int face = (ax >= ay && ax >= az) ? (d[0] >= 0 ? 0 : 1)
               : (ay >= az)           ? (d[1] >= 0 ? 2 : 3)
                                      : (d[2] >= 0 ? 4 : 5);
    int ink = label_ink(face, d);
    if (ink >= 0) {
        float v = ink ? 1.0f : 0.02f;
        rgb[0] = rgb[1] = rgb[2] = v;
        return;
    }
    memcpy(rgb, axis_colour[face], sizeof axis_colour[face]);
    double lat = asin(fmax(-1.0, fmin(1.0, d[1]))) * 180 / M_PI;
    double lon = atan2(d[0], d[2]) * 180 / M_PI;
    double dlat = fabs(lat / 15 - floor(lat / 15 + 0.5)) * 15;
    double dlon = fabs(lon / 15 - floor(lon / 15 + 0.5)) * 15 * cos(lat * M_PI / 180);
    double w = (fabs(lon) < 0.3 || fabs(lat) < 0.3) ? 0.5 : 0.25;
    if (fabs(lat) < 89 && (dlat < w || dlon < w))
        rgb[0] = rgb[1] = rgb[2] = 0.9f;
}

static void sky(const wp_scene *s, const double d[3], float *rgb)
{
    double el = asin(fmax(-1.0, fmin(1.0, d[1])));
    double c = d[0] * s->sun_dir[0] + d[1] * s->sun_dir[1] + d[2] * s->sun_dir[2];
    double ang = acos(fmax(-1.0, fmin(1.0, c)));
    if (ang <= s->sun_radius * M_PI / 180) {
        rgb[0] = s->sun_radiance;
        rgb[1] = 0.96f * s->sun_radiance;
        rgb[2] = 0.90f * s->sun_radiance;
        return;
    }
    if (el < 0) {
        double t = fmin(1.0, -el / 0.35);
        rgb[0] = (float)(0.32 - 0.17 * t);
        rgb[1] = (float)(0.27 - 0.15 * t);
        rgb[2] = (float)(0.20 - 0.12 * t);
        return;
    }
    double t = sqrt(sin(el));
    double glow = 1.0 + 3.0 * exp(-ang * ang / 0.02) + 0.6 * exp(-ang * ang / 0.5);
    rgb[0] = (float)(((1 - t) * 0.95 + t * 0.25) * glow);
    rgb[1] = (float)(((1 - t) * 0.95 + t * 0.45) * glow);
    rgb[2] = (float)(((1 - t) * 1.00 + t * 0.95) * glow);
}

/* The detail scene's suns (directions, normalised at use), each about 1°
 * from a place where filters meet a seam, so that their footprints cross
 * it without the sun itself lying in a seam's measuring band: the +X/+Z
 * cube edge, the cube corner +X+Y+Z, the latlong seam (−Z), the north
 * pole; and one on the horizon away from every edge. */
static const double detail_sun[5][3] = {
    {1, 0, 0.96}, {1, 0.97, 0.94}, {0.02, 0.1, -1}, {0.01, 1, 0.02}, {-0.4, 0.0, 1},
};
#define DETAIL_SUN_COS 0.99999048 /* cos 0.25°: the suns' radius */
#define DETAIL_SUN 100.0f
#define DETAIL_CHECK 0.3          /* degrees */

int wp_scene_detail_suns(double dirs[][3], int max, double *radius)
{
    int n = (int)(sizeof detail_sun / sizeof detail_sun[0]);
    for (int k = 0; k < n && k < max; k++) {
        const double *s = detail_sun[k];
        double len = sqrt(s[0] * s[0] + s[1] * s[1] + s[2] * s[2]);
        for (int i = 0; i < 3; i++)
            dirs[k][i] = s[i] / len;
    }
    *radius = acos(DETAIL_SUN_COS);
    return n;
}

static void detail(const double d[3], float *rgb)
{
    for (int k = 0; k < 5; k++) {
        const double *s = detail_sun[k];
        double n = sqrt(s[0] * s[0] + s[1] * s[1] + s[2] * s[2]);
        if ((d[0] * s[0] + d[1] * s[1] + d[2] * s[2]) / n >= DETAIL_SUN_COS) {
            rgb[0] = DETAIL_SUN;
            rgb[1] = 0.9f * DETAIL_SUN;
            rgb[2] = 0.8f * DETAIL_SUN;
            return;
        }
    }
    double lat = asin(fmax(-1.0, fmin(1.0, d[1]))) * 180 / M_PI;
    double lon = atan2(d[0], d[2]) * 180 / M_PI;
    /* Lines first: 0.1° wide (across, so longitude lines narrow in
     * longitude by cos lat), stopped short of the poles. */
    double dlat = fabs(lat / 10 - floor(lat / 10 + 0.5)) * 10;
    double dlon = fabs(lon / 10 - floor(lon / 10 + 0.5)) * 10 * cos(lat * M_PI / 180);
    if (dlat < 0.05 || (fabs(lat) < 80 && dlon < 0.05)) {
        rgb[0] = rgb[1] = rgb[2] = 1.5f;
        return;
    }
    /* Checks of 0.3°, their sides at 30° to the meridians: in (lon, lat)
     * within 60° of the horizon, in each pole's gnomonic plane (tangent
     * units per 0.3°) beyond. Turned, because a cube edge lies on a
     * meridian (±45°, ±135°) or in a pole's plane along an axis (the top
     * and bottom faces' sides): checks whose sides were meridians, or at
     * 45° to them, with a size dividing 45°, put the same part of the
     * pattern (a boundary, a row of corners) along every edge, and a band
     * of pixels beside an edge then measured that part of the pattern,
     * not the seam. At 30° (tan 30° is irrational) the corners'
     * longitudes are spread evenly: no meridian passes through more of
     * them than another. */
    const double ca = 0.86602540378443865, sa = 0.5; /* cos, sin 30° */
    double u = lon, v = lat, side = DETAIL_CHECK;
    if (fabs(lat) >= 60) {
        double ay = fabs(d[1]);
        u = d[0] / ay, v = d[2] / ay;
        side = tan(DETAIL_CHECK * M_PI / 180);
    }
    long ci = (long)floor((ca * u + sa * v) / side);
    long cj = (long)floor((ca * v - sa * u) / side);
    double check = ((ci + cj) & 1) ? 1.0 : 0.45;
    /* The sky: pale at the horizon, blue at the zenith, brown below. */
    double r, g, b;
    if (d[1] >= 0) {
        double t = sqrt(d[1]);
        r = (1 - t) * 0.95 + t * 0.25;
        g = (1 - t) * 0.95 + t * 0.45;
        b = (1 - t) * 1.00 + t * 0.95;
    } else {
        double t = fmin(1.0, -d[1] / 0.35);
        r = 0.60 - 0.30 * t;
        g = 0.50 - 0.28 * t;
        b = 0.40 - 0.24 * t;
    }
    rgb[0] = (float)(r * check);
    rgb[1] = (float)(g * check);
    rgb[2] = (float)(b * check);
}

void wp_scene_eval(const void *scene, const double dir[3], float *rgb)
{
    const wp_scene *s = scene;
    double n = sqrt(dir[0] * dir[0] + dir[1] * dir[1] + dir[2] * dir[2]);
    double d[3] = {dir[0] / n, dir[1] / n, dir[2] / n};
    switch (s->kind) {
    case WP_SCENE_GRID:
        grid(d, rgb);
        break;
    case WP_SCENE_SKY:
        sky(s, d, rgb);
        break;
    case WP_SCENE_GRADIENT:
        wp_gradient_eval(s, asin(fmax(-1.0, fmin(1.0, d[1]))) * 180 / M_PI, rgb);
        break;
    case WP_SCENE_DETAIL:
        detail(d, rgb);
        break;
    case WP_SCENE_DIRECTIONS:
    default:
        for (int i = 0; i < 3; i++)
            rgb[i] = (float)d[i];
        break;
    }
}
