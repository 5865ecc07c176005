/* lensfile.c — lens files: a fisheye's geometry as a small JSON object
 * (see wp_lens_read in wp_fisheye.h), read and written here.
 *
 * The reader is a minimal JSON parser for what a lens file holds: one
 * object whose values are numbers, strings, arrays of numbers and nested
 * objects (skipped, as is any key it does not know, so files may carry
 * notes and the fit's report). Numbers go through strtod, strings may
 * not hold escapes other than \" and \\. The writer prints one line, every
 * number with 17 significant digits, so a file read back gives the same
 * lens; outputs carry the same line, shorter, as worldproj:lens-file.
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
                                    "orthographic, stereographic, polynomial)", ps.name, m);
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
    if (l->cls == &wp_proj_polynomial && l->f.ncoef == 0)
        return bad(&ps, "a polynomial lens needs \"coefficients\"");
    if (l->cls != &wp_proj_polynomial)
        l->f.ncoef = 0;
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
