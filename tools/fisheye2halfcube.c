/* fisheye2halfcube — circular fisheye photographs of the sky onto the
 * upper half of a cube (the paper's sky models), or onto a full cube or a
 * panorama with the ground filled as asked; one file or a batch.
 *
 * Per file: read into linear light, turn by its EXIF orientation, find the
 * image circle (or take --center/--radius), bind the lens projection, add
 * coverage alpha, resample through the library's one engine, fill the
 * ground, write. A batch runs the same conversion on worker threads, one
 * file each, with a bar for the files done; a failure is recorded and the
 * rest go on, and every failure is named at the end.
 */
#include "cli.h"
#include "seq.h"

#include "wp_fisheye.h"

#include <dirent.h>
#include <errno.h>
#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>
#include <unistd.h>

enum {
    OPT_LENS = OPT_TOOL_BASE,
    OPT_FOV,
    OPT_CENTER,
    OPT_RADIUS,
    OPT_COEF,
    OPT_NORTH,
    OPT_GROUND,
    OPT_OUTPUT,
    OPT_LENS_FILE,
    OPT_CALIBRATION,
    OPT_CALIB_SCALE,
    OPT_WRITE_LENS,
    OPT_CIRCLE_PER_FRAME,
    OPT_SITE,
    OPT_TIME_PATTERN,
    OPT_SUN_CALIBRATE,
    OPT_ALTITUDES,
    OPT_CLOUD_HEIGHT,
    OPT_EXTENT,
    OPT_MPP
};

typedef enum { GROUND_ALPHA, GROUND_BLACK, GROUND_COLOUR, GROUND_MIRROR } ground_mode;

typedef struct options {
    const wp_proj_class *lens;
    bool lens_given;
    wp_fisheye f;   /* radius 0: find the circle in each image */
    bool center_given;
    ground_mode ground;
    float colour[3];
    const char *output; /* batch template */
    bool verbose;
    bool fov_given, north_given;
    const char *lens_file, *calibration[2], *write_lens;
    double calib_scale[2];
    double tilt[2];           /* from the lens file */
    wp_calib_error fit;       /* of --calibration */
    bool fitted;
    bool circle_per_frame;
    int batch_frames;         /* > 0: the circle is the batch's median */
    seq_opts seq;
    bool site_given, sun_calibrate;
    wp_site site;
    const char *time_pattern;
    wp_sky_view sky;          /* cls set: --to horizon, cloudplane or keogram */
    bool keogram;
} options;

static options opt = {.lens = &wp_proj_equidistant, .f = {.fov = 180}};

static const int shared[] = {OPT_SIZE, OPT_FILTER, OPT_SUPERSAMPLE, OPT_TO,
                             OPT_OUT_LAYOUT, OPT_OUT_FACE_ORDER, OPT_OUT_FACE_ROTATION, OPT_VERBOSE,
                             OPT_ROTATE, OPT_TYPE, OPT_COMPRESSION, OPT_FORMAT,
                             OPT_CS_IN, OPT_CS_OUT, OPT_THREADS, OPT_QUIET,
                             OPT_HELP, OPT_VERSION, 0};

static const cli_option own[] = {
    {OPT_TO, "to", 0, "NAME",
     "output projection: halfcube (the default), cube, latlong, equalarea, "
     "angular, mirrorball, horizon (a band of altitudes, --altitudes), cloudplane "
     "(the sky on a plane at --cloud-height) or keogram (a batch's north-south "
     "meridians side by side in time, into the one file -o names); --out-layout "
     "alone means cube"},
    {OPT_ALTITUDES, "altitudes", 0, "LOW,HIGH",
     "--to horizon: the band's lower and upper altitude in degrees (default 0,45)"},
    {OPT_CLOUD_HEIGHT, "cloud-height", 0, "METRES",
     "--to cloudplane: the plane's height above the camera (default 1000)"},
    {OPT_EXTENT, "extent", 0, "METRES",
     "--to cloudplane: the width of the plane shown, centred on the camera (default "
     "10 heights)"},
    {OPT_MPP, "metres-per-pixel", 0, "METRES",
     "--to cloudplane: the plane's scale (default: the extent over the size); "
     "with --extent it sets the size"},
    {OPT_ROTATE, "rotate", 'r', "YAW,PITCH,ROLL",
     "correct the camera's tilt, in degrees: the output's zenith looks at "
     "the photograph's direction pitched and rolled by these angles"},
    {OPT_LENS, "lens", 0, "MODEL",
     "lens model: equidistant (f-theta, the default), equisolid, "
     "orthographic, stereographic or polynomial (with --coefficients)"},
    {OPT_FOV, "fov", 0, "DEG", "field of view across the image circle (default 180)"},
    {OPT_CENTER, "center", 0, "X,Y",
     "centre of the image circle in pixels (default: found in each image)"},
    {OPT_RADIUS, "radius", 0, "R",
     "radius of the image circle in pixels (default: found in each image)"},
    {OPT_COEF, "coefficients", 0, "C1,C2,...",
     "polynomial lens: radius in pixels = C1*t + C2*t^2 + ... for t the angle "
     "from the axis in radians (up to 10)"},
    {OPT_NORTH, "north", 0, "DEG",
     "azimuth of the photograph's up direction, from north through east "
     "(default 0: north up, east on the left, as on a sky chart)"},
    {OPT_GROUND, "ground", 0, "MODE",
     "below the horizon of cube and panorama outputs: alpha (transparent, the "
     "default), black, colour R,G,B (linear) or mirror (the sky reflected)"},
    {OPT_OUTPUT, "output", 'o', "TEMPLATE",
     "batch: convert every INPUT (files or directories) to TEMPLATE, where "
     "{name} is the input's name without extension and {n} its number; a "
     "directory (existing, or a name ending in /) means DIR/{name}.exr"},
    {OPT_VERBOSE, "verbose", 'v', NULL, "report each image circle and file"},
    {OPT_LENS_FILE, "lens-file", 0, "FILE",
     "the lens from a lens file (JSON: model, coefficients, center, radius, fov, "
     "north, tilt); options given beside it win"},
    {OPT_CALIBRATION, "calibration", 0, "ZENITH,AZIMUTH",
     "the lens fitted to per-pixel calibration maps (images of the photograph's "
     "size: zenith angle and azimuth from north through east, in degrees; "
     "negative, NaN or the integer maximum where not calibrated); the fit's "
     "error in degrees is reported"},
    {OPT_CALIB_SCALE, "calibration-scale", 0, "Z,A",
     "degrees per unit of integer calibration maps (zenith, azimuth), e.g. "
     "0.00140625,0.005625 for maps of raw*90/64000 and raw*360/64000"},
    {OPT_CIRCLE_PER_FRAME, "circle-per-frame", 0, NULL,
     "batch: each frame's own image circle (default: one fixed camera, the "
     "median of the frames' circles for all)"},
    {OPT_SITE, "site", 0, "LAT,LON[,ELEV]",
     "the camera's site for --sun-calibrate: latitude and longitude in degrees "
     "(north, east positive), elevation in metres"},
    {OPT_TIME_PATTERN, "time-pattern", 0, "PATTERN",
     "each frame's UTC time from its file name: %Y %m %d %H %M %S among literal "
     "characters, found anywhere in the name (e.g. image_%Y%m%d%H%M%S); without "
     "it, the EXIF DateTimeOriginal (with OffsetTimeOriginal, else taken as UTC)"},
    {OPT_SUN_CALIBRATE, "sun-calibrate", 0, NULL,
     "batch: fit the camera (polynomial lens, centre, north, tilt) to the sun found "
     "in each frame at its true position (NREL's SPA), report each frame's "
     "residual, and convert with it"},
    {OPT_WRITE_LENS, "write-lens", 0, "FILE",
     "save the lens used (fitted, found or given) as a lens file"},
    SEQ_RANGE_OPTIONS,
    {0, NULL, 0, NULL, NULL},
};

/* The sky views' options, applied to opt.sky once --to is known. */
static double sky_altitudes[2] = {NAN, NAN}, sky_height, sky_extent, sky_mpp;

static double number(const char *name, const char *v, double lo, double hi)
{
    char *end;
    double x = strtod(v, &end);
    if (end == v || *end || !(x >= lo && x <= hi))
        cli_usage_error("--%s: '%s' is not a number from %g to %g", name, v, lo, hi);
    return x;
}

static bool handle(void *ctx, int id, const char *v)
{
    (void)ctx;
    char tail;
    switch (id) {
    case OPT_TO: {
        const wp_proj_class *c = wp_proj_find(v);
        opt.keogram = !strcmp(v, "keogram");
        if (opt.keogram)
            c = &wp_proj_meridian;
        wp_sky_view_init(&opt.sky, c && wp_sky_view_is(c) ? c : NULL);
        if (opt.sky.cls)
            return true;
        if (!c || wp_fisheye_is(c))
            cli_usage_error("--to: '%s' is not an output projection (halfcube, "
                            "cube, latlong, equalarea, angular, mirrorball, horizon, "
                            "cloudplane, keogram)", v);
        return false;
    }
    case OPT_LENS:
        opt.lens = wp_proj_find(v);
        opt.lens_given = true;
        if (!opt.lens || !wp_fisheye_is(opt.lens))
            cli_usage_error("--lens: unknown lens '%s' (equidistant, equisolid, "
                            "orthographic, stereographic, polynomial, opencv-fisheye, "
                            "ocamcalib)", v);
        return true;
    case OPT_FOV:
        opt.f.fov = number("fov", v, 1, 360);
        opt.fov_given = true;
        return true;
    case OPT_CENTER:
        if (sscanf(v, "%lf,%lf%c", &opt.f.cx, &opt.f.cy, &tail) != 2 ||
            !isfinite(opt.f.cx) || !isfinite(opt.f.cy))
            cli_usage_error("--center: '%s' is not X,Y in pixels", v);
        opt.center_given = true;
        return true;
    case OPT_RADIUS: opt.f.radius = number("radius", v, 1e-3, 1e7); return true;
    case OPT_NORTH:
        opt.f.north = number("north", v, -3600, 3600);
        opt.north_given = true;
        return true;
    case OPT_LENS_FILE: opt.lens_file = v; return true;
    case OPT_WRITE_LENS: opt.write_lens = v; return true;
    case OPT_CIRCLE_PER_FRAME: opt.circle_per_frame = true; return true;
    case OPT_SUN_CALIBRATE: opt.sun_calibrate = true; return true;
    case OPT_TIME_PATTERN: opt.time_pattern = v; return true;
    case OPT_SITE: {
        int k = sscanf(v, "%lf,%lf,%lf%c", &opt.site.latitude, &opt.site.longitude,
                       &opt.site.elevation, &tail);
        if ((k != 2 && k != 3) || !(fabs(opt.site.latitude) <= 90) ||
            !(fabs(opt.site.longitude) <= 180) || !isfinite(opt.site.elevation))
            cli_usage_error("--site: '%s' is not LAT,LON[,ELEV] (degrees, metres)", v);
        opt.site.temperature = NAN;
        opt.site_given = true;
        return true;
    }
    case OPT_CALIBRATION: {
        static char buf[8192];
        snprintf(buf, sizeof buf, "%s", v);
        char *comma = strrchr(buf, ',');
        if (!comma || comma == buf || !comma[1])
            cli_usage_error("--calibration: '%s' is not ZENITH,AZIMUTH (two image files)", v);
        *comma = 0;
        opt.calibration[0] = buf;
        opt.calibration[1] = comma + 1;
        return true;
    }
    case OPT_CALIB_SCALE:
        if (sscanf(v, "%lf,%lf%c", &opt.calib_scale[0], &opt.calib_scale[1], &tail) != 2 ||
            !(opt.calib_scale[0] > 0 && opt.calib_scale[1] > 0 &&
              isfinite(opt.calib_scale[0]) && isfinite(opt.calib_scale[1])))
            cli_usage_error("--calibration-scale: '%s' is not two positive numbers Z,A", v);
        return true;
    case OPT_COEF: {
        const char *p = v;
        opt.f.ncoef = 0;
        while (*p) {
            char *end;
            double c = strtod(p, &end);
            if (end == p || !isfinite(c) || opt.f.ncoef == WP_FISHEYE_MAX_COEF)
                cli_usage_error("--coefficients: '%s' is not 1 to %d numbers separated "
                                "by commas", v, WP_FISHEYE_MAX_COEF);
            opt.f.coef[opt.f.ncoef++] = c;
            p = *end == ',' ? end + 1 : end;
            if (*end && *end != ',')
                cli_usage_error("--coefficients: '%s' is not numbers separated by commas", v);
        }
        if (opt.f.ncoef == 0)
            cli_usage_error("--coefficients: none given");
        return true;
    }
    case OPT_GROUND:
        if (!strcmp(v, "alpha"))
            opt.ground = GROUND_ALPHA;
        else if (!strcmp(v, "black"))
            opt.ground = GROUND_BLACK;
        else if (!strcmp(v, "mirror"))
            opt.ground = GROUND_MIRROR;
        else if (!strncmp(v, "colour", 6) || !strncmp(v, "color", 5)) {
            const char *c = strchr(v, ' ') ? strchr(v, ' ') + 1
                            : strchr(v, '=') ? strchr(v, '=') + 1 : NULL;
            if (!c || sscanf(c, "%f,%f,%f%c", &opt.colour[0], &opt.colour[1],
                             &opt.colour[2], &tail) != 3)
                cli_usage_error("--ground: give the colour as 'colour R,G,B' or colour=R,G,B");
            opt.ground = GROUND_COLOUR;
        } else if (sscanf(v, "%f,%f,%f%c", &opt.colour[0], &opt.colour[1],
                          &opt.colour[2], &tail) == 3) {
            opt.ground = GROUND_COLOUR;
        } else {
            cli_usage_error("--ground: '%s' is not alpha, black, colour R,G,B or mirror", v);
        }
        return true;
    case OPT_OUTPUT: opt.output = v; return true;
    case OPT_ALTITUDES:
        if (sscanf(v, "%lf,%lf%c", &sky_altitudes[0], &sky_altitudes[1], &tail) != 2 ||
            !(sky_altitudes[0] >= -90 && sky_altitudes[1] <= 90 &&
              sky_altitudes[0] < sky_altitudes[1]))
            cli_usage_error("--altitudes: '%s' is not LOW,HIGH in degrees from -90 to 90, "
                            "the lower first", v);
        return true;
    case OPT_CLOUD_HEIGHT: sky_height = number("cloud-height", v, 1e-3, 1e9); return true;
    case OPT_EXTENT: sky_extent = number("extent", v, 1e-3, 1e12); return true;
    case OPT_MPP: sky_mpp = number("metres-per-pixel", v, 1e-6, 1e9); return true;
    default: return seq_handle(&opt.seq, id, v);
    }
}

static const cli_tool tool = {
    .name = "fisheye2halfcube",
    .summary = "Project circular fisheye photographs of the sky onto the upper "
               "half of a cube (or a cube, or a panorama).",
    .usage = "[options] INPUT OUTPUT | [options] -o TEMPLATE INPUT...",
    .details = "The half cube is a 2N x 2N image: the zenith face in the middle, north\n"
               "(+Z) at its top and east on its left, the upper halves of the side\n"
               "faces around it, the horizon the outer square. The photograph's\n"
               "optical axis is the zenith. INPUT and OUTPUT may be '-' (EXR on\n"
               "standard output). With -o, every INPUT (a directory means its image\n"
               "files) is converted in parallel; a failed file is named and skipped,\n"
               "and the exit status is that of the first failure.\n",
    .shared = shared,
    .own = own,
    .positional = -1,
    .handle = handle,
    .aliases = cli_output_aliases,
};

static cli_opts O;
static const wp_color *colour_cfg;
static const float black[3] = {0, 0, 0};

/* ---- one file ---- */

/* One photograph into outp, or (keep not NULL: a keogram's column) into
 * *keep. */
static wp_status convert(const char *in, const char *outp, int threads, bool progress,
                         char *report, size_t report_size, wp_lens *lens_out,
                         wp_image **keep, wp_error *err)
{
    const char *name = strcmp(in, "-") ? in : "<stdin>";
    wp_image *inputs[6] = {0}, *outputs[6] = {0}, *mirrored[6] = {0};
    int nin = 0, nout = 0, nmir = 0;
    wp_source *src = NULL;
    wp_status s;
    report[0] = 0;
    if (cli_is_template(in))
        return wp_error_set(err, WP_ERR_USAGE, "%s: a fisheye photograph is one file", in);
    if ((s = cli_read(&O, colour_cfg, in, inputs, &nin, err)) != WP_OK)
        return s;
    wp_image *img = inputs[0];
    if (strcmp(in, "-") && (s = wp_image_reorient(img, wp_exif_orientation(in), err)) != WP_OK)
        goto done;

    /* A fisheye made by a worldproj tool says which lens it is, and its
     * geometry (circle, field, north, tilt: cube2omnimax's dome masters)
     * is the default; options given win. */
    const wp_proj_class *lcls = opt.lens;
    wp_lens tl;
    bool tagged = wp_lens_from_meta(&img->meta, img->width, img->height, &tl);
    bool own = tagged && !opt.lens_given; /* the file's lens is the one used */
    if (own)
        lcls = tl.cls;
    wp_fisheye f = opt.f;
    double tilt[2] = {opt.tilt[0], opt.tilt[1]};
    wp_circle found = {.rms = -1};
    if (tagged && f.ncoef == 0) {
        if (own && !opt.north_given)
            f.north = tl.f.north;
        if (own && !opt.fov_given)
            f.fov = tl.f.fov;
        if (!opt.center_given)
            f.cx = own ? tl.f.cx : 0.5 * img->width, f.cy = own ? tl.f.cy : 0.5 * img->height;
        if (!(f.radius > 0))
            f.radius = own && tl.center ? tl.f.radius
                                        : 0.5 * (img->width < img->height ? img->width
                                                                          : img->height);
        if (own && tl.f.ncoef > 0) {
            f.ncoef = tl.f.ncoef;
            memcpy(f.coef, tl.f.coef, sizeof f.coef);
        }
        if (own && !O.rotated)
            memcpy(tilt, tl.tilt, sizeof tilt);
    } else if (f.ncoef == 0 && !(f.radius > 0 && opt.center_given)) {
        if ((s = wp_fisheye_find_circle(img, &found, err)) != WP_OK)
            goto done;
        if (!opt.center_given)
            f.cx = found.cx, f.cy = found.cy;
        if (!(f.radius > 0))
            f.radius = found.radius;
    } else if (f.ncoef > 0) {
        if (!opt.center_given) {
            f.cx = 0.5 * img->width;
            f.cy = 0.5 * img->height;
        }
        f.radius = 1; /* unused by the polynomial, but marks the centre as set */
    }
    wp_proj lens;
    if ((s = wp_proj_init(&lens, lcls, img->width, img->height, err)) != WP_OK ||
        (s = wp_fisheye_set(&lens, &f, err)) != WP_OK)
        goto done;
    wp_fisheye_get(&lens, &f);
    snprintf(report, report_size,
             "%s: %d×%d, image circle centre (%.2f, %.2f) radius %.2f px%s%s, %s lens, "
             "fov %g°, north %g°", name, img->width, img->height, f.cx, f.cy, f.radius,
             found.rms >= 0      ? " (found"
             : opt.batch_frames  ? " (the batch's median"
             : tagged            ? " (from the file"
                                 : " (given",
             ")", lcls->name,
             f.fov, f.north);
    if (found.rms >= 0) {
        size_t k = strlen(report);
        snprintf(report + k, report_size - k,
                 ", circle: edge on %.0f%% of the rim, rms %.2f px, confidence %.2f",
                 100 * found.coverage, found.rms, found.confidence);
    }
    if ((s = wp_image_add_coverage_alpha(img, &lens, err)) != WP_OK ||
        (s = wp_source_create(&src, &lens, inputs, err)) != WP_OK ||
        (O.filter == WP_FILTER_EWA && (s = wp_source_build_pyramid(src, err)) != WP_OK))
        goto done;

    /* The output. */
    wp_layout custom;
    const wp_layout *L = cli_out_layout(&O, &custom);
    const wp_proj_class *cls = opt.sky.cls                ? opt.sky.cls
                               : O.projection              ? wp_proj_find(O.projection)
                               : L || cli_is_template(outp) ? &wp_proj_cube
                                                            : &wp_proj_halfcube;
    if (!L && !opt.sky.cls && cli_is_template(outp))
        L = wp_layout_find("faces");
    if (!L)
        L = wp_layout_find("exr");
    int w, h;
    wp_envmap_default_size(src, cls, O.size_w, &w, &h);
    if (O.size_h && cls != &wp_proj_cube) {
        w = O.size_w;
        h = O.size_h;
    }
    wp_proj dst;
    wp_resample_options ro;
    cli_resample_options(&O, &ro);
    if (!O.rotated && (tilt[0] != 0 || tilt[1] != 0))
        wp_rotation_from_ypr(ro.rotation, 0, tilt[0], tilt[1]);
    ro.threads = threads;
    if (!progress)
        ro.progress = NULL;
    if (opt.sky.cls)
        s = wp_sky_view_proj(&opt.sky, &lens, O.size_w, O.size_h, &dst, err);
    else
        s = wp_proj_init(&dst, cls, w, h, err);
    if (s != WP_OK ||
        (s = wp_envmap_render(src, &dst, L, img, &ro, outputs, &nout, err)) != WP_OK ||
        (opt.sky.cls && (s = wp_sky_view_tag(&dst, &outputs[0]->meta, err)) != WP_OK))
        goto done;
    if (opt.ground != GROUND_ALPHA && cls != &wp_proj_halfcube) {
        /* Reflect in the horizon: d samples the photograph at R·F·d. */
        for (int k = 0; k < 3; k++)
            ro.rotation[k][1] = -ro.rotation[k][1];
        ro.progress = NULL;
        if ((s = wp_envmap_render(src, &dst, L, img, &ro, mirrored, &nmir, err)) != WP_OK ||
            (s = wp_ground_composite(outputs, mirrored, nout,
                                     opt.ground == GROUND_MIRROR ? NULL
                                     : opt.ground == GROUND_COLOUR ? opt.colour
                                                                   : black, err)) != WP_OK)
            goto done;
    }
    if (progress)
        cli_progress_done();
    char fov[32], lensjson[WP_META_VALUE_SIZE];
    snprintf(fov, sizeof fov, "%g", f.fov);
    wp_lens used = {.cls = lcls, .f = f, .center = true};
    memcpy(used.tilt, tilt, sizeof used.tilt);
    wp_lens_format(&used, NULL, 9, lensjson, sizeof lensjson);
    for (int i = 0; i < nout && s == WP_OK; i++)
        if ((s = wp_meta_set(&outputs[i]->meta, "worldproj:lens", lcls->name, err)) ==
                WP_OK &&
            (s = wp_meta_set(&outputs[i]->meta, "worldproj:fov", fov, err)) == WP_OK)
            s = wp_meta_set(&outputs[i]->meta, "worldproj:lens-file", lensjson, err);
    if (s == WP_OK && lens_out)
        *lens_out = used;
    if (s == WP_OK && keep) {
        *keep = outputs[0];
        outputs[0] = NULL;
    } else if (s == WP_OK) {
        s = cli_write(&O, colour_cfg, outp, outputs, nout, err);
    }
done:
    if (s != WP_OK && strncmp(err->msg, name, strlen(name)) != 0)
        wp_error_prefix(err, name);
    for (int i = 0; i < 6; i++) {
        wp_image_destroy(inputs[i]);
        wp_image_destroy(outputs[i]);
        wp_image_destroy(mirrored[i]);
    }
    wp_source_destroy(src);
    return s;
}

/* ---- batch ---- */

typedef struct job {
    char *in, *out;
    wp_status status;
    wp_error err;
    char report[512];
    wp_circle circle; /* its own, in the first pass */
    bool tagged;      /* a worldproj fisheye: no circle to find */
    bool sun;         /* --sun-calibrate: its sun was found at sx, sy */
    double sx, sy;
    wp_image *column; /* --to keogram: its meridian */
} job;

typedef struct batch {
    job *jobs;
    int count, next, done, threads_each;
    bool find; /* the first pass: each frame's circle, no conversion */
    pthread_mutex_t lock;
    pthread_cond_t changed;
} batch;

/* A frame's own circle (the batch's first pass). */
static void find_own(job *j)
{
    wp_image *in[6] = {0};
    int n = 0;
    j->status = cli_read(&O, colour_cfg, j->in, in, &n, &j->err);
    if (j->status == WP_OK)
        j->status = wp_image_reorient(in[0], wp_exif_orientation(j->in), &j->err);
    if (j->status == WP_OK) {
        const char *mp = wp_meta_get(&in[0]->meta, "worldproj:projection");
        j->tagged = mp && wp_proj_find(mp) && wp_fisheye_is(wp_proj_find(mp));
        if (!j->tagged && !(opt.center_given && opt.f.radius > 0))
            j->status = wp_fisheye_find_circle(in[0], &j->circle, &j->err);
        else if (!j->tagged)
            j->circle = (wp_circle){opt.f.cx, opt.f.cy, opt.f.radius, 0, 1, 1};
        wp_error e;
        if (opt.sun_calibrate && j->status == WP_OK && !j->tagged)
            j->sun = wp_sun_find(in[0], &j->circle, &j->sx, &j->sy, &e) == WP_OK;
    }
    for (int i = 0; i < n; i++)
        wp_image_destroy(in[i]);
}

static void *worker(void *arg)
{
    batch *b = arg;
    for (;;) {
        pthread_mutex_lock(&b->lock);
        int i = b->next < b->count ? b->next++ : -1;
        pthread_mutex_unlock(&b->lock);
        if (i < 0)
            return NULL;
        job *j = &b->jobs[i];
        if (b->find)
            find_own(j);
        else
            j->status = convert(j->in, j->out, b->threads_each, false, j->report,
                                sizeof j->report, NULL, opt.keogram ? &j->column : NULL,
                                &j->err);
        pthread_mutex_lock(&b->lock);
        b->done++;
        pthread_cond_signal(&b->changed);
        pthread_mutex_unlock(&b->lock);
    }
}

static bool is_image_name(const char *n)
{
    static const char *const ext[] = {".jpg", ".jpeg", ".png", ".tif", ".tiff", ".exr",
                                      ".hdr", ".jp2", ".dpx", ".webp", NULL};
    const char *dot = strrchr(n, '.');
    if (!dot || n[0] == '.')
        return false;
    for (int i = 0; ext[i]; i++)
        if (!strcasecmp(dot, ext[i]))
            return true;
    return false;
}

static int cmp_str(const void *a, const void *b)
{
    return strcmp(*(char *const *)a, *(char *const *)b);
}

static char *xstrdup(const char *s)
{
    char *d = strdup(s);
    if (!d) {
        fprintf(stderr, "%s: out of memory\n", cli_progname);
        exit(70);
    }
    return d;
}

/* Inputs: files as given, directories as their image files, sorted. */
static int collect_inputs(char ***list)
{
    int n = 0, cap = 16;
    char **v = malloc(sizeof *v * (size_t)cap);
    for (int a = 0; a < O.npos; a++) {
        struct stat st;
        const char *p = O.args[a];
        if (strcmp(p, "-") && stat(p, &st) == 0 && S_ISDIR(st.st_mode)) {
            DIR *d = opendir(p);
            if (!d) {
                fprintf(stderr, "%s: %s: cannot read the directory\n", cli_progname, p);
                exit(66);
            }
            int first = n;
            struct dirent *e;
            while ((e = readdir(d))) {
                if (!is_image_name(e->d_name))
                    continue;
                if (n == cap)
                    v = realloc(v, sizeof *v * (size_t)(cap *= 2));
                size_t len = strlen(p) + strlen(e->d_name) + 2;
                v[n] = malloc(len);
                snprintf(v[n++], len, "%s/%s", p, e->d_name);
            }
            closedir(d);
            qsort(v + first, (size_t)(n - first), sizeof *v, cmp_str);
        } else {
            if (n == cap)
                v = realloc(v, sizeof *v * (size_t)(cap *= 2));
            v[n++] = xstrdup(p);
        }
    }
    *list = v;
    return n;
}

/* The lens that --write-lens saves: the first frame's to finish (frames
 * run in parallel; from one camera they share it). */
static pthread_mutex_t frame_lens_lock = PTHREAD_MUTEX_INITIALIZER;
static wp_lens frame_lens;
static bool frame_lens_set;

/* One frame of a sequence (or the one file): INPUT's frame `fr` into outp. */
static wp_status frame(void *user, int fr, const char *outp, int threads, bool progress,
                       wp_error *err)
{
    (void)user;
    char in[4096], report[512];
    if (!seq_name(in, sizeof in, O.pos[0], fr))
        return wp_error_set(err, WP_ERR_USAGE, "%s: name too long", O.pos[0]);
    wp_lens used;
    wp_status s =
        convert(in, outp, threads, progress, report, sizeof report, &used, NULL, err);
    if (s == WP_OK && opt.verbose)
        fprintf(stderr, "%s: %s\n", cli_progname, report);
    if (s == WP_OK) {
        pthread_mutex_lock(&frame_lens_lock);
        if (!frame_lens_set)
            frame_lens = used, frame_lens_set = true;
        pthread_mutex_unlock(&frame_lens_lock);
    }
    return s;
}

/* Runs the batch's jobs on `workers` threads, with a bar. */
static void run_workers(batch *b, int workers)
{
    b->next = b->done = 0;
    pthread_t *tid = calloc((size_t)workers, sizeof *tid);
    for (int i = 0; i < workers; i++)
        pthread_create(&tid[i], NULL, worker, b);
    pthread_mutex_lock(&b->lock);
    while (b->done < b->count) {
        cli_progress(&O, (double)b->done / b->count);
        pthread_cond_wait(&b->changed, &b->lock);
    }
    pthread_mutex_unlock(&b->lock);
    cli_progress(&O, 1.0);
    for (int i = 0; i < workers; i++)
        pthread_join(tid[i], NULL);
    cli_progress_done();
    free(tid);
}

/* One fixed camera: every frame's own circle, and the median of those
 * found (centre and radius each) becomes the batch's, so a frame whose
 * sun, cloud or darkness hides its rim still gets the camera's circle.
 * Each frame's own fit is checked against it and named when it is off by
 * more than 2 px (or 0.5 % of the radius). Not for worldproj fisheyes
 * (their geometry is in their metadata), nor when no frame's circle is
 * found (each then fails as it would alone). */
static void batch_circle(batch *b, int workers)
{
    b->find = true;
    run_workers(b, workers);
    b->find = false;
    int n = b->count, k = 0;
    for (int i = 0; i < n; i++) {
        if (b->jobs[i].tagged)
            return;
        if (b->jobs[i].status == WP_OK)
            k++;
    }
    if (k == 0)
        return;
    wp_circle *own = malloc(sizeof *own * (size_t)n), med;
    int m = 0;
    for (int i = 0; i < n; i++)
        if (b->jobs[i].status == WP_OK)
            own[m++] = b->jobs[i].circle;
    wp_circle_median(own, m, &med);
    free(own);
    for (int i = 0; i < n; i++) {
        const job *j = &b->jobs[i];
        const wp_circle *q = &j->circle;
        double d = wp_circle_distance(q, &med);
        if (j->status == WP_OK && d > wp_circle_tolerance(&med))
            fprintf(stderr,
                    "%s: %s: warning: its own image circle, centre (%.2f, %.2f) radius "
                    "%.2f, is %.1f px from the batch's; the batch's is used\n",
                    cli_progname, j->in, q->cx, q->cy, q->radius, d);
        else if (j->status != WP_OK && opt.verbose)
            fprintf(stderr, "%s: %s: %s (the batch's circle is used)\n", cli_progname,
                    j->in, j->err.msg);
    }
    opt.f.cx = med.cx, opt.f.cy = med.cy, opt.f.radius = med.radius;
    opt.center_given = true;
    opt.batch_frames = k;
    if (opt.verbose)
        fprintf(stderr,
                "%s: the batch's image circle, median of %d of %d frames: centre (%.2f, "
                "%.2f) radius %.2f px\n",
                cli_progname, k, n, med.cx, med.cy, med.radius);
}

/* Makes the directories a batch output's name needs (as mkdir -p), so
 * that -o 'half/{name}.exr' works without making half/ first; false with
 * errno set when one cannot be made. */
static bool make_dirs(const char *out)
{
    char dir[4096];
    const char *slash = strrchr(out, '/');
    if (!slash || slash == out || (size_t)(slash - out) >= sizeof dir)
        return true;
    memcpy(dir, out, (size_t)(slash - out));
    dir[slash - out] = 0;
    for (char *p = dir + 1;; p++) {
        bool end = *p == 0;
        if (*p == '/' || end) {
            *p = 0;
            struct stat st;
            if (stat(dir, &st) != 0 && mkdir(dir, 0777) != 0 && errno != EEXIST)
                return false;
            if (end)
                return true;
            *p = '/';
        }
    }
}

/* Which file an output name stands for, however it is spelled ("./a",
 * "d//a", "d/../d/a", through a symlinked directory): the file itself
 * when it exists, else its directory and its name there. */
typedef struct out_id {
    dev_t dev;
    ino_t ino;
    const char *name; /* NULL: (dev, ino) is the file's own */
    job *j;
} out_id;

static bool identify_output(job *j, out_id *id)
{
    struct stat st;
    *id = (out_id){.j = j};
    if (stat(j->out, &st) == 0) {
        id->dev = st.st_dev;
        id->ino = st.st_ino;
        return true;
    }
    const char *slash = strrchr(j->out, '/');
    char dir[4096];
    size_t len = slash ? (size_t)(slash - j->out) : 0;
    if (len >= sizeof dir)
        return false;
    if (slash && len == 0)
        len = 1; /* "/name" */
    memcpy(dir, slash ? j->out : ".", slash ? len : 1);
    dir[slash ? len : 1] = 0;
    if (stat(dir, &st) != 0)
        return false;
    id->dev = st.st_dev;
    id->ino = st.st_ino;
    id->name = slash ? slash + 1 : j->out;
    return true;
}

static int cmp_out_id(const void *pa, const void *pb)
{
    const out_id *a = pa, *b = pb;
    if (a->dev != b->dev)
        return a->dev < b->dev ? -1 : 1;
    if (a->ino != b->ino)
        return a->ino < b->ino ? -1 : 1;
    if (!a->name || !b->name)
        return !!a->name - !!b->name;
    return strcmp(a->name, b->name);
}

/* Every output checked before any work: two inputs that would write one
 * file are a usage error; each output's directory is made and the
 * output checked as a write would check it. Returns 0 or the exit code. */
static int check_batch_outputs(job *jobs, int n)
{
    out_id *ids = malloc(sizeof *ids * (size_t)n);
    if (!ids) {
        fprintf(stderr, "%s: out of memory\n", cli_progname);
        return 70;
    }
    int code = 0;
    for (int i = 0; i < n && !code; i++) {
        wp_error err = {0};
        if (!make_dirs(jobs[i].out)) {
            fprintf(stderr, "%s: %s: %s\n", cli_progname, jobs[i].out, strerror(errno));
            code = 73;
        } else if (cli_check_output(&O, jobs[i].out, true, &err) != WP_OK) {
            code = cli_report(&err);
        } else if (!identify_output(&jobs[i], &ids[i])) {
            fprintf(stderr, "%s: %s: %s\n", cli_progname, jobs[i].out, strerror(errno));
            code = 73;
        }
    }
    if (!code) {
        qsort(ids, (size_t)n, sizeof *ids, cmp_out_id);
        for (int i = 1; i < n && !code; i++)
            if (!cmp_out_id(&ids[i - 1], &ids[i])) {
                fprintf(stderr,
                        "%s: %s and %s would both write one file (%s, %s; use {n} in -o)\n",
                        cli_progname, ids[i - 1].j->in, ids[i].j->in, ids[i - 1].j->out,
                        ids[i].j->out);
                code = 64;
            }
    }
    free(ids);
    return code;
}

/* A frame's UTC time: from its name by --time-pattern, else from its
 * EXIF DateTimeOriginal (with its offset and fraction when given). */
static bool frame_time(const char *path, wp_sun_time *t)
{
    if (opt.time_pattern)
        return wp_time_from_name(path, opt.time_pattern, t);
    bool zoned;
    if (!wp_exif_time(path, t, &zoned))
        return false;
    if (!zoned && opt.verbose)
        fprintf(stderr, "%s: %s: its EXIF time has no OffsetTimeOriginal: taken as UTC\n",
                cli_progname, path);
    return true;
}

/* The camera from the frames' suns: each frame's sun (found in the first
 * pass) against SPA's position at its time; the fit replaces the lens,
 * and each frame's residual is reported. */
static void sun_calibrate(batch *b)
{
    int n = b->count, m = 0;
    wp_sun_obs *obs = calloc((size_t)n, sizeof *obs);
    int *of = calloc((size_t)n, sizeof *of);
    double *res = calloc((size_t)n, sizeof *res);
    wp_error err = {0};
    for (int i = 0; i < n; i++) {
        job *j = &b->jobs[i];
        wp_sun_time t;
        double z, a;
        if (!j->sun || !frame_time(j->in, &t) ||
            wp_sun_position(&t, &opt.site, &z, &a, &err) != WP_OK || z > 89) {
            if (opt.verbose)
                fprintf(stderr, "%s: %s: no sun, or no time (in its name or EXIF), or the "
                        "sun is down: not used for the fit\n", cli_progname, j->in);
            continue;
        }
        obs[m] = (wp_sun_obs){j->sx, j->sy, z, a};
        of[m++] = i;
    }
    wp_lens l;
    wp_lens_init(&l);
    if (opt.center_given && opt.f.radius > 0) {
        l.f = opt.f;
    } else {
        l.f.cx = opt.f.cx, l.f.cy = opt.f.cy, l.f.radius = opt.f.radius;
        l.f.fov = opt.fov_given ? opt.f.fov : 180;
    }
    l.f.north = opt.north_given ? opt.f.north : NAN;
    memcpy(l.tilt, opt.tilt, sizeof l.tilt);
    if (!(l.f.radius > 0)) {
        fprintf(stderr, "%s: --sun-calibrate: no image circle to start from (give "
                "--center and --radius)\n", cli_progname);
        exit(65);
    }
    /* Frames are of one size: the first one's. */
    int w = 0, h = 0;
    {
        wp_image *in[6] = {0};
        int cnt = 0;
        if (m > 0 && cli_read(&O, colour_cfg, b->jobs[of[0]].in, in, &cnt, &err) == WP_OK)
            w = in[0]->width, h = in[0]->height;
        for (int k = 0; k < cnt; k++)
            wp_image_destroy(in[k]);
    }
    if (m == 0 || w == 0 || wp_sun_calibrate(obs, m, w, h, 3, &l, res, &err) != WP_OK) {
        fprintf(stderr, "%s: --sun-calibrate: %s\n", cli_progname,
                m ? err.msg : "no frame has a sun at a known time");
        exit(65);
    }
    for (int k = 0; k < m; k++)
        if (!O.quiet || opt.verbose)
            fprintf(stderr, "%s: %s: sun at (%.2f, %.2f), true zenith %.3f° azimuth %.3f°: "
                    "residual %.4f°\n", cli_progname, b->jobs[of[k]].in, obs[k].x, obs[k].y,
                    obs[k].zenith, obs[k].azimuth, res[k]);
    if (!O.quiet || opt.verbose)
        fprintf(stderr, "%s: camera from %d suns: centre (%.2f, %.2f), north %.2f°, tilt "
                "%.2f°, %.2f°, polynomial %g, %g, %g\n", cli_progname, m, l.f.cx, l.f.cy,
                l.f.north, l.tilt[0], l.tilt[1], l.f.coef[0], l.f.coef[1], l.f.coef[2]);
    opt.lens = l.cls;
    opt.f = l.f;
    opt.lens_given = opt.center_given = true;
    memcpy(opt.tilt, l.tilt, sizeof opt.tilt);
    if (!O.rotated) {
        wp_rotation_from_ypr(O.rotation, 0, l.tilt[0], l.tilt[1]);
        O.rotated = true;
    }
    opt.batch_frames = 0;
    free(obs);
    free(of);
    free(res);
}

static void free_batch(batch *b, char **ins, int n)
{
    for (int i = 0; i < n; i++) {
        if (b->jobs) {
            free(b->jobs[i].out);
            wp_image_destroy(b->jobs[i].column);
        }
        free(ins[i]);
    }
    free(b->jobs);
    free(ins);
}

/* --to keogram: the frames' meridians (the batch's columns), in the
 * order of their times, into the one file -o names. */
static int write_keogram(batch *b)
{
    int n = b->count;
    wp_image **cols = calloc((size_t)n, sizeof *cols);
    double *times = calloc((size_t)n, sizeof *times);
    int *order = calloc((size_t)n, sizeof *order);
    if (!cols || !times || !order) {
        fprintf(stderr, "%s: out of memory\n", cli_progname);
        exit(70);
    }
    int m = 0, code = 0;
    for (int i = 0; i < n; i++) {
        job *j = &b->jobs[i];
        wp_sun_time t;
        if (j->status != WP_OK)
            continue;
        if (!frame_time(j->in, &t)) {
            fprintf(stderr, "%s: %s: no time for the keogram: %s\n", cli_progname, j->in,
                    opt.time_pattern ? "its name does not match --time-pattern"
                                     : "no EXIF DateTimeOriginal (give --time-pattern)");
            code = 65;
            continue;
        }
        cols[m] = j->column;
        times[m] = wp_sun_time_unix(&t);
        order[m++] = i;
    }
    wp_error err = {0};
    wp_image *k = NULL;
    int *pos = calloc((size_t)(m ? m : 1), sizeof *pos);
    if (!code && m && wp_keogram_assemble(&k, cols, times, m, pos, &err) == WP_OK) {
        if (opt.verbose)
            for (int i = 0; i < m; i++) {
                char iso[40];
                wp_time_iso(times[pos[i]], iso, sizeof iso);
                fprintf(stderr, "%s: keogram column %d: %s (%s)\n", cli_progname, i, iso,
                        b->jobs[order[pos[i]]].in);
            }
        if (cli_write(&O, colour_cfg, opt.output, &k, 1, &err) != WP_OK)
            code = cli_report(&err);
    } else if (!code && m) {
        code = cli_report(&err);
    }
    wp_image_destroy(k);
    free(pos);
    free(cols);
    free(times);
    free(order);
    return code;
}

static int run_batch(void)
{
    char **ins;
    int n = collect_inputs(&ins);
    if (n == 0) {
        fprintf(stderr, "%s: no input images found\n", cli_progname);
        free(ins);
        return 66;
    }
    static char dir_template[4096];
    size_t len = strlen(opt.output);
    struct stat st;
    if (opt.keogram) {
        if (!strcmp(opt.output, "-"))
            cli_usage_error("-o: the keogram is written to a file, not '-'");
        if (!make_dirs(opt.output)) {
            fprintf(stderr, "%s: %s: %s\n", cli_progname, opt.output, strerror(errno));
            return 73;
        }
        cli_check_outputs(&O, opt.output);
    } else if (len && (opt.output[len - 1] == '/' ||
                (stat(opt.output, &st) == 0 && S_ISDIR(st.st_mode)))) {
        if (mkdir(opt.output, 0777) != 0 && errno != EEXIST) {
            fprintf(stderr, "%s: %s: %s\n", cli_progname, opt.output, strerror(errno));
            return 73;
        }
        if (snprintf(dir_template, sizeof dir_template, "%s%s{name}.exr", opt.output,
                     opt.output[len - 1] == '/' ? "" : "/") >= (int)sizeof dir_template)
            cli_usage_error("-o: '%s' is too long", opt.output);
        opt.output = dir_template;
    }
    if (n > 1 && !opt.keogram && !strstr(opt.output, "{name}") && !strstr(opt.output, "{n}"))
        cli_usage_error("-o: '%s' needs {name} or {n} for %d inputs", opt.output, n);
    batch b = {.count = n};
    b.jobs = calloc((size_t)n, sizeof *b.jobs);
    for (int i = 0; i < n; i++) {
        b.jobs[i].in = ins[i];
        b.jobs[i].out = opt.keogram ? xstrdup(opt.output)
                                    : seq_batch_name(opt.output, ins[i], i + 1);
        if (!b.jobs[i].out) {
            fprintf(stderr, "%s: out of memory\n", cli_progname);
            exit(70);
        }
        if (!strcmp(b.jobs[i].in, "-") || !strcmp(b.jobs[i].out, "-"))
            cli_usage_error("-o: a batch reads and writes files, not '-'");
    }
    int bad = opt.keogram ? 0 : check_batch_outputs(b.jobs, n);
    if (bad) {
        free_batch(&b, ins, n);
        return bad;
    }
    long cores = sysconf(_SC_NPROCESSORS_ONLN);
    int total = O.threads ? O.threads : (int)(cores > 0 ? cores : 1);
    int workers = total < n ? total : n;
    b.threads_each = total / workers > 0 ? total / workers : 1;
    pthread_mutex_init(&b.lock, NULL);
    pthread_cond_init(&b.changed, NULL);
    if (opt.sun_calibrate ||
        (n > 1 && !opt.circle_per_frame && !opt.center_given && !(opt.f.radius > 0) &&
         opt.f.ncoef == 0))
        batch_circle(&b, workers);
    if (opt.sun_calibrate)
        sun_calibrate(&b);
    run_workers(&b, workers);
    int failed = 0, code = 0;
    for (int i = 0; i < n; i++) {
        job *j = &b.jobs[i];
        if (j->status == WP_OK) {
            if (opt.verbose && !opt.keogram)
                fprintf(stderr, "%s: %s -> %s\n", cli_progname, j->report, j->out);
            continue;
        }
        int c = cli_report(&j->err);
        if (!failed++)
            code = c;
    }
    if (failed)
        fprintf(stderr, "%s: %d of %d files failed\n", cli_progname, failed, n);
    if (opt.keogram) {
        int k = write_keogram(&b);
        code = code ? code : k;
    }
    free_batch(&b, ins, n);
    return code;
}

/* ---- the lens from a lens file or calibration maps ---- */

/* A lens file's values where the command line gave none. */
static void apply_lens_file(void)
{
    wp_lens l;
    wp_error err = {0};
    if (wp_lens_read(&l, opt.lens_file, &err) != WP_OK)
        cli_fail(&err);
    if (!opt.lens_given)
        opt.lens = l.cls, opt.lens_given = true;
    if (l.center && !opt.center_given)
        opt.f.cx = l.f.cx, opt.f.cy = l.f.cy, opt.center_given = true;
    if (!(opt.f.radius > 0) && l.f.radius > 0)
        opt.f.radius = l.f.radius;
    if (!opt.fov_given && l.f.fov > 0)
        opt.f.fov = l.f.fov, opt.fov_given = true;
    if (!opt.north_given)
        opt.f.north = l.f.north, opt.north_given = true;
    if (opt.f.ncoef == 0 && opt.lens == l.cls) {
        opt.f.ncoef = l.f.ncoef;
        memcpy(opt.f.coef, l.f.coef, sizeof opt.f.coef);
    }
    memcpy(opt.tilt, l.tilt, sizeof opt.tilt);
}

static wp_image *read_map(const char *path, double scale)
{
    wp_image *m = NULL;
    wp_read_options ro;
    wp_read_options_init(&ro);
    ro.max_pixels = O.max_pixels;
    wp_error err = {0};
    if (wp_image_read(&m, path, &ro, &err) != WP_OK ||
        wp_calibration_scale(m, scale, &err) != WP_OK) {
        if (err.status == WP_ERR_USAGE)
            cli_usage_error("--calibration: %s is an integer map: give "
                            "--calibration-scale Z,A (degrees per unit)", path);
        if (strncmp(err.msg, path, strlen(path)))
            wp_error_prefix(&err, path);
        cli_fail(&err);
    }
    return m;
}

/* The polynomial lens that fits the maps, reported with its error. */
static void apply_calibration(void)
{
    if (opt.lens_given || opt.center_given || opt.f.radius > 0 || opt.f.ncoef > 0)
        cli_usage_error("--calibration gives the lens: it goes without --lens, --lens-file, "
                        "--center, --radius and --coefficients");
    wp_image *zen = read_map(opt.calibration[0], opt.calib_scale[0]);
    wp_image *azi = read_map(opt.calibration[1], opt.calib_scale[1]);
    wp_error err = {0};
    wp_fisheye f;
    if (wp_calibration_fit(zen, azi, &f, &opt.fit, &err) != WP_OK) {
        wp_error_prefix(&err, opt.calibration[0]);
        cli_fail(&err);
    }
    if (opt.north_given)
        f.north = opt.f.north;
    if (opt.fov_given)
        f.fov = opt.f.fov;
    opt.f = f;
    opt.lens = &wp_proj_polynomial;
    opt.lens_given = opt.center_given = opt.fitted = true;
    if (!O.quiet || opt.verbose)
        fprintf(stderr,
                "%s: %s: polynomial lens of degree %d fitted: centre (%.2f, %.2f), north "
                "%.2f°, fov %.2f°; error against the maps over %zu pixels: median %.4f°, "
                "95th percentile %.4f°, max %.4f°\n",
                cli_progname, opt.calibration[0], f.ncoef, f.cx, f.cy, f.north, f.fov,
                opt.fit.pixels, opt.fit.median, opt.fit.p95, opt.fit.max);
    if (opt.fit.p95 > 0.5)
        fprintf(stderr,
                "%s: %s: warning: no radial lens about the zenith fits these maps well "
                "(95th percentile %.2f°); converting with the fit anyway\n",
                cli_progname, opt.calibration[0], opt.fit.p95);
    wp_image_destroy(zen);
    wp_image_destroy(azi);
}

static void write_lens(const wp_lens *l)
{
    wp_error err = {0};
    if (wp_lens_write(l, opt.fitted ? &opt.fit : NULL, opt.write_lens, &err) != WP_OK)
        cli_fail(&err);
}

int main(int argc, char **argv)
{
    cli_parse(&tool, argc, argv, &O);
    opt.verbose = O.verbose;
    if (opt.sun_calibrate && (!opt.site_given || !opt.output))
        cli_usage_error("--sun-calibrate needs --site and a batch (-o); frame times come "
                        "from --time-pattern or EXIF");
    if (!isnan(sky_altitudes[0]) && opt.sky.cls != &wp_proj_horizon)
        cli_usage_error("--altitudes is for --to horizon");
    if ((sky_height > 0 || sky_extent > 0 || sky_mpp > 0) && opt.sky.cls != &wp_proj_cloudplane)
        cli_usage_error("--cloud-height, --extent and --metres-per-pixel are for --to "
                        "cloudplane");
    if (!isnan(sky_altitudes[0]))
        memcpy(opt.sky.altitudes, sky_altitudes, sizeof sky_altitudes);
    if (sky_height > 0)
        opt.sky.cloud_height = sky_height;
    opt.sky.extent = sky_extent;
    opt.sky.metres_per_pixel = sky_mpp;
    if (opt.sky.cls == &wp_proj_cloudplane && O.size_w > 0 && sky_extent > 0 && sky_mpp > 0)
        cli_usage_error("--size, --extent and --metres-per-pixel: give at most two");
    if (opt.keogram && !opt.output)
        cli_usage_error("--to keogram makes one image of a batch: give -o FILE and the "
                        "frames");
    if (opt.sky.cls && (O.layout || opt.ground != GROUND_ALPHA))
        cli_usage_error("--to %s: one plane, no layout and no ground (--out-layout, --ground)",
                        opt.keogram ? "keogram" : opt.sky.cls->name);
    if (opt.lens_file && opt.calibration[0])
        cli_usage_error("--lens-file and --calibration both give the lens: choose one");
    if (opt.lens_file)
        apply_lens_file();
    if (opt.calibration[0])
        apply_calibration();
    if ((opt.tilt[0] != 0 || opt.tilt[1] != 0) && !O.rotated) {
        wp_rotation_from_ypr(O.rotation, 0, opt.tilt[0], opt.tilt[1]);
        O.rotated = true;
    }
    if (opt.ground != GROUND_ALPHA && O.projection && !strcmp(O.projection, "halfcube"))
        cli_usage_error("--ground: a half cube has no ground");
    if (opt.lens == &wp_proj_polynomial && opt.f.ncoef == 0)
        cli_usage_error("--lens polynomial needs --coefficients");
    if (opt.f.ncoef > 0 && opt.lens != &wp_proj_polynomial && !opt.lens_file)
        cli_usage_error("--coefficients are for --lens polynomial");
    wp_error err = {0};
    wp_color *color = NULL;
    if (cli_color(&O, &color, &err) != WP_OK)
        cli_fail(&err);
    colour_cfg = color;
    int code = 0;
    if (opt.output) {
        if (opt.write_lens && opt.circle_per_frame)
            cli_usage_error("--write-lens: with --circle-per-frame a batch has no one lens");
        code = run_batch();
        if (opt.write_lens && (opt.center_given || opt.f.ncoef > 0)) {
            wp_lens l = {.cls = opt.lens, .f = opt.f, .center = true};
            memcpy(l.tilt, opt.tilt, sizeof l.tilt);
            write_lens(&l);
        }
    } else {
        if (O.npos != 2)
            cli_usage_error("expected INPUT OUTPUT, or -o TEMPLATE and inputs (got %d "
                            "argument%s)", O.npos, O.npos == 1 ? "" : "s");
        cli_check_outputs(&O, O.pos[1]);
        code = seq_run(&O, &opt.seq, NULL, O.pos[0], O.pos[1], frame, NULL);
        if (code == 0 && opt.write_lens && frame_lens_set)
            write_lens(&frame_lens);
    }
    wp_color_destroy(color);
    return code;
}
