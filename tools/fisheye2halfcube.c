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
    OPT_VERBOSE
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
    seq_opts seq;
} options;

static options opt = {.lens = &wp_proj_equidistant, .f = {.fov = 180}};

static const int shared[] = {OPT_SIZE, OPT_FILTER, OPT_SUPERSAMPLE, OPT_PROJECTION,
                             OPT_LAYOUT, OPT_FACE_ORDER, OPT_FACE_ROTATION,
                             OPT_ROTATE, OPT_TYPE, OPT_COMPRESSION, OPT_FORMAT,
                             OPT_CS_IN, OPT_CS_OUT, OPT_THREADS, OPT_QUIET,
                             OPT_HELP, OPT_VERSION, 0};

static const cli_option own[] = {
    {OPT_PROJECTION, "projection", 'p', "NAME",
     "output projection: halfcube (the default), cube, latlong, equalarea, "
     "angular or mirrorball; --layout alone means cube"},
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
    SEQ_RANGE_OPTIONS,
    {0, NULL, 0, NULL, NULL},
};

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
    case OPT_PROJECTION: {
        const wp_proj_class *c = wp_proj_find(v);
        if (!c || wp_fisheye_is(c))
            cli_usage_error("--projection: '%s' is not an output projection (halfcube, "
                            "cube, latlong, equalarea, angular, mirrorball)", v);
        return false;
    }
    case OPT_LENS:
        opt.lens = wp_proj_find(v);
        opt.lens_given = true;
        if (!opt.lens || !wp_fisheye_is(opt.lens))
            cli_usage_error("--lens: unknown lens '%s' (equidistant, equisolid, "
                            "orthographic, stereographic, polynomial)", v);
        return true;
    case OPT_FOV: opt.f.fov = number("fov", v, 1, 360); return true;
    case OPT_CENTER:
        if (sscanf(v, "%lf,%lf%c", &opt.f.cx, &opt.f.cy, &tail) != 2 ||
            !isfinite(opt.f.cx) || !isfinite(opt.f.cy))
            cli_usage_error("--center: '%s' is not X,Y in pixels", v);
        opt.center_given = true;
        return true;
    case OPT_RADIUS: opt.f.radius = number("radius", v, 1e-3, 1e7); return true;
    case OPT_NORTH: opt.f.north = number("north", v, -3600, 3600); return true;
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
    case OPT_VERBOSE: opt.verbose = true; return true;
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
};

static cli_opts O;
static const wp_color *colour_cfg;

/* ---- one file ---- */

static wp_status composite_ground(wp_image *const out[], wp_image *const mir[],
                                  int count)
{
    for (int i = 0; i < count; i++) {
        wp_image *a = out[i], *m = mir[i];
        int al = a->alpha, c = a->channels;
        if (al < 0)
            continue;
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
                    float g = opt.ground == GROUND_MIRROR ? q[k] / am
                              : opt.ground == GROUND_COLOUR && k < 3 ? opt.colour[k]
                                                                   : 0.0f;
                    p[k] += w * g;
                }
                p[al] += w;
            }
    }
    return WP_OK;
}

static wp_status convert(const char *in, const char *outp, int threads, bool progress,
                         char *report, size_t report_size, wp_error *err)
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
     * circle is the default one. */
    const wp_proj_class *lcls = opt.lens;
    const char *mp = wp_meta_get(&img->meta, "worldproj:projection");
    const wp_proj_class *mc = mp ? wp_proj_find(mp) : NULL;
    bool tagged = mc && wp_fisheye_is(mc);
    if (tagged && !opt.lens_given)
        lcls = mc;
    wp_fisheye f = opt.f;
    double rms = -1;
    if (tagged && f.ncoef == 0) {
        if (!opt.center_given)
            f.cx = 0.5 * img->width, f.cy = 0.5 * img->height;
        if (!(f.radius > 0))
            f.radius = 0.5 * (img->width < img->height ? img->width : img->height);
    } else if (f.ncoef == 0 && !(f.radius > 0 && opt.center_given)) {
        double cx, cy, r;
        if ((s = wp_fisheye_find_circle(img, &cx, &cy, &r, &rms, err)) != WP_OK)
            goto done;
        if (!opt.center_given)
            f.cx = cx, f.cy = cy;
        if (!(f.radius > 0))
            f.radius = r;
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
             rms >= 0 ? " (found" : tagged ? " (from the file" : " (given", ")", lcls->name,
             f.fov, f.north);
    if (rms >= 0) {
        size_t k = strlen(report);
        snprintf(report + k, report_size - k, ", circle fit rms %.2f px", rms);
    }
    if ((s = wp_image_add_coverage_alpha(img, &lens, err)) != WP_OK ||
        (s = wp_source_create(&src, &lens, inputs, err)) != WP_OK ||
        (O.filter == WP_FILTER_EWA && (s = wp_source_build_pyramid(src, err)) != WP_OK))
        goto done;

    /* The output. */
    wp_layout custom;
    const wp_layout *L = cli_layout(&O, &custom);
    const wp_proj_class *cls = O.projection ? wp_proj_find(O.projection)
                               : L || cli_is_template(outp) ? &wp_proj_cube
                                                            : &wp_proj_halfcube;
    if (!L && cli_is_template(outp))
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
    ro.threads = threads;
    if (!progress)
        ro.progress = NULL;
    if ((s = wp_proj_init(&dst, cls, w, h, err)) != WP_OK ||
        (s = wp_envmap_render(src, &dst, L, img, &ro, outputs, &nout, err)) != WP_OK)
        goto done;
    if (opt.ground != GROUND_ALPHA && cls != &wp_proj_halfcube) {
        /* Reflect in the horizon: d samples the photograph at R·F·d. */
        for (int k = 0; k < 3; k++)
            ro.rotation[k][1] = -ro.rotation[k][1];
        ro.progress = NULL;
        if ((s = wp_envmap_render(src, &dst, L, img, &ro, mirrored, &nmir, err)) != WP_OK ||
            (s = composite_ground(outputs, mirrored, nout)) != WP_OK)
            goto done;
    }
    if (progress)
        cli_progress_done();
    char fov[32];
    snprintf(fov, sizeof fov, "%g", f.fov);
    for (int i = 0; i < nout && s == WP_OK; i++)
        if ((s = wp_meta_set(&outputs[i]->meta, "worldproj:lens", lcls->name, err)) ==
            WP_OK)
            s = wp_meta_set(&outputs[i]->meta, "worldproj:fov", fov, err);
    if (s == WP_OK)
        s = cli_write(&O, colour_cfg, outp, outputs, nout, err);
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
} job;

typedef struct batch {
    job *jobs;
    int count, next, done, threads_each;
    pthread_mutex_t lock;
    pthread_cond_t changed;
} batch;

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
        j->status = convert(j->in, j->out, b->threads_each, false, j->report,
                            sizeof j->report, &j->err);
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

/* One frame of a sequence (or the one file): INPUT's frame `fr` into outp. */
static wp_status frame(void *user, int fr, const char *outp, int threads, bool progress,
                       wp_error *err)
{
    (void)user;
    char in[4096], report[512];
    if (!seq_name(in, sizeof in, O.pos[0], fr))
        return wp_error_set(err, WP_ERR_USAGE, "%s: name too long", O.pos[0]);
    wp_status s = convert(in, outp, threads, progress, report, sizeof report, err);
    if (s == WP_OK && opt.verbose)
        fprintf(stderr, "%s: %s\n", cli_progname, report);
    return s;
}

static int run_batch(void)
{
    char **ins;
    int n = collect_inputs(&ins);
    if (n == 0) {
        fprintf(stderr, "%s: no input images found\n", cli_progname);
        return 66;
    }
    static char dir_template[4096];
    size_t len = strlen(opt.output);
    struct stat st;
    if (len && (opt.output[len - 1] == '/' ||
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
    if (n > 1 && !strstr(opt.output, "{name}") && !strstr(opt.output, "{n}"))
        cli_usage_error("-o: '%s' needs {name} or {n} for %d inputs", opt.output, n);
    batch b = {.count = n};
    b.jobs = calloc((size_t)n, sizeof *b.jobs);
    for (int i = 0; i < n; i++) {
        b.jobs[i].in = ins[i];
        b.jobs[i].out = seq_batch_name(opt.output, ins[i], i + 1);
        if (!b.jobs[i].out) {
            fprintf(stderr, "%s: out of memory\n", cli_progname);
            exit(70);
        }
        if (!strcmp(b.jobs[i].in, "-") || !strcmp(b.jobs[i].out, "-"))
            cli_usage_error("-o: a batch reads and writes files, not '-'");
    }
    long cores = sysconf(_SC_NPROCESSORS_ONLN);
    int total = O.threads ? O.threads : (int)(cores > 0 ? cores : 1);
    int workers = total < n ? total : n;
    b.threads_each = total / workers > 0 ? total / workers : 1;
    pthread_mutex_init(&b.lock, NULL);
    pthread_cond_init(&b.changed, NULL);
    pthread_t *tid = calloc((size_t)workers, sizeof *tid);
    for (int i = 0; i < workers; i++)
        pthread_create(&tid[i], NULL, worker, &b);
    pthread_mutex_lock(&b.lock);
    while (b.done < n) {
        cli_progress(&O, (double)b.done / n);
        pthread_cond_wait(&b.changed, &b.lock);
    }
    pthread_mutex_unlock(&b.lock);
    cli_progress(&O, 1.0);
    for (int i = 0; i < workers; i++)
        pthread_join(tid[i], NULL);
    cli_progress_done();
    int failed = 0, code = 0;
    for (int i = 0; i < n; i++) {
        job *j = &b.jobs[i];
        if (j->status == WP_OK) {
            if (opt.verbose)
                fprintf(stderr, "%s: %s -> %s\n", cli_progname, j->report, j->out);
            continue;
        }
        fprintf(stderr, "%s: %s\n", cli_progname, j->err.msg);
        if (!failed++)
            code = wp_status_exit_code(j->status);
    }
    if (failed)
        fprintf(stderr, "%s: %d of %d files failed\n", cli_progname, failed, n);
    for (int i = 0; i < n; i++) {
        free(b.jobs[i].in);
        free(b.jobs[i].out);
    }
    free(b.jobs);
    free(ins);
    free(tid);
    return code;
}

int main(int argc, char **argv)
{
    cli_parse(&tool, argc, argv, &O);
    if (opt.ground != GROUND_ALPHA && O.projection && !strcmp(O.projection, "halfcube"))
        cli_usage_error("--ground: a half cube has no ground");
    if (opt.lens == &wp_proj_polynomial && opt.f.ncoef == 0)
        cli_usage_error("--lens polynomial needs --coefficients");
    if (opt.f.ncoef > 0 && opt.lens != &wp_proj_polynomial)
        cli_usage_error("--coefficients are for --lens polynomial");
    wp_error err = {0};
    wp_color *color = NULL;
    if (cli_color(&O, &color, &err) != WP_OK)
        cli_fail(&err);
    colour_cfg = color;
    int code = 0;
    if (opt.output) {
        code = run_batch();
    } else {
        if (O.npos != 2)
            cli_usage_error("expected INPUT OUTPUT, or -o TEMPLATE and inputs (got %d "
                            "argument%s)", O.npos, O.npos == 1 ? "" : "s");
        code = seq_run(&O, &opt.seq, NULL, O.pos[0], O.pos[1], frame, NULL);
    }
    wp_color_destroy(color);
    return code;
}
