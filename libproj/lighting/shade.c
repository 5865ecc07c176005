/* shade.c — Greene's spheres (see wp_shade.h).
 *
 * Every pixel is independent: its coverage by the disc, the normal at the
 * centroid of its covered part, one bilinear read of the diffuse table and
 * one footprint read of the specular source whose axes come from the
 * reflected (or refracted) rays through the pixel's corners. Corners off
 * the disc are pulled onto its rim, where the normal is perpendicular to
 * the view: a rim pixel's cone then reaches the grazing reflection, as the
 * pixel itself does. Threads take rows from a shared counter; each pixel
 * depends only on its position, so any thread count gives the same image.
 */
#include "wp_shade.h"

#include "wp_sh.h"

#include <math.h>
#include <pthread.h>
#include <stdatomic.h>
#include <string.h>
#include <unistd.h>

#define SUB 8 /* coverage sub-samples per pixel side at the rim */

void wp_shade_options_init(wp_shade_options *opt)
{
    memset(opt, 0, sizeof *opt);
    opt->size = 128;
    opt->radius_fraction = 0.9;
    opt->filter = WP_FILTER_EWA;
    wp_rotation_identity(opt->rotation);
    opt->scale = 1;
}

int wp_shade_default_spheres(wp_shade_sphere out[WP_SHADE_MAX_SPHERES])
{
    for (int i = 0; i < 5; i++)
        out[i] = (wp_shade_sphere){1 - i / 4.0, i / 4.0, 0};
    return 5;
}

static void rotate(const double R[3][3], const double v[3], double out[3])
{
    for (int i = 0; i < 3; i++)
        out[i] = R[i][0] * v[0] + R[i][1] * v[1] + R[i][2] * v[2];
}

void wp_shade_normal(const wp_shade_options *opt, double sx, double sy,
                     double n[3], double view[3])
{
    double rr = sx * sx + sy * sy;
    if (rr > 1) { /* onto the rim */
        double l = sqrt(rr);
        sx /= l;
        sy /= l;
        rr = 1;
    }
    double local[3] = {-sx, sy, -sqrt(fmax(0.0, 1 - rr))};
    double fwd[3] = {0, 0, 1};
    rotate(opt->rotation, local, n);
    rotate(opt->rotation, fwd, view);
}

void wp_shade_bounce(double ior, const double d[3], const double n[3], double out[3])
{
    double dn = d[0] * n[0] + d[1] * n[1] + d[2] * n[2];
    if (ior <= 0) {
        for (int i = 0; i < 3; i++)
            out[i] = d[i] - 2 * dn * n[i];
        return;
    }
    double eta = 1 / ior, cosi = -dn;
    double k = 1 - eta * eta * (1 - cosi * cosi);
    if (k < 0) { /* total internal reflection (only for ior < 1) */
        wp_shade_bounce(0, d, n, out);
        return;
    }
    double a = eta * cosi - sqrt(k);
    for (int i = 0; i < 3; i++)
        out[i] = eta * d[i] + a * n[i];
    double l = sqrt(out[0] * out[0] + out[1] * out[1] + out[2] * out[2]);
    for (int i = 0; i < 3; i++)
        out[i] /= l;
}

/* The direction for a disc position (sx, sy). */
static void ray(const wp_shade_options *opt, double sx, double sy, double n[3],
                double r[3])
{
    double d[3];
    wp_shade_normal(opt, sx, sy, n, d);
    wp_shade_bounce(opt->ior, d, n, r);
}

/* Adds a circle of radius t (a gloss cone's tangent) to the footprint
 * spanned by du, dv around the unit r: the covariances add, and the
 * Cholesky factor of the sum gives the new axes. */
static void widen(const double r[3], double t, double du[3], double dv[3])
{
    double e1[3], e2[3];
    wp_lobe_frame(r, e1, e2);
    double u1 = 0, u2 = 0, v1 = 0, v2 = 0;
    for (int i = 0; i < 3; i++) {
        u1 += du[i] * e1[i], u2 += du[i] * e2[i];
        v1 += dv[i] * e1[i], v2 += dv[i] * e2[i];
    }
    double c11 = u1 * u1 + v1 * v1 + t * t, c12 = u1 * u2 + v1 * v2,
           c22 = u2 * u2 + v2 * v2 + t * t;
    double l11 = sqrt(c11), l21 = c12 / l11, l22 = sqrt(fmax(c22 - l21 * l21, 0.0));
    for (int i = 0; i < 3; i++) {
        du[i] = l11 * e1[i] + l21 * e2[i];
        dv[i] = l22 * e2[i];
    }
}

typedef struct job {
    const wp_source *diffuse, *specular;
    const wp_shade_sphere *spheres;
    const wp_shade_options *opt;
    int colour;
    wp_image *img;
    atomic_long next_row, rows_done;
} job;

static void shade_pixel(const job *jb, int x, int y, float *px)
{
    const wp_shade_options *opt = jb->opt;
    int size = opt->size, k = x / size, out_ch = jb->img->channels;
    const wp_shade_sphere *sp = &jb->spheres[k];
    double rho = opt->radius_fraction * size / 2;
    double cx = x - k * size + 0.5 - size / 2.0, cy = size / 2.0 - (y + 0.5);
    double dist = hypot(cx, cy);
    double cover = 1, mx = cx, my = cy;
    if (dist - M_SQRT1_2 >= rho) {
        cover = 0;
    } else if (dist + M_SQRT1_2 > rho) {
        int in = 0;
        double sx = 0, sy = 0;
        for (int j = 0; j < SUB; j++)
            for (int i = 0; i < SUB; i++) {
                double ux = cx + (i + 0.5) / SUB - 0.5, uy = cy - (j + 0.5) / SUB + 0.5;
                if (ux * ux + uy * uy < rho * rho) {
                    in++;
                    sx += ux, sy += uy;
                }
            }
        cover = (double)in / (SUB * SUB);
        if (in) {
            mx = sx / in;
            my = sy / in;
        }
    }
    float bg[3] = {0, 0, 0};
    if (opt->background)
        memcpy(bg, opt->background_rgb, sizeof bg);
    if (cover == 0) {
        for (int c = 0; c < out_ch; c++)
            px[c] = c < 3 && c < jb->colour ? bg[c] : 0;
        return;
    }
    double n[3], r[3], rc[4][3], nc[3];
    ray(opt, mx / rho, my / rho, n, r);
    double h = 0.5 / rho;
    for (int c = 0; c < 4; c++) /* (−,+) (+,+) (−,−) (+,−): across, then down */
        ray(opt, mx / rho + (c & 1 ? h : -h), my / rho + (c & 2 ? -h : h), nc, rc[c]);
    double du[3], dv[3];
    for (int i = 0; i < 3; i++) {
        du[i] = 0.5 * ((rc[1][i] - rc[0][i]) + (rc[3][i] - rc[2][i]));
        dv[i] = 0.5 * ((rc[2][i] - rc[0][i]) + (rc[3][i] - rc[1][i]));
    }
    if (sp->gloss > 0)
        widen(r, tan(fmin(sp->gloss, 85.0) * M_PI / 180), du, dv);
    float D[WP_MAX_CHANNELS] = {0}, S[WP_MAX_CHANNELS] = {0};
    double zero[3] = {0, 0, 0};
    if (sp->dc != 0)
        wp_source_sample_footprint(jb->diffuse, WP_FILTER_BILINEAR, n, zero, zero, D);
    if (sp->sc != 0)
        wp_source_sample_footprint(jb->specular, opt->filter, r, du, dv, S);
    for (int c = 0; c < jb->colour; c++) {
        double v = opt->scale * (sp->dc * D[c] + sp->sc * S[c]) * cover;
        px[c] = (float)(v + (c < 3 ? bg[c] : 0) * (1 - cover));
    }
    if (!opt->background)
        px[jb->colour] = (float)cover;
}

static void work(job *jb, bool report)
{
    wp_image *img = jb->img;
    for (;;) {
        long y = atomic_fetch_add(&jb->next_row, 1);
        if (y >= img->height)
            break;
        for (int x = 0; x < img->width; x++)
            shade_pixel(jb, x, (int)y, wp_image_pixel(img, x, (int)y));
        long done = atomic_fetch_add(&jb->rows_done, 1) + 1;
        if (report && jb->opt->progress)
            jb->opt->progress(jb->opt->progress_user, (double)done / img->height);
    }
}

static void *worker(void *arg)
{
    work(arg, false);
    return NULL;
}

wp_status wp_shade_render(const wp_source *diffuse, const wp_source *specular,
                          const wp_shade_sphere *spheres, int count, int colour,
                          const wp_shade_options *opt, wp_image **out,
                          wp_error *err)
{
    *out = NULL;
    if (count < 1 || count > WP_SHADE_MAX_SPHERES)
        return wp_error_set(err, WP_ERR_USAGE, "%d spheres (1 to %d)", count,
                            WP_SHADE_MAX_SPHERES);
    if (opt->size < 4 || opt->size > 16384 || !(opt->radius_fraction > 0) ||
        opt->radius_fraction > 1 || !(opt->ior >= 0))
        return wp_error_set(err, WP_ERR_USAGE, "bad sphere options");
    if (diffuse->channels != specular->channels)
        return wp_error_set(err, WP_ERR_USAGE,
                            "diffuse table has %d channels, environment %d",
                            diffuse->channels, specular->channels);
    if (colour <= 0 || colour > specular->channels)
        colour = specular->channels;
    if (opt->filter == WP_FILTER_EWA && specular->planes && !specular->pyramid)
        return wp_error_set(err, WP_ERR_USAGE,
                            "the ewa filter needs the environment's mip pyramid");
    int channels = colour + (opt->background ? 0 : 1);
    if (channels > WP_MAX_CHANNELS)
        return wp_error_set(err, WP_ERR_USAGE, "too many channels");
    wp_image *img = NULL;
    wp_status s = wp_image_create(&img, count * opt->size, opt->size, channels, err);
    if (s != WP_OK)
        return s;
    img->alpha = opt->background ? -1 : colour;
    if (!opt->background)
        strcpy(img->chname[colour], "A");
    job jb = {.diffuse = diffuse, .specular = specular, .spheres = spheres,
              .opt = opt, .colour = colour, .img = img};
    atomic_init(&jb.next_row, 0);
    atomic_init(&jb.rows_done, 0);
    int nt = opt->threads;
    if (nt <= 0) {
        long n = sysconf(_SC_NPROCESSORS_ONLN);
        nt = n < 1 ? 1 : (n > 64 ? 64 : (int)n);
    }
    pthread_t tid[64];
    int started = 0;
    for (int i = 1; i < nt && i < 64; i++) {
        if (pthread_create(&tid[started], NULL, worker, &jb) != 0)
            break; /* fewer threads: the same image, later */
        started++;
    }
    work(&jb, true);
    for (int i = 0; i < started; i++)
        pthread_join(tid[i], NULL);
    *out = img;
    return WP_OK;
}

wp_status wp_shade_diffuse_table(wp_source **out, const wp_sh *sh, int height,
                                 wp_error *err)
{
    *out = NULL;
    wp_source *fn = NULL;
    wp_image *img = NULL;
    wp_proj ll;
    wp_resample_options ro;
    wp_resample_options_init(&ro);
    ro.filter = WP_FILTER_BILINEAR; /* a function source: its value at each centre */
    wp_status s = wp_sh_diffuse_source(&fn, sh, err);
    if (s == WP_OK)
        s = wp_proj_init(&ll, &wp_proj_latlong, 2 * height, height, err);
    if (s == WP_OK)
        s = wp_image_create(&img, 2 * height, height, sh->channels, err);
    if (s == WP_OK)
        s = wp_resample(fn, &ll, &img, &ro, err);
    if (s == WP_OK)
        s = wp_source_create(out, &ll, &img, err);
    wp_source_destroy(fn);
    wp_image_destroy(img);
    return s;
}
