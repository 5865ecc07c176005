/* resample.c — the one resampling engine (principle in wp_resample.h).
 *
 * Work is a list of output rows over every plane, handed out in fixed
 * chunks from an atomic counter; each pixel depends only on its own
 * position, so the image is the same for any number of threads. The
 * calling thread works too, and is the only one that reports progress.
 * A row is worked in batches: the output projection gives the directions
 * of a run of positions (wp_proj_to_dir_row), the rotation turns them, the
 * input projection finds their positions (wp_proj_from_dir_row) and one
 * filter loop reads them (wp__filter_row), so no inner loop calls through a
 * pointer or branches on the projection or filter. Supersampling takes
 * n × n samples on a regular grid inside the output pixel (each one
 * bilinear in the input) and averages them, counting samples without a
 * direction as zero so that a projection's rim is antialiased. Only EWA
 * needs a footprint: for it alone the engine asks
 * both projections for their Jacobians and chains them through the
 * rotation, J = ∂(x,y)/∂dir · R · ∂dir/∂(x,y), all on the stack.
 */
#include "fastmath.h"
#include "filter.h"

#include <pthread.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#define CHUNK_ROWS 4

typedef struct job {
    const wp_source *src;
    const wp_proj *dst;
    const wp__out_map *map;
    const wp_resample_options *opt;
    bool rotate;
    long total_rows;
    atomic_long next_row;
    atomic_long rows_done;
} job;

/* A row's directions, rotated and projected into the input: the engine's
 * inner loop, in batches of at most TRACE samples so that everything
 * stays on the stack and in the cache. */
#define TRACE 1024
#define EWA_TRACE 256

typedef struct trace {
    double dx[TRACE], dy[TRACE], dz[TRACE], sx[TRACE], sy[TRACE];
    int pl[TRACE];
    unsigned char ok[TRACE], ok2[TRACE];
    double Jt[EWA_TRACE][3][2], Jf[EWA_TRACE][2][3]; /* EWA's Jacobians */
    double J[EWA_TRACE][2][2];                       /* and their chain */
} trace;

/* The directions of samples (x0 + i·step, y) of the output's plane,
 * i < n, turned by the rotation; with jac, their Jacobians Jt = ∂d/∂(x, y)
 * too, turned alike. */
static void trace_dirs(const job *jb, trace *t, int plane, double x0, double step,
                       double y, int n, bool jac)
{
    wp_proj_to_dir_row(jb->dst, plane, x0, step, y, n, t->dx, t->dy, t->dz, t->ok,
                       jac ? t->Jt : NULL);
    if (!jb->rotate)
        return;
    const double(*R)[3] = jb->opt->rotation;
    for (int i = 0; i < n; i++) {
        double a = t->dx[i], b = t->dy[i], c = t->dz[i], J[3][2];
        t->dx[i] = R[0][0] * a + R[0][1] * b + R[0][2] * c;
        t->dy[i] = R[1][0] * a + R[1][1] * b + R[1][2] * c;
        t->dz[i] = R[2][0] * a + R[2][1] * b + R[2][2] * c;
        if (!jac)
            continue;
        for (int r = 0; r < 3; r++)
            for (int k = 0; k < 2; k++)
                J[r][k] = R[r][0] * t->Jt[i][0][k] + R[r][1] * t->Jt[i][1][k] +
                          R[r][2] * t->Jt[i][2][k];
        memcpy(t->Jt[i], J, sizeof J);
    }
}

/* A direction source's values for the traced directions, into out + i·ostep
 * floats (zeros without a direction). */
static void trace_fn(const wp_source *src, const trace *t, int n, float *out,
                     ptrdiff_t ostep)
{
    for (int i = 0; i < n; i++) {
        float *o = out + (ptrdiff_t)i * ostep;
        if (t->ok[i])
            src->fn(src->fn_user, (const double[3]){t->dx[i], t->dy[i], t->dz[i]}, o);
        else
            memset(o, 0, sizeof(float) * (size_t)src->channels);
    }
}

/* Samples (x0 + i·step, y) of the output's plane, i < n ≤ TRACE, read
 * from the input into out + i·ostep floats (zeros without a direction). */
static void trace_row(const job *jb, trace *t, int plane, double x0, double step,
                      double y, int n, float *out, ptrdiff_t ostep)
{
    const wp_source *src = jb->src;
    trace_dirs(jb, t, plane, x0, step, y, n, false);
    if (src->fn) {
        trace_fn(src, t, n, out, ostep);
        return;
    }
    wp_proj_from_dir_row(&src->proj, n, t->dx, t->dy, t->dz, t->pl, t->sx, t->sy,
                         t->ok2, NULL);
    for (int i = 0; i < n; i++)
        t->ok[i] &= t->ok2[i];
    wp__filter_row(src->plane, jb->opt->filter, n, t->pl, t->sx, t->sy, t->ok, out,
                   ostep);
}

/* J = Jf · Jt for n pixels. */
WP__ROW_CLONES static void chain(int n, const double (*restrict Jf)[2][3],
                                 const double (*restrict Jt)[3][2],
                                 double (*restrict J)[2][2])
{
    for (int i = 0; i < n; i++)
        for (int r = 0; r < 2; r++)
            for (int k = 0; k < 2; k++)
                J[i][r][k] = Jf[i][r][0] * Jt[i][0][k] + Jf[i][r][1] * Jt[i][1][k] +
                             Jf[i][r][2] * Jt[i][2][k];
}

/* EWA: each output pixel's footprint is the chain J = ∂(x,y)/∂dir · R · Jt
 * of the traced Jacobians. */
static void do_row_ewa(const job *jb, trace *t, int plane, int y)
{
    const wp_source *src = jb->src;
    int w = jb->dst->width;
    const wp__out_map *m = &jb->map[plane];
    float *row = m->base + (ptrdiff_t)y * m->dy;
    for (int x0 = 0; x0 < w; x0 += EWA_TRACE) {
        int n = w - x0 < EWA_TRACE ? w - x0 : EWA_TRACE;
        float *out = row + (ptrdiff_t)x0 * m->dx;
        trace_dirs(jb, t, plane, x0 + 0.5, 1.0, y + 0.5, n, true);
        if (src->fn) {
            trace_fn(src, t, n, out, m->dx);
            continue;
        }
        wp_proj_from_dir_row(&src->proj, n, t->dx, t->dy, t->dz, t->pl, t->sx, t->sy,
                             t->ok2, t->Jf);
        for (int i = 0; i < n; i++)
            t->ok[i] &= t->ok2[i];
        chain(n, (const double(*)[2][3])t->Jf, (const double(*)[3][2])t->Jt, t->J);
        wp__ewa_row(src, n, t->pl, t->sx, t->sy, (const double(*)[2][2])t->J, t->ok,
                    out, m->dx);
    }
}

static void do_row(const job *jb, trace *t, int plane, int y)
{
    const wp_proj *dst = jb->dst;
    int ch = jb->src->channels, w = dst->width;
    const wp__out_map *m = &jb->map[plane];
    float *row = m->base + (ptrdiff_t)y * m->dy;
    if (jb->opt->filter == WP_FILTER_EWA) {
        do_row_ewa(jb, t, plane, y);
        return;
    }
    if (jb->opt->filter != WP_FILTER_SUPERSAMPLE) {
        for (int x0 = 0; x0 < w; x0 += TRACE) {
            int n = w - x0 < TRACE ? w - x0 : TRACE;
            trace_row(jb, t, plane, x0 + 0.5, 1.0, y + 0.5, n,
                      row + (ptrdiff_t)x0 * m->dx, m->dx);
        }
        return;
    }
    /* Supersampling: n × n samples on a regular grid inside each pixel,
     * one sub-row of the segment's pixels at a time. */
    int n = jb->opt->supersample > 0 ? jb->opt->supersample : 4;
    enum { BUDGET = 4 * TRACE }; /* floats of samples, and of sums */
    int seg = BUDGET / (n * ch);
    seg = seg > TRACE / n ? TRACE / n : (seg < 1 ? 1 : seg);
    float val[BUDGET], acc[BUDGET];
    float inv = 1.0f / (float)(n * n);
    for (int x0 = 0; x0 < w; x0 += seg) {
        int np = w - x0 < seg ? w - x0 : seg;
        memset(acc, 0, sizeof(float) * (size_t)(np * ch));
        for (int j = 0; j < n; j++) {
            trace_row(jb, t, plane, x0 + 0.5 / n, 1.0 / n, y + (j + 0.5) / n, np * n,
                      val, ch);
            for (int p = 0; p < np; p++)
                for (int i = 0; i < n; i++)
                    for (int c = 0; c < ch; c++)
                        acc[p * ch + c] += val[(p * n + i) * ch + c];
        }
        for (int p = 0; p < np; p++) {
            float *o = row + (ptrdiff_t)(x0 + p) * m->dx;
            for (int c = 0; c < ch; c++)
                o[c] = acc[p * ch + c] * inv;
        }
    }
}

static void work(job *jb, bool report)
{
    int h = jb->dst->height;
    trace t;
    for (;;) {
        long r0 = atomic_fetch_add(&jb->next_row, CHUNK_ROWS);
        if (r0 >= jb->total_rows)
            break;
        long r1 = r0 + CHUNK_ROWS < jb->total_rows ? r0 + CHUNK_ROWS : jb->total_rows;
        for (long r = r0; r < r1; r++)
            do_row(jb, &t, (int)(r / h), (int)(r % h));
        long done = atomic_fetch_add(&jb->rows_done, r1 - r0) + (r1 - r0);
        if (report && jb->opt->progress)
            jb->opt->progress(jb->opt->progress_user,
                              (double)done / (double)jb->total_rows);
    }
}

static void *worker(void *arg)
{
    work(arg, false);
    return NULL;
}

void wp_resample_options_init(wp_resample_options *opt)
{
    memset(opt, 0, sizeof *opt);
    opt->filter = WP_FILTER_BILINEAR;
    opt->supersample = 4;
    wp_rotation_identity(opt->rotation);
}

static int default_threads(void)
{
    long n = sysconf(_SC_NPROCESSORS_ONLN);
    return n < 1 ? 1 : (n > 256 ? 256 : (int)n);
}

wp_status wp_resample(const wp_source *src, const wp_proj *dst,
                      wp_image *const out[], const wp_resample_options *opt,
                      wp_error *err)
{
    int planes = dst->cls->planes;
    wp__out_map map[6];
    for (int i = 0; i < planes; i++) {
        if (out[i]->width != dst->width || out[i]->height != dst->height ||
            out[i]->channels != src->channels)
            return wp_error_set(err, WP_ERR_INTERNAL,
                                "output plane %d is %d×%d×%d, expected %d×%d×%d",
                                i, out[i]->width, out[i]->height,
                                out[i]->channels, dst->width, dst->height,
                                src->channels);
        map[i].base = out[i]->data;
        map[i].dx = out[i]->channels;
        map[i].dy = (ptrdiff_t)out[i]->stride;
    }
    return wp__resample_mapped(src, dst, map, opt, err);
}

wp_status wp__resample_mapped(const wp_source *src, const wp_proj *dst,
                              const wp__out_map map[], const wp_resample_options *opt,
                              wp_error *err)
{
    int planes = dst->cls->planes;
    if ((unsigned)opt->filter >= WP_FILTER_COUNT)
        return wp_error_set(err, WP_ERR_USAGE, "unknown filter %d", opt->filter);
    if (opt->filter == WP_FILTER_EWA && src->planes && !src->pyramid)
        return wp_error_set(err, WP_ERR_USAGE,
                            "the ewa filter needs the input's mip pyramid "
                            "(wp_source_build_pyramid)");
    job jb = {
        .src = src, .dst = dst, .map = map, .opt = opt,
        .rotate = !wp_rotation_is_identity(opt->rotation),
        .total_rows = (long)planes * dst->height,
    };
    atomic_init(&jb.next_row, 0);
    atomic_init(&jb.rows_done, 0);
    int nt = opt->threads > 0 ? opt->threads : default_threads();
    long max_useful = (jb.total_rows + CHUNK_ROWS - 1) / CHUNK_ROWS;
    if (nt > max_useful)
        nt = (int)max_useful;
    pthread_t tid[256];
    int started = 0;
    for (int i = 1; i < nt && i < 256; i++) {
        if (pthread_create(&tid[started], NULL, worker, &jb) != 0)
            break; /* fewer threads: same result, only slower */
        started++;
    }
    work(&jb, true);
    for (int i = 0; i < started; i++)
        pthread_join(tid[i], NULL);
    return WP_OK;
}
