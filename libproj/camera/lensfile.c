/* lensfile.c — lens files: a fisheye's geometry as a small JSON object
 * (see wp_lens_read in wp_fisheye.h), read and written here.
 *
 * The reader is a minimal JSON parser for what a lens file holds: one
 * object whose values are numbers, strings, arrays of numbers and nested
 * objects (skipped, as is any key it does not know, so files may carry
 * notes and the fit's report). Numbers go through strtod, strings may
 * not hold escapes other than \" and \\. The files calibration tools
 * export are read too, told apart by their contents: OpenCV's
 * cv::FileStorage (YAML or JSON) with K and D, whose pixel centres are on
 * integers (ours at i + ½: the centre gains ½), and OCamCalib's
 * calib_results.txt, whose centre is (row, column) from 0. The writer
 * prints one line, every number with 17 significant digits, so a file
 * read back gives the same lens; outputs carry the same line, shorter, as
 * worldproj:lens-file.
 */
#include "wp_fisheye.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

typedef struct parser {
    const char *p, *name;
    wp_error *err;
} parser;

static void skip(parser *ps)
{
    while (isspace((unsigned char)*ps->p))
        ps->p++;
}

static wp_status bad(parser *ps, const char *what)
{
    return wp_error_set(ps->err, WP_ERR_DATA, "%s: not a lens file: %s", ps->name, what);
}

static wp_status string(parser *ps, char *out, size_t size)
{
    skip(ps);
    if (*ps->p != '"')
        return bad(ps, "a string was expected");
    ps->p++;
    size_t n = 0;
    while (*ps->p && *ps->p != '"') {
        char c = *ps->p++;
        if (c == '\\' && *ps->p)
            c = *ps->p++;
        if (n + 1 < size)
            out[n++] = c;
    }
    if (*ps->p != '"')
        return bad(ps, "a string is not closed");
    ps->p++;
    out[n] = 0;
    return WP_OK;
}

static wp_status number(parser *ps, double *v)
{
    skip(ps);
    char *end;
    errno = 0;
    *v = strtod(ps->p, &end);
    if (end == ps->p || !isfinite(*v))
        return bad(ps, "a number was expected");
    ps->p = end;
    return WP_OK;
}

static wp_status numbers(parser *ps, double *v, int max, int *n)
{
    skip(ps);
    if (*ps->p != '[')
        return bad(ps, "an array of numbers was expected");
    ps->p++;
    *n = 0;
    skip(ps);
    if (*ps->p == ']') {
        ps->p++;
        return WP_OK;
    }
    for (;;) {
        double x;
        wp_status s = number(ps, &x);
        if (s != WP_OK)
            return s;
        if (*n == max)
            return bad(ps, "an array has too many numbers");
        v[(*n)++] = x;
        skip(ps);
        if (*ps->p == ',') {
            ps->p++;
            continue;
        }
        if (*ps->p == ']') {
            ps->p++;
            return WP_OK;
        }
        return bad(ps, "an array is not closed");
    }
}

/* Skips any value. */
static wp_status value(parser *ps, int depth)
{
    skip(ps);
    if (depth > 16)
        return bad(ps, "nested too deeply");
    char c = *ps->p;
    if (c == '"') {
        char tmp[8];
        return string(ps, tmp, sizeof tmp);
    }
    if (c == '{' || c == '[') {
        char close = c == '{' ? '}' : ']';
        ps->p++;
        skip(ps);
        if (*ps->p == close) {
            ps->p++;
            return WP_OK;
        }
        for (;;) {
            wp_status s;
            if (c == '{') {
                char key[64];
                if ((s = string(ps, key, sizeof key)) != WP_OK)
                    return s;
                skip(ps);
                if (*ps->p++ != ':')
                    return bad(ps, "':' was expected");
            }
            if ((s = value(ps, depth + 1)) != WP_OK)
                return s;
            skip(ps);
            if (*ps->p == ',') {
                ps->p++;
                continue;
            }
            if (*ps->p == close) {
                ps->p++;
                return WP_OK;
            }
            return bad(ps, "an object or array is not closed");
        }
    }
    if (!strncmp(ps->p, "true", 4) || !strncmp(ps->p, "null", 4)) {
        ps->p += 4;
        return WP_OK;
    }
    if (!strncmp(ps->p, "false", 5)) {
        ps->p += 5;
        return WP_OK;
    }
    double x;
    return number(ps, &x);
}

void wp_lens_init(wp_lens *l)
{
    *l = (wp_lens){.cls = &wp_proj_equidistant, .f = {.fov = 180}};
}

wp_status wp_lens_parse(wp_lens *l, const char *text, const char *name, wp_error *err)
{
    parser ps = {text, name ? name : "<lens>", err};
    wp_lens_init(l);
    wp_status s;
    bool model = false;
    skip(&ps);
    if (*ps.p != '{')
        return bad(&ps, "it does not start with '{'");
    ps.p++;
    skip(&ps);
    while (*ps.p != '}') {
        char key[64];
        if ((s = string(&ps, key, sizeof key)) != WP_OK)
            return s;
        skip(&ps);
        if (*ps.p++ != ':')
            return bad(&ps, "':' was expected");
        double v[WP_FISHEYE_MAX_COEF + 1];
        int n;
        if (!strcmp(key, "model")) {
            char m[64];
            if ((s = string(&ps, m, sizeof m)) != WP_OK)
                return s;
            const wp_proj_class *c = wp_proj_find(m);
            if (!c || !wp_fisheye_is(c))
                return wp_error_set(err, WP_ERR_DATA,
                                    "%s: unknown lens model '%s' (equidistant, equisolid, "
                                    "orthographic, stereographic, polynomial, "
                                    "opencv-fisheye, ocamcalib)", ps.name, m);
            l->cls = c;
            model = true;
        } else if (!strcmp(key, "center") || !strcmp(key, "tilt")) {
            if ((s = numbers(&ps, v, 2, &n)) != WP_OK)
                return s;
            if (n != 2)
                return bad(&ps, "center and tilt are two numbers");
            if (key[0] == 'c')
                l->f.cx = v[0], l->f.cy = v[1], l->center = true;
            else
                l->tilt[0] = v[0], l->tilt[1] = v[1];
        } else if (!strcmp(key, "coefficients")) {
            if ((s = numbers(&ps, v, WP_FISHEYE_MAX_COEF, &n)) != WP_OK)
                return s;
            l->f.ncoef = n;
            memcpy(l->f.coef, v, (size_t)n * sizeof *v);
        } else if (!strcmp(key, "radius") || !strcmp(key, "fov") || !strcmp(key, "north")) {
            if ((s = number(&ps, v)) != WP_OK)
                return s;
            *(key[0] == 'r' ? &l->f.radius : key[0] == 'f' ? &l->f.fov : &l->f.north) = v[0];
        } else if ((s = value(&ps, 0)) != WP_OK) {
            return s;
        }
        skip(&ps);
        if (*ps.p == ',') {
            ps.p++;
            skip(&ps);
        } else if (*ps.p != '}') {
            return bad(&ps, "',' or '}' was expected");
        }
    }
    if (!model)
        return bad(&ps, "it has no \"model\"");
    bool coefs = l->cls == &wp_proj_polynomial || l->cls == &wp_proj_opencv_fisheye ||
                 l->cls == &wp_proj_ocamcalib;
    if (l->cls == &wp_proj_polynomial && l->f.ncoef == 0)
        return bad(&ps, "a polynomial lens needs \"coefficients\"");
    if (!coefs)
        l->f.ncoef = 0;
    return WP_OK;
}

/* The numbers of the array after "data" that follows `key` (OpenCV's
 * FileStorage, YAML or JSON: "K: !!opencv-matrix ... data: [ ... ]" or
 * "\"K\": { ..., \"data\": [ ... ] }"); false when there is none. */
static bool opencv_matrix(const char *text, const char *const keys[], double *v, int max,
                          int *n)
{
    for (int k = 0; keys[k]; k++) {
        size_t len = strlen(keys[k]);
        for (const char *p = strstr(text, keys[k]); p; p = strstr(p + 1, keys[k])) {
            bool start = p == text || !(isalnum((unsigned char)p[-1]) || p[-1] == '_');
            const char *q = p + len;
            if (*q == '"')
                q++;
            while (*q == ' ' || *q == '\t')
                q++;
            if (!start || *q != ':')
                continue;
            const char *d = strstr(q, "data");
            const char *br = d ? strchr(d, '[') : NULL;
            if (!br)
                return false;
            parser ps = {br, "", NULL};
            wp_error e;
            ps.err = &e;
            return numbers(&ps, v, max, n) == WP_OK;
        }
    }
    return false;
}

/* OpenCV's fisheye calibration as cv::FileStorage writes it: K (3×3) and
 * D (k1 … k4), under those names or camera_matrix /
 * distortion_coefficients. OpenCV's pixel centres are on integers. */
static wp_status read_opencv(wp_lens *l, const char *text, const char *name, wp_error *err)
{
    static const char *const kk[] = {"K", "camera_matrix", "cameraMatrix", NULL};
    static const char *const dk[] = {"D", "distortion_coefficients", "dist_coeffs",
                                     "distCoeffs", NULL};
    double K[9], D[8];
    int nk, nd;
    if (!opencv_matrix(text, kk, K, 9, &nk) || nk != 9 ||
        !opencv_matrix(text, dk, D, 8, &nd) || nd != 4)
        return wp_error_set(err, WP_ERR_DATA,
                            "%s: an OpenCV file without a 3×3 K (camera_matrix) and a "
                            "fisheye D of four coefficients", name);
    if (!(K[0] > 0 && K[4] > 0) || K[3] != 0 || K[6] != 0 || K[7] != 0 || K[8] != 1)
        return wp_error_set(err, WP_ERR_DATA, "%s: K is not a camera matrix", name);
    wp_lens_init(l);
    l->cls = &wp_proj_opencv_fisheye;
    l->center = true;
    l->f.cx = K[2] + 0.5;
    l->f.cy = K[5] + 0.5;
    l->f.radius = 1; /* unused by the law; marks the centre as given */
    l->f.ncoef = 7;
    double c[7] = {K[0], D[0], D[1], D[2], D[3], K[4], K[1]};
    memcpy(l->f.coef, c, sizeof c);
    return WP_OK;
}

/* OCamCalib's calib_results.txt: after '#' comment lines, the direct
 * polynomial (its length, then a0 a1 …), the inverse one (skipped), the
 * centre as row and column from 0, the affine c d e, the image size. */
static wp_status read_ocamcalib(wp_lens *l, const char *text, const char *name,
                                wp_error *err)
{
    double v[64];
    int n = 0;
    for (const char *p = text; *p && n < 64;) {
        if (*p == '#') {
            p = strchr(p, '\n');
            if (!p)
                break;
            continue;
        }
        char *end;
        double x = strtod(p, &end);
        if (end == p) {
            p++;
            continue;
        }
        v[n++] = x;
        p = end;
    }
    int np = n > 0 ? (int)v[0] : 0;
    int ni = n > np + 1 ? (int)v[np + 1] : -1, at = np + 2 + ni;
    if (np < 2 || ni < 0 || n < at + 5 || v[0] != np || v[np + 1] != ni)
        return wp_error_set(err, WP_ERR_DATA, "%s: not an OCamCalib calib_results.txt", name);
    if (np > 5)
        return wp_error_set(err, WP_ERR_DATA,
                            "%s: a direct polynomial of %d terms (up to 5 are read)", name, np);
    wp_lens_init(l);
    l->cls = &wp_proj_ocamcalib;
    l->center = true;
    l->f.cy = v[at] + 0.5;     /* row */
    l->f.cx = v[at + 1] + 0.5; /* column */
    l->f.radius = 1;           /* unused by the law; marks the centre as given */
    l->f.ncoef = 8;
    for (int i = 0; i < np; i++)
        l->f.coef[i] = v[1 + i];
    l->f.coef[5] = v[at + 2];
    l->f.coef[6] = v[at + 3];
    l->f.coef[7] = v[at + 4];
    l->f.fov = 180;
    return WP_OK;
}

wp_status wp_lens_read(wp_lens *l, const char *path, wp_error *err)
{
    FILE *fp = fopen(path, "rb");
    if (!fp)
        return wp_error_set(err, WP_ERR_NOINPUT, "%s: %s", path, strerror(errno));
    char buf[65536];
    size_t n = fread(buf, 1, sizeof buf - 1, fp);
    bool more = !feof(fp) && fgetc(fp) != EOF;
    fclose(fp);
    if (more)
        return wp_error_set(err, WP_ERR_DATA, "%s: a lens file is under 64 KiB", path);
    buf[n] = 0;
    /* By their contents: OpenCV's FileStorage, OCamCalib's text, ours. */
    if (strstr(buf, "opencv-matrix") || !strncmp(buf, "%YAML", 5))
        return read_opencv(l, buf, path, err);
    if (strstr(buf, "#polynomial coefficients for the DIRECT mapping function"))
        return read_ocamcalib(l, buf, path, err);
    return wp_lens_parse(l, buf, path, err);
}

size_t wp_lens_format(const wp_lens *l, const wp_calib_error *fit, int digits, char *buf,
                      size_t size)
{
    size_t n = 0;
#define PUT(...)                                                                 \
    n += (size_t)snprintf(buf + (n < size ? n : size), n < size ? size - n : 0, \
                          __VA_ARGS__)
    PUT("{\"model\": \"%s\", \"center\": [%.*g, %.*g], \"radius\": %.*g, \"fov\": %.*g, "
        "\"north\": %.*g, \"tilt\": [%.*g, %.*g]",
        l->cls->name, digits, l->f.cx, digits, l->f.cy, digits, l->f.radius, digits,
        l->f.fov, digits, l->f.north, digits, l->tilt[0], digits, l->tilt[1]);
    if (l->f.ncoef > 0) {
        PUT(", \"coefficients\": [");
        for (int i = 0; i < l->f.ncoef; i++)
            PUT("%s%.*g", i ? ", " : "", digits, l->f.coef[i]);
        PUT("]");
    }
    if (fit)
        PUT(", \"fit\": {\"pixels\": %zu, \"median_deg\": %.6g, \"p95_deg\": %.6g, "
            "\"max_deg\": %.6g}",
            fit->pixels, fit->median, fit->p95, fit->max);
    PUT("}");
#undef PUT
    return n;
}

wp_status wp_lens_write(const wp_lens *l, const wp_calib_error *fit, const char *path,
                        wp_error *err)
{
    char text[4096];
    wp_lens_format(l, fit, 17, text, sizeof text);
    /* Beside the target, renamed when complete: a failure leaves none. */
    char tmp[4096];
    if (snprintf(tmp, sizeof tmp, "%s.tmp%ld", path, (long)getpid()) >= (int)sizeof tmp)
        return wp_error_set(err, WP_ERR_CANTCREATE, "%s: the name is too long", path);
    FILE *fp = fopen(tmp, "w");
    if (!fp)
        return wp_error_set(err, WP_ERR_CANTCREATE, "%s: %s", path, strerror(errno));
    fprintf(fp, "%s\n", text);
    bool bad_write = ferror(fp) != 0;
    if (fclose(fp) != 0 || bad_write || rename(tmp, path) != 0) {
        int e = errno;
        remove(tmp);
        return wp_error_set(err, WP_ERR_IO, "%s: %s", path, strerror(e));
    }
    return WP_OK;
}

bool wp_lens_from_meta(const wp_meta *m, int width, int height, wp_lens *l)
{
    wp_lens_init(l);
    const char *v = wp_meta_get(m, "worldproj:projection");
    const wp_proj_class *c = v ? wp_proj_find(v) : NULL;
    if (!c || !wp_fisheye_is(c))
        return false;
    l->cls = c;
    double k[3];
    char tail;
    v = wp_meta_get(m, "worldproj:circle");
    l->center = v && sscanf(v, "%lf,%lf,%lf%c", &k[0], &k[1], &k[2], &tail) == 3 && k[2] > 0;
    l->f.cx = l->center ? k[0] : 0.5 * width;
    l->f.cy = l->center ? k[1] : 0.5 * height;
    l->f.radius = l->center ? k[2] : 0.5 * (width < height ? width : height);
    if ((v = wp_meta_get(m, "worldproj:north")))
        l->f.north = atof(v);
    if ((v = wp_meta_get(m, "worldproj:fov")) && atof(v) >= 1 && atof(v) <= 360)
        l->f.fov = atof(v);
    /* A calibrated lens comes whole, coefficients and tilt included. */
    wp_lens t;
    wp_error err;
    bool whole = (v = wp_meta_get(m, "worldproj:lens-file")) &&
                 wp_lens_parse(&t, v, "worldproj:lens-file", &err) == WP_OK && t.cls == c;
    if (whole && t.f.ncoef > 0) {
        l->f.ncoef = t.f.ncoef;
        memcpy(l->f.coef, t.f.coef, sizeof l->f.coef);
    }
    if (whole)
        memcpy(l->tilt, t.tilt, sizeof l->tilt);
    if ((v = wp_meta_get(m, "worldproj:tilt")) && fabs(atof(v)) <= 180)
        l->tilt[0] = atof(v);
    return true;
}
