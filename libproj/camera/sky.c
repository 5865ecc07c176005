/* sky.c — the outputs of a sky camera's batches: the horizon panorama
 * and the cloud plane (projections proj_horizon.c and proj_cloudplane.c,
 * bound here to their parameters, sizes and metadata), the keogram's
 * column (proj_meridian.c) and the keogram assembled from columns in
 * time order, with the frames' times as UTC seconds and ISO 8601 labels.
 *
 * Default sizes keep the lens's angular resolution at the horizon, as
 * every other output does: a band Δ degrees high is Δ / (degrees per
 * pixel) rows, 360 / Δ times as wide; the cloud plane and the meridian
 * are as many pixels across as the half cube would be (180° / degrees
 * per pixel).
 */
#include "wp_fisheye.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

void wp_sky_view_init(wp_sky_view *v, const wp_proj_class *cls)
{
    memset(v, 0, sizeof *v);
    v->cls = cls;
    v->altitudes[0] = 0;
    v->altitudes[1] = 45;
    v->cloud_height = 1000;
}

bool wp_sky_view_is(const wp_proj_class *cls)
{
    return cls == &wp_proj_horizon || cls == &wp_proj_cloudplane || cls == &wp_proj_meridian;
}

static double lens_degrees_per_pixel(const wp_proj *lens)
{
    if (!lens || !wp_fisheye_is(lens->cls))
        return 0.25;
    wp_fisheye f;
    wp_fisheye_get(lens, &f);
    return f.radius > 0 ? f.fov / (2 * f.radius) : 0.25;
}

static int rounded(double x)
{
    return x < 1 ? 1 : x > 1 << 20 ? 1 << 20 : (int)lround(x);
}

wp_status wp_sky_view_proj(const wp_sky_view *v, const wp_proj *lens, int size_w, int size_h,
                           wp_proj *out, wp_error *err)
{
    double dpp = lens_degrees_per_pixel(lens);
    int w = 0, h = 0;
    wp_status s;
    if (v->cls == &wp_proj_horizon) {
        double lo = v->altitudes[0], hi = v->altitudes[1];
        if (!(lo >= -90 && hi <= 90 && lo < hi))
            return wp_error_set(err, WP_ERR_USAGE,
                                "altitudes %g to %g: give two from -90 to 90, the lower "
                                "first (--altitudes)", lo, hi);
        h = size_h > 0 ? size_h : size_w > 0 ? size_w : rounded((hi - lo) / dpp);
        w = size_h > 0 && size_w > 0 ? size_w : rounded(h * 360.0 / (hi - lo));
        if ((s = wp_proj_init(out, v->cls, w, h, err)) != WP_OK)
            return s;
        out->param[0] = lo;
        out->param[1] = hi;
        out->param[2] = 1;
        return WP_OK;
    }
    if (v->cls == &wp_proj_cloudplane) {
        double ht = v->cloud_height, ext = v->extent, mpp = v->metres_per_pixel;
        if (!(ht > 0 && isfinite(ht)))
            return wp_error_set(err, WP_ERR_USAGE, "cloud height %g m: give a positive "
                                "height (--cloud-height)", ht);
        if (size_w > 0 && ext > 0 && mpp > 0)
            return wp_error_set(err, WP_ERR_USAGE, "the size, the extent and the metres "
                                "per pixel: give at most two (--size, --extent, "
                                "--metres-per-pixel)");
        if (size_w > 0)
            w = size_w, h = size_h > 0 ? size_h : size_w;
        else if (ext > 0 && mpp > 0)
            w = h = rounded(ext / mpp);
        else
            w = h = rounded(180 / dpp);
        if (!(mpp > 0))
            mpp = (ext > 0 ? ext : 10 * ht) / w;
        if ((s = wp_proj_init(out, v->cls, w, h, err)) != WP_OK)
            return s;
        out->param[0] = ht;
        out->param[1] = mpp;
        return WP_OK;
    }
    if (v->cls == &wp_proj_meridian) {
        h = size_h > 0 ? size_h : size_w > 0 ? size_w : rounded(180 / dpp);
        return wp_proj_init(out, v->cls, 1, h, err);
    }
    return wp_error_set(err, WP_ERR_USAGE, "%s is not a sky view", v->cls ? v->cls->name : "?");
}

wp_status wp_sky_view_tag(const wp_proj *p, wp_meta *meta, wp_error *err)
{
    char v[96];
    wp_status s = WP_OK;
    if (p->cls == &wp_proj_horizon) {
        snprintf(v, sizeof v, "%.17g,%.17g", p->param[0], p->param[1]);
        s = wp_meta_set(meta, "worldproj:altitudes", v, err);
    } else if (p->cls == &wp_proj_cloudplane) {
        snprintf(v, sizeof v, "%.17g", p->param[0]);
        if ((s = wp_meta_set(meta, "worldproj:cloud-height", v, err)) != WP_OK)
            return s;
        snprintf(v, sizeof v, "%.17g", p->param[1]);
        if ((s = wp_meta_set(meta, "worldproj:metres-per-pixel", v, err)) != WP_OK)
            return s;
        snprintf(v, sizeof v, "%.17g,%.17g", p->param[1] * p->width,
                 p->param[1] * p->height);
        s = wp_meta_set(meta, "worldproj:extent", v, err);
    }
    return s;
}

/* Days from 1970-01-01 of a proleptic Gregorian date (Hinnant's
 * days-from-civil). */
static long days_from_civil(long y, int m, int d)
{
    y -= m <= 2;
    long era = (y >= 0 ? y : y - 399) / 400;
    long yoe = y - era * 400;
    long doy = (153 * (m + (m > 2 ? -3 : 9)) + 2) / 5 + d - 1;
    long doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
    return era * 146097 + doe - 719468;
}

double wp_sun_time_unix(const wp_sun_time *t)
{
    return 86400.0 * (double)days_from_civil(t->year, t->month, t->day) +
           3600.0 * (t->hour - t->timezone) + 60.0 * t->minute + t->second;
}

void wp_time_iso(double unix_seconds, char *buf, size_t size)
{
    double day = floor(unix_seconds / 86400);
    double sec = unix_seconds - 86400 * day;
    /* civil-from-days */
    long z = (long)day + 719468;
    long era = (z >= 0 ? z : z - 146096) / 146097;
    long doe = z - era * 146097;
    long yoe = (doe - doe / 1460 + doe / 36524 - doe / 146096) / 365;
    long doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    long mp = (5 * doy + 2) / 153;
    int d = (int)(doy - (153 * mp + 2) / 5 + 1);
    int m = (int)(mp < 10 ? mp + 3 : mp - 9);
    long y = yoe + era * 400 + (m <= 2);
    long ms = lround(sec * 1000);
    int hh = (int)(ms / 3600000), mm = (int)(ms / 60000 % 60);
    double ss = (ms % 60000) / 1000.0;
    if (ms % 1000)
        snprintf(buf, size, "%04ld-%02d-%02dT%02d:%02d:%06.3fZ", y, m, d, hh, mm, ss);
    else
        snprintf(buf, size, "%04ld-%02d-%02dT%02d:%02d:%02.0fZ", y, m, d, hh, mm, ss);
}

typedef struct order {
    double t;
    int i;
} order;

static int cmp_order(const void *a, const void *b)
{
    const order *x = a, *y = b;
    return x->t < y->t ? -1 : x->t > y->t ? 1 : x->i - y->i;
}

wp_status wp_keogram_assemble(wp_image **out, wp_image *const columns[], const double times[],
                              int n, int *order_out, wp_error *err)
{
    *out = NULL;
    if (n <= 0)
        return wp_error_set(err, WP_ERR_DATA, "a keogram needs at least one frame");
    int h = columns[0]->height, c = columns[0]->channels, w = 0;
    for (int i = 0; i < n; i++) {
        if (columns[i]->height != h || columns[i]->channels != c)
            return wp_error_set(err, WP_ERR_DATA, "keogram columns of different sizes "
                                "or channels (frame %d)", i + 1);
        if (!isfinite(times[i]))
            return wp_error_set(err, WP_ERR_DATA, "keogram frame %d has no time", i + 1);
        w += columns[i]->width;
    }
    order *o = malloc(sizeof *o * (size_t)n);
    int *x0 = malloc(sizeof *x0 * (size_t)n);
    if (!o || !x0) {
        free(o);
        free(x0);
        return wp_error_set(err, WP_ERR_INTERNAL, "out of memory for the keogram");
    }
    for (int i = 0; i < n; i++)
        o[i] = (order){times[i], i};
    qsort(o, (size_t)n, sizeof *o, cmp_order);
    wp_status s = wp_image_create_like(out, columns[o[0].i], w, h, err);
    for (int k = 0, x = 0; k < n && s == WP_OK; k++) {
        const wp_image *col = columns[o[k].i];
        for (int y = 0; y < h; y++)
            memcpy(wp_image_pixel(*out, x, y), wp_image_pixel(col, 0, y),
                   sizeof(float) * (size_t)c * (size_t)col->width);
        x0[k] = x;
        x += col->width;
        if (order_out)
            order_out[k] = o[k].i;
    }
    /* The time axis as metadata: the first and last column's times, and
     * up to five ticks "X=TIME" (X the tick column's centre, in pixels
     * from the left, area convention) spread evenly over the columns. */
    char a[40], b[40], v[WP_META_VALUE_SIZE];
    wp_time_iso(o[0].t, a, sizeof a);
    wp_time_iso(o[n - 1].t, b, sizeof b);
    if (s == WP_OK)
        s = wp_meta_set(&(*out)->meta, "worldproj:projection", "keogram", err);
    if (s == WP_OK)
        s = wp_meta_set(&(*out)->meta, "worldproj:keogram-start", a, err);
    if (s == WP_OK)
        s = wp_meta_set(&(*out)->meta, "worldproj:keogram-end", b, err);
    int ticks = n < 5 ? n : 5;
    size_t at = 0;
    v[0] = 0;
    for (int t = 0; t < ticks && s == WP_OK; t++) {
        int k = ticks > 1 ? (int)lround((double)t * (n - 1) / (ticks - 1)) : 0;
        wp_time_iso(o[k].t, a, sizeof a);
        double xc = x0[k] + 0.5 * columns[o[k].i]->width;
        at += (size_t)snprintf(v + at, sizeof v - at, "%s%g=%s", t ? "," : "", xc, a);
    }
    if (s == WP_OK)
        s = wp_meta_set(&(*out)->meta, "worldproj:keogram-ticks", v, err);
    if (s == WP_OK)
        s = wp_meta_set(&(*out)->meta, "worldproj:keogram-rows",
                        "the meridian from the north horizon (top) through the zenith to "
                        "the south horizon (bottom)", err);
    free(o);
    free(x0);
    if (s != WP_OK) {
        wp_image_destroy(*out);
        *out = NULL;
    }
    return s;
}

bool wp_time_from_name(const char *path, const char *pat, wp_sun_time *t)
{
    const char *base = strrchr(path, '/') ? strrchr(path, '/') + 1 : path;
    for (const char *start = base; *start; start++) {
        int v[6] = {0, 1, 1, 0, 0, 0};
        const char *p = pat, *q = start;
        bool ok = true;
        for (; *p && ok; p++) {
            if (*p != '%') {
                ok = *q++ == *p;
                continue;
            }
            const char *f = p[1] ? strchr("YmdHMS", p[1]) : NULL;
            if (!f)
                return false;
            p++;
            int digits = *p == 'Y' ? 4 : 2, x = 0;
            for (int k = 0; k < digits && ok; k++, q++) {
                ok = *q >= '0' && *q <= '9';
                x = 10 * x + (*q - '0');
            }
            v[f - "YmdHMS"] = x;
        }
        if (ok) {
            *t = (wp_sun_time){v[0], v[1], v[2], v[3], v[4], v[5], 0, 0, 69};
            return true;
        }
    }
    return false;
}

wp_status wp_ground_composite(wp_image *const out[], wp_image *const mirrored[], int count,
                              const float colour[3], wp_error *err)
{
    for (int i = 0; i < count; i++) {
        wp_image *a = out[i], *m = mirrored[i];
        int al = a->alpha, c = a->channels;
        if (al < 0)
            continue;
        if (m->width != a->width || m->height != a->height || m->channels != c)
            return wp_error_set(err, WP_ERR_INTERNAL, "the mirrored render is not the "
                                "output's size");
        for (int y = 0; y < a->height; y++)
            for (int x = 0; x < a->width; x++) {
                float *p = wp_image_pixel(a, x, y);
                const float *q = wp_image_pixel(m, x, y);
                /* The mirrored render sees below the horizon what the
                 * photograph saw above it; its alpha is the ground's share
                 * of the pixel, limited to what the photograph left. */
                float am = q[al], w = fminf(am, 1 - p[al]);
                if (!(w > 0) || !(am > 0))
                    continue;
                for (int k = 0; k < c; k++) {
                    if (k == al)
                        continue;
                    float g = !colour ? q[k] / am : k < 3 ? colour[k] : 0.0f;
                    p[k] += w * g;
                }
                p[al] += w;
            }
    }
    return WP_OK;
}

void wp_sky_view_from_meta(const wp_meta *m, const wp_proj_class *cls,
                           double param[WP_PROJ_MAX_PARAMS])
{
    const char *v;
    double a, b;
    char tail;
    if (cls == &wp_proj_horizon && (v = wp_meta_get(m, "worldproj:altitudes")) &&
        sscanf(v, "%lf,%lf%c", &a, &b, &tail) == 2 && a >= -90 && b <= 90 && a < b) {
        param[0] = a, param[1] = b, param[2] = 1;
    } else if (cls == &wp_proj_cloudplane) {
        if ((v = wp_meta_get(m, "worldproj:cloud-height")) && sscanf(v, "%lf%c", &a, &tail) == 1 &&
            a > 0 && isfinite(a))
            param[0] = a;
        if ((v = wp_meta_get(m, "worldproj:metres-per-pixel")) &&
            sscanf(v, "%lf%c", &b, &tail) == 1 && b > 0 && isfinite(b))
            param[1] = b;
    }
}
