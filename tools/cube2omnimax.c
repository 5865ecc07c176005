/* cube2omnimax — Omnimax and fulldome (dome-master) fisheye frames from a
 * world projection, filtered with EWA as Greene and Heckbert made them.
 *
 * Parse the lens, circle and dome options into a wp_dome (a preset, then
 * the options over it), bind it to the frame (wp_dome_bind: the lens
 * projection in fulldome orientation and the rotation view · tilt), render
 * through the engine (wp_resample_motion when the camera turns while the
 * shutter is open: --shutter), give pixels outside the circle alpha 0 (or the
 * background), tag and write; frames of a sequence through seq.c.
 */
#include "cli.h"
#include "seq.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

enum {
    OPT_PRESET = OPT_TOOL_BASE,
    OPT_LENS,
    OPT_FOV,
    OPT_COEF,
    OPT_TILT,
    OPT_CENTER,
    OPT_RADIUS,
    OPT_BACKGROUND,
    OPT_LENS_FILE
};

typedef struct options {
    const char *preset;
    const wp_proj_class *lens;
    double fov, tilt, cx, cy, radius;
    bool fov_given, tilt_given, center_given;
    int ncoef;
    double coef[WP_FISHEYE_MAX_COEF];
    bool background;
    float bg[3];
    const char *lens_file;
    seq_opts seq;
} options;

static options opt = {.preset = "domemaster"};

static const cli_option own[] = {
    {OPT_SIZE, "size", 's', "W|WxH",
     "frame width (the height follows from the preset), or WIDTHxHEIGHT; "
     "default keeps the input's angular resolution"},
    {OPT_ROTATE, "rotate", 'r', "YAW,PITCH,ROLL",
     "orientation of the dome in the world, in degrees: yaw turns its front "
     "to the right, pitch tips its axis back, roll tips it to the right"},
    {OPT_PRESET, "preset", 0, "NAME",
     "domemaster (square frame, centred inscribed 180-degree circle; the "
     "default) or omnimax (the 15/70 frame, circle as wide as the frame "
     "touching its bottom edge)"},
    {OPT_LENS, "lens", 0, "MODEL",
     "lens law: equidistant (the default), equisolid, stereographic, "
     "orthographic or polynomial (with --coefficients)"},
    {OPT_FOV, "fov", 0, "DEG", "field of view across the image circle (default 180, up to 360)"},
    {OPT_COEF, "coefficients", 0, "C1,C2,...",
     "polynomial lens: radius in pixels = C1*t + C2*t^2 + ... for t the angle "
     "from the axis in radians (up to 10)"},
    {OPT_TILT, "tilt", 0, "DEG",
     "dome tilt: the axis leans from the zenith toward the front by DEG (default 0)"},
    {OPT_CENTER, "center", 0, "X,Y",
     "centre of the image circle in pixels of the frame (default: the preset's)"},
    {OPT_RADIUS, "radius", 0, "R", "radius of the image circle in pixels (default: the preset's)"},
    {OPT_LENS_FILE, "lens-file", 0, "FILE",
     "the lens from a lens file (JSON, or OpenCV's or OCamCalib's calibration): "
     "model, coefficients, fov, centre, radius, tilt; options beside it win"},
    {OPT_BACKGROUND, "background", 0, "R,G,B",
     "linear colour outside the circle, opaque (default: transparent, alpha 0)"},
    SEQ_SHUTTER_OPTIONS,
    SEQ_OPTIONS,
    SEQ_MAP_OPTIONS,
    {0, NULL, 0, NULL, NULL},
};

static void parse_list(const char *name, const char *v, double *x, int max, int *n)
{
    const char *p = v;
    *n = 0;
    while (*p) {
        char *end;
        double c = strtod(p, &end);
        if (end == p || !isfinite(c) || *n == max || (*end && *end != ','))
            cli_usage_error("--%s: '%s' is not up to %d numbers separated by commas",
                            name, v, max);
        x[(*n)++] = c;
        p = *end ? end + 1 : end;
    }
    if (*n == 0)
        cli_usage_error("--%s: no numbers given", name);
}

static bool handle(void *ctx, int id, const char *v)
{
    (void)ctx;
    double xy[3];
    int n;
    wp_dome d;
    int h;
    switch (id) {
    case OPT_PRESET:
        if (wp_dome_preset(&d, v, 16, &h, NULL) != WP_OK)
            cli_usage_error("--preset: unknown preset '%s' (domemaster, omnimax)", v);
        opt.preset = v;
        return true;
    case OPT_LENS:
        opt.lens = wp_proj_find(v);
        if (!opt.lens || !wp_fisheye_is(opt.lens))
            cli_usage_error("--lens: unknown lens '%s' (equidistant, equisolid, "
                            "orthographic, stereographic, polynomial, opencv-fisheye, "
                            "ocamcalib)", v);
        return true;
    case OPT_FOV: opt.fov = seq_number("fov", v, 1, 360); opt.fov_given = true; return true;
    case OPT_COEF: parse_list("coefficients", v, opt.coef, WP_FISHEYE_MAX_COEF, &opt.ncoef); return true;
    case OPT_TILT: opt.tilt = seq_number("tilt", v, -180, 180); opt.tilt_given = true; return true;
    case OPT_CENTER:
        parse_list("center", v, xy, 3, &n);
        if (n != 2)
            cli_usage_error("--center: '%s' is not X,Y in pixels", v);
        opt.cx = xy[0];
        opt.cy = xy[1];
        opt.center_given = true;
        return true;
    case OPT_RADIUS: opt.radius = seq_number("radius", v, 1e-3, 1e7); return true;
    case OPT_BACKGROUND:
        parse_list("background", v, xy, 3, &n);
        if (n != 3)
            cli_usage_error("--background: '%s' is not R,G,B", v);
        for (int i = 0; i < 3; i++)
            opt.bg[i] = (float)xy[i];
        opt.background = true;
        return true;
    case OPT_LENS_FILE: opt.lens_file = v; return true;
    default: return seq_handle(&opt.seq, id, v);
    }
}

static const cli_tool tool = {
    .name = "cube2omnimax",
    .summary = "Render Omnimax and fulldome (dome-master) fisheye frames from a "
               "cube map or any world projection.",
    .usage = "[options] INPUT OUTPUT",
    .details = "The circle's centre is the dome's axis (the zenith of a level dome), its\n"
               "rim the spring line of a 180-degree dome; the front (+Z) is at the bottom\n"
               "of the frame and its right (-X) on the right, seen from inside. Pixels\n"
               "outside the circle have alpha 0. INPUT and OUTPUT may be '-'; a name with\n"
               "%s reads six face files, and # or %04d a frame number (with --frames).\n",
    .shared = seq_shared,
    .own = own,
    .positional = 2,
    .handle = handle,
    .aliases = cli_input_aliases,
};

static cli_opts O;
static seq_input still; /* the input, when it is not a sequence */
static seq_path path;

static wp_status finish_alpha(wp_image *img, const wp_proj *dst, wp_error *err)
{
    wp_status s = wp_image_add_coverage_alpha(img, dst, err);
    if (s != WP_OK || !opt.background || img->alpha < 0)
        return s;
    for (int y = 0; y < img->height; y++)
        for (int x = 0; x < img->width; x++) {
            float *p = wp_image_pixel(img, x, y), a = p[img->alpha];
            for (int c = 0; c < 3 && c < img->channels; c++)
                if (c != img->alpha)
                    p[c] += (1 - a) * opt.bg[c];
            p[img->alpha] = 1;
        }
    return WP_OK;
}

static wp_status tag(wp_image *img, const wp_proj *dst, const wp_dome *d, wp_error *err)
{
    wp_fisheye f;
    wp_fisheye_get(dst, &f);
    char v[4][64];
    snprintf(v[0], sizeof v[0], "%g", f.fov);
    snprintf(v[1], sizeof v[1], "%g", d->tilt);
    snprintf(v[2], sizeof v[2], "%g", f.north);
    snprintf(v[3], sizeof v[3], "%g,%g,%g", f.cx, f.cy, f.radius);
    wp_status s = wp_meta_set(&img->meta, "worldproj:lens", dst->cls->name, err);
    if (s == WP_OK)
        s = wp_meta_set(&img->meta, "worldproj:fov", v[0], err);
    if (s == WP_OK)
        s = wp_meta_set(&img->meta, "worldproj:tilt", v[1], err);
    if (s == WP_OK)
        s = wp_meta_set(&img->meta, "worldproj:north", v[2], err);
    if (s == WP_OK)
        s = wp_meta_set(&img->meta, "worldproj:circle", v[3], err);
    wp_lens l = {.cls = dst->cls, .f = f, .center = true, .tilt = {d->tilt, 0}};
    char json[WP_META_VALUE_SIZE];
    wp_lens_format(&l, NULL, 9, json, sizeof json);
    if (s == WP_OK)
        s = wp_meta_set(&img->meta, "worldproj:lens-file", json, err);
    return s;
}

static wp_status frame(void *ctx, int fr, const char *outp, int threads, bool progress,
                       wp_error *err)
{
    (void)ctx;
    seq_input cur = still;
    if (!cur.src)
        seq_input_load(&O, O.pos[0], fr, &wp_proj_cube, &cur);
    wp_source *src = cur.src;
    wp_image *out[6] = {0};
    /* The frame: --size, else a width that keeps the input's resolution
     * across the field (a cube face's pixels per 90°). */
    int n, w, h;
    wp_envmap_default_size(src, &wp_proj_cube, 0, &n, &h);
    double fov = opt.fov_given ? opt.fov : 180;
    w = O.size_w ? O.size_w : (int)lround(n * fov / 90);
    wp_dome d;
    wp_status s = wp_dome_preset(&d, opt.preset, w, &h, err);
    if (O.size_h) {
        h = O.size_h;
        if (strcmp(opt.preset, "omnimax") == 0)
            d.f.cy = h - d.f.radius;
    }
    if (opt.lens)
        d.lens = opt.lens;
    if (opt.fov_given)
        d.f.fov = opt.fov;
    if (opt.tilt_given)
        d.tilt = opt.tilt;
    if (opt.radius > 0) {
        d.f.radius = opt.radius;
        if (!opt.center_given && !d.f.cx) {
            d.f.cx = 0.5 * w;
            d.f.cy = 0.5 * h;
        }
    }
    if (opt.center_given) {
        d.f.cx = opt.cx;
        d.f.cy = opt.cy;
        if (d.f.radius <= 0)
            d.f.radius = 0.5 * (w < h ? w : h);
    }
    d.f.ncoef = opt.ncoef;
    memcpy(d.f.coef, opt.coef, sizeof d.f.coef);
    double V[3][3], V1[3][3], R[3][3], R1[3][3];
    bool moving = seq_shutter(&opt.seq, &path, fr, (const double(*)[3])O.rotation, V, V1);
    wp_proj dst;
    wp_resample_options ro;
    cli_resample_options(&O, &ro);
    ro.threads = threads;
    if (!progress)
        ro.progress = NULL;
    int count = 0;
    if (s == WP_OK)
        s = wp_dome_bind(&d, w, h, (const double(*)[3])V, &dst, R, err);
    memcpy(ro.rotation, R, sizeof R);
    wp_envmap_apply_pose(&cur.kind, ro.rotation); /* a GPano pose, levelled */
    if (s == WP_OK && moving) {
        /* The dome at the shutter's closing: the same lens, turned. */
        wp_proj closing;
        s = wp_dome_bind(&d, w, h, (const double(*)[3])V1, &closing, R1, err);
        wp_envmap_apply_pose(&cur.kind, R1);
        if (s == WP_OK)
            s = wp_image_create_like(&out[0], cur.img[0], w, h, err);
        count = 1;
        if (s == WP_OK)
            s = wp_resample_motion(src, &dst, (const double(*)[3])R1, out, &ro, err);
        if (s == WP_OK)
            s = wp_envmap_tag(out[0], dst.cls, NULL, err);
    } else if (s == WP_OK) {
        s = wp_envmap_render(src, &dst, NULL, cur.img[0], &ro, out, &count, err);
    }
    if (progress)
        cli_progress_done();
    if (s == WP_OK)
        s = seq_write_maps(&O, &opt.seq, &cur.kind, cur.size, &dst, NULL, &ro, fr, err);
    if (s == WP_OK)
        s = finish_alpha(out[0], &dst, err);
    if (s == WP_OK)
        s = tag(out[0], &dst, &d, err);
    return seq_frame_done(&O, s, outp, out, count, &cur, &still, err);
}

/* A lens file's values where the command line gave none; its north is
 * not used (a dome master's orientation is fulldome practice's), its
 * pitch is the dome's tilt. */
static void apply_lens_file(void)
{
    wp_lens l;
    wp_error err = {0};
    if (wp_lens_read(&l, opt.lens_file, &err) != WP_OK)
        cli_fail(&err);
    if (!opt.lens)
        opt.lens = l.cls;
    if (!opt.fov_given && l.f.fov > 0)
        opt.fov = l.f.fov, opt.fov_given = true;
    if (!opt.tilt_given && l.tilt[0] != 0)
        opt.tilt = l.tilt[0], opt.tilt_given = true;
    if (!opt.center_given && l.center)
        opt.cx = l.f.cx, opt.cy = l.f.cy, opt.center_given = true;
    if (!(opt.radius > 0) && l.f.radius > 0 && l.f.ncoef == 0)
        opt.radius = l.f.radius;
    if (opt.ncoef == 0 && opt.lens == l.cls) {
        opt.ncoef = l.f.ncoef;
        memcpy(opt.coef, l.f.coef, sizeof opt.coef);
    }
}

int main(int argc, char **argv)
{
    cli_parse(&tool, argc, argv, &O);
    if (opt.lens_file)
        apply_lens_file();
    if (opt.lens == &wp_proj_polynomial && opt.ncoef == 0)
        cli_usage_error("--lens polynomial needs --coefficients");
    if (opt.ncoef > 0 && opt.lens != &wp_proj_polynomial && !opt.lens_file)
        cli_usage_error("--coefficients are for --lens polynomial");
    cli_check_outputs(&O, O.pos[1]);
    return seq_main(&O, &opt.seq, &path, &still, frame);
}
