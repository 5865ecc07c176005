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
 * needs a footprint: for it alone the engine asks both projections for
 * their Jacobians, as rows of one array per entry (wp_jac_row), and
 * chains them through the rotation, J = ∂(x,y)/∂dir · R · ∂dir/∂(x,y),
 * all on the stack.
 */
#include "core/fastmath.h"
#include "sampling/sampling.h"

#include <math.h>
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
    atomic_int failed;   /* a pyramid level could not be built: stop */
    pthread_mutex_t err_lock;
    wp_error err;        /* the first failure's */
} job;

/* A row's directions, rotated and projected into the input: the engine's
 * inner loop, in batches of at most TRACE samples so that everything
 * stays on the stack and in the cache. */
#define TRACE 1024
#define EWA_TRACE 256
_Static_assert(EWA_TRACE % 4 == 0, "chain pads EWA's rows to a multiple of four");

typedef struct trace {
    double dx[TRACE], dy[TRACE], dz[TRACE], sx[TRACE], sy[TRACE];
    int pl[TRACE];
    unsigned char ok[TRACE], ok2[TRACE];
    /* EWA's Jacobians, one array per entry (wp_jac_row), and their chain */
    double jt[2][3][EWA_TRACE], jf[2][3][EWA_TRACE];
    double J[EWA_TRACE][2][2];
} trace;

static wp_jac_row jac_row(double (*a)[3][EWA_TRACE])
{
    return (wp_jac_row){{{a[0][0], a[0][1], a[0][2]}, {a[1][0], a[1][1], a[1][2]}}};
}

/* d ← R·d for n directions. */
WP__ROW_CLONES static void rotate(int n, const double (*R)[3], double *restrict dx,
                                  double *restrict dy, double *restrict dz)
{
    for (int i = 0; i < n; i++) {
        double a = dx[i], b = dy[i], c = dz[i];
        dx[i] = R[0][0] * a + R[0][1] * b + R[0][2] * c;
        dy[i] = R[1][0] * a + R[1][1] * b + R[1][2] * c;
        dz[i] = R[2][0] * a + R[2][1] * b + R[2][2] * c;
    }
}

/* The directions of samples (x0 + i·step, y) of the output's plane dst,
 * i < n, turned by the rotation R (NULL: none); with jac, their Jacobians
 * Jt = ∂d/∂(x, y) too, turned alike. */
static void trace_dirs(const wp_proj *dst, const double (*R)[3], trace *t, int plane,
                       double x0, double step, double y, int n, bool jac)
{
    wp_jac_row jt = jac_row(t->jt);
    wp_proj_to_dir_row(dst, plane, x0, step, y, n, t->dx, t->dy, t->dz, t->ok,
                       jac ? &jt : NULL);
    if (!R)
        return;
    rotate(n, R, t->dx, t->dy, t->dz);
    for (int a = 0; jac && a < 2; a++)
        rotate(n, R, t->jt[a][0], t->jt[a][1], t->jt[a][2]);
}

static const double (*rotation_of(const job *jb))[3]
{
    return jb->rotate ? (const double(*)[3])jb->opt->rotation : NULL;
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
    trace_dirs(jb->dst, rotation_of(jb), t, plane, x0, step, y, n, false);
    if (src->fn) {
        trace_fn(src, t, n, out, ostep);
        return;
    }
    wp_proj_from_dir_row(&src->view, n, t->dx, t->dy, t->dz, t->pl, t->sx, t->sy,
                         t->ok2, NULL);
    for (int i = 0; i < n; i++)
        t->ok[i] &= t->ok2[i];
    wp__filter_row(src->vplane, jb->opt->filter, n, t->pl, t->sx, t->sy, t->ok, out,
                   ostep);
}

/* J = Jf · Jt for n pixels, entry by entry from the rows' arrays (Jt
 * already turned by the rotation). Four pixels' 2×2 matrices make a 4×4
 * transpose into J; the vectoriser does that in 24 shuffles where in-lane
 * unpacks and lane swaps take 8, so with GNU C's vectors it is written
 * out, four pixels at a time: the arrays are padded with zeros to a
 * multiple of four (J has room). */
#if defined(__clang__) || (defined(__GNUC__) && __GNUC__ >= 12)
typedef double v4 __attribute__((vector_size(4 * sizeof(double))));

/* (Through pointers: vectors passed by value change the ABI where AVX
 * is off.) */
static inline void load4(v4 *v, const double *p) { memcpy(v, p, sizeof *v); }
static inline void store4(double (*p)[2], const v4 *v) { memcpy(p, v, sizeof *v); }

WP__ROW_CLONES static void chain(int n, trace *t, double (*J)[2][2])
{
    for (int i = n; i % 4; i++)
        for (int r = 0; r < 2; r++)
            for (int c = 0; c < 3; c++)
                t->jf[r][c][i] = t->jt[r][c][i] = 0;
    for (int i = 0; i < n; i += 4) {
        v4 f0, f1, f2, g0, g1, g2, a0, a1, a2, b0, b1, b2;
        load4(&f0, t->jf[0][0] + i), load4(&f1, t->jf[0][1] + i);
        load4(&f2, t->jf[0][2] + i), load4(&g0, t->jf[1][0] + i);
        load4(&g1, t->jf[1][1] + i), load4(&g2, t->jf[1][2] + i);
        load4(&a0, t->jt[0][0] + i), load4(&a1, t->jt[0][1] + i);
        load4(&a2, t->jt[0][2] + i), load4(&b0, t->jt[1][0] + i);
        load4(&b1, t->jt[1][1] + i), load4(&b2, t->jt[1][2] + i);
        v4 e00 = f0 * a0 + f1 * a1 + f2 * a2, e01 = f0 * b0 + f1 * b1 + f2 * b2;
        v4 e10 = g0 * a0 + g1 * a1 + g2 * a2, e11 = g0 * b0 + g1 * b1 + g2 * b2;
        v4 l0 = __builtin_shufflevector(e00, e01, 0, 4, 2, 6);
        v4 h0 = __builtin_shufflevector(e00, e01, 1, 5, 3, 7);
        v4 l1 = __builtin_shufflevector(e10, e11, 0, 4, 2, 6);
        v4 h1 = __builtin_shufflevector(e10, e11, 1, 5, 3, 7);
        v4 o0 = __builtin_shufflevector(l0, l1, 0, 1, 4, 5);
        v4 o1 = __builtin_shufflevector(h0, h1, 0, 1, 4, 5);
        v4 o2 = __builtin_shufflevector(l0, l1, 2, 3, 6, 7);
        v4 o3 = __builtin_shufflevector(h0, h1, 2, 3, 6, 7);
        store4(J[i], &o0), store4(J[i + 1], &o1);
        store4(J[i + 2], &o2), store4(J[i + 3], &o3);
    }
}
#else
WP__ROW_CLONES static void chain(int n, trace *t, double (*J)[2][2])
{
    for (int i = 0; i < n; i++)
        for (int r = 0; r < 2; r++)
            for (int k = 0; k < 2; k++)
                J[i][r][k] = t->jf[r][0][i] * t->jt[k][0][i] +
                             t->jf[r][1][i] * t->jt[k][1][i] +
                             t->jf[r][2][i] * t->jt[k][2][i];
}
#endif

/* EWA's footprints: samples (x0 + i, y) of plane of out, i < n ≤
 * EWA_TRACE, their positions in the input projection in and the chain J =
 * ∂(x,y)/∂dir · R · Jt of the traced Jacobians (R NULL: no rotation). */
static void footprints_step(const wp_proj *in, const wp_proj *out, const double (*R)[3],
                            trace *t, int plane, double x0, double step, double y, int n)
{
    trace_dirs(out, R, t, plane, x0, step, y, n, true);
    wp_jac_row jf = jac_row(t->jf);
    wp_proj_from_dir_row(in, n, t->dx, t->dy, t->dz, t->pl, t->sx, t->sy, t->ok2, &jf);
    for (int i = 0; i < n; i++)
        t->ok[i] &= t->ok2[i];
    chain(n, t, t->J);
}

static void footprints(const wp_proj *in, const wp_proj *out, const double (*R)[3],
                       trace *t, int plane, double x0, double y, int n)
{
    footprints_step(in, out, R, t, plane, x0, 1.0, y, n);
}

/* For tests (sampling.h): footprints into the caller's arrays. */
void wp__footprint_row(const wp_proj *in, const wp_proj *out, const double R[3][3],
                       int plane, double x0, double y, int n, int *pl, double *x,
                       double *yy, unsigned char *ok, double (*J)[2][2])
{
    trace t;
    footprints(in, out, R, &t, plane, x0, y, n);
    memcpy(pl, t.pl, sizeof(int) * (size_t)n);
    memcpy(x, t.sx, sizeof(double) * (size_t)n);
    memcpy(yy, t.sy, sizeof(double) * (size_t)n);
    memcpy(ok, t.ok, (size_t)n);
    memcpy(J, t.J, sizeof(double[2][2]) * (size_t)n);
}

/* The last pyramid level EWA may read for the n pixels with Jacobians J
 * (ok: those read). Its level is ⌊log2(b / WP__EWA_MINOR)⌋ or the next
 * (blended), b = max(σ₂, σ₁ / WP__EWA_MAX_ECC) for J's singular values
 * σ₁ ≥ σ₂, and level 1 where level 0's border is too narrow (ewa.c).
 * Since σ₂² ≤ σ₁σ₂ = |det J| and σ₁² ≤ ‖J‖², b² ≤ max(|det J|,
 * ‖J‖² / 16²): a bound within an octave of b for any J, so the levels
 * it builds are the ones read and at most one or two more, each a
 * quarter of the one before. */
static int ewa_levels_read(int n, const double (*J)[2][2], const unsigned char *ok)
{
    double b2 = 0;
    for (int i = 0; i < n; i++) {
        double a = J[i][0][0], b = J[i][0][1], c = J[i][1][0], d = J[i][1][1];
        double F = a * a + b * b + c * c + d * d, D = fabs(a * d - b * c);
        double m = D > F * (1.0 / (WP__EWA_MAX_ECC * WP__EWA_MAX_ECC))
                       ? D
                       : F * (1.0 / (WP__EWA_MAX_ECC * WP__EWA_MAX_ECC));
        if (ok[i] && m > b2)
            b2 = m;
    }
    if (!(b2 < 1e300))
        return WP__EWA_MAX_LEVELS;
    double q = sqrt(b2) * 1.01 / WP__EWA_MINOR;
    int L = q >= 1 ? ilogb(q) : 0;
    return L + 1 > 1 ? L + 1 : 1;
}

/* Makes the levels up to L exist; false (the job failed, its error kept)
 * when one cannot be built. */
static bool ensure_levels(job *jb, int L)
{
    wp_error e = {0};
    if (wp__pyramid_ensure(jb->src, L, &e) == WP_OK)
        return true;
    pthread_mutex_lock(&jb->err_lock);
    if (!atomic_load(&jb->failed))
        jb->err = e;
    atomic_store(&jb->failed, 1);
    pthread_mutex_unlock(&jb->err_lock);
    return false;
}

/* Pixels whose mapping bends across them. EWA takes an output pixel's
 * preimage for the parallelogram J·[−½, ½]² of its centre's Jacobian.
 * Where J changes across the pixel by a fraction e of itself (near a
 * latlong's pole, e ≈ 1/ρ for a pixel ρ pixels from it), neighbouring
 * parallelograms overlap and leave gaps that the true preimages do not,
 * and the level is chosen for the centre's eccentricity: a small bright
 * source there gains or loses flux of the order of e² (a sun 1.3° from
 * the pole of a 4096 × 2048 latlong made a cube of 256: +4.6 %; tests:
 * test_ewa's pole_flux). Such a pixel is split into kx × ky sub-pixels,
 * k = ⌈e / BEND⌉ along each output axis (e along x from the row's
 * neighbours, along y from the next row's Jacobians), each traced through
 * both projections (its own position and Jacobian, J/k along the split
 * axes), filtered by EWA and weighted by its solid angle (the output
 * projection's |∂d/∂x × ∂d/∂y|); a pixel that reaches over a rim or a
 * seam of the output's layout keeps its centre's footprint. The error falls
 * as (e / k)² and the cost is bounded: k ≤ BEND_MAX, and around a pole
 * the sub-pixels' count grows with the logarithm of the image's size.
 * Only minifying footprints (σ₁ > BEND_MINIFY texels) are split; at 1:1
 * and in magnification the parallelogram is a texel or two wide. */
#define BEND 0.03
#define BEND_MAX 24
#define BEND_MINIFY 2.0

/* The largest change between two Jacobians of one of B's columns (the
 * footprint's extent along an output axis) relative to that column: a
 * thin wedge's width changes by all of itself across a pixel while its
 * length, and so the whole of J, barely does. */
static double jac_change(const double A[2][2], const double B[2][2])
{
    double e = 0;
    for (int c = 0; c < 2; c++) {
        double dx = A[0][c] - B[0][c], dy = A[1][c] - B[1][c];
        double b = B[0][c] * B[0][c] + B[1][c] * B[1][c];
        double r = (dx * dx + dy * dy) / (b > 1e-300 ? b : 1e-300);
        e = r > e ? r : e;
    }
    return sqrt(e);
}

/* Whether sample k of trace a continues sample i of trace t one output
 * pixel along axis ax: the same input plane, its direction within twice
 * the step the Jacobian gives, its input position within four times
 * (and four texels; a bend near a pole moves it by more than the step):
 * a seam between a layout's pieces, on either side, is not a bend. */
static bool continues(const trace *t, int i, const trace *a, int k, int ax)
{
    if (!a->ok[k] || a->pl[k] != t->pl[i])
        return false;
    double dd = 0, st = 0;
    const double *d0[3] = {t->dx, t->dy, t->dz}, *d1[3] = {a->dx, a->dy, a->dz};
    for (int c = 0; c < 3; c++) {
        double e = d1[c][k] - d0[c][i], j = t->jt[ax][c][i];
        dd += e * e, st += j * j;
    }
    double px = a->sx[k] - t->sx[i], py = a->sy[k] - t->sy[i];
    double jx = t->J[i][0][ax], jy = t->J[i][1][ax];
    double lim = 4 * sqrt(jx * jx + jy * jy) + 4;
    return dd <= 4 * st && px * px + py * py <= lim * lim;
}

/* How many sub-pixels along x and y pixel i of the row in t needs (1, 1:
 * none); t2 holds the next row's footprints, or has2 is false. */
static void bend_split(const trace *t, const trace *t2, bool has2, int i, int n, int *kx,
                       int *ky)
{
    *kx = *ky = 1;
    const double(*J)[2] = t->J[i];
    double F = J[0][0] * J[0][0] + J[0][1] * J[0][1] + J[1][0] * J[1][0] +
               J[1][1] * J[1][1];
    if (!t->ok[i] || !(F > BEND_MINIFY * BEND_MINIFY) || !(F < 1e300))
        return;
    double ex = 0, ey = 0;
    for (int k = i - 1; k <= i + 1; k += 2)
        if (k >= 0 && k < n && continues(t, i, t, k, 0))
            ex = fmax(ex, jac_change(t->J[k], J));
    if (has2 && continues(t, i, t2, i, 1))
        ey = jac_change(t2->J[i], J);
    int a = (int)ceil(ex * (1 / BEND)), b = (int)ceil(ey * (1 / BEND));
    *kx = a < 1 ? 1 : (a > BEND_MAX ? BEND_MAX : a);
    *ky = b < 1 ? 1 : (b > BEND_MAX ? BEND_MAX : b);
}

/* Pixel (x, y) (its centre) of the output's plane as kx × ky sub-pixels
 * (see BEND), into out; scratch s. */
static void bend_pixel(job *jb, trace *s, const trace *t, int ti, int plane, double x,
                       double y, int kx, int ky, float *out)
{
    /* A sub-pixel whose direction is off the one the centre's Jacobian
     * predicts (by a twentieth of the pixel's reach: the output
     * projections are smooth within a piece to far better) lies on
     * another piece of the output's layout or across a fold; one without
     * a direction or input position lies beyond a rim. A pixel with
     * either keeps the centre's footprint, as every pixel did before. */
    double c0[3] = {t->dx[ti], t->dy[ti], t->dz[ti]}, reach = 0;
    for (int a = 0; a < 2; a++)
        reach += sqrt(t->jt[a][0][ti] * t->jt[a][0][ti] + t->jt[a][1][ti] * t->jt[a][1][ti] +
                      t->jt[a][2][ti] * t->jt[a][2][ti]);
    reach *= 0.05;
    const wp_source *src = jb->src;
    int ch = src->channels;
    float val[BEND_MAX * WP_MAX_CHANNELS];
    double acc[WP_MAX_CHANNELS] = {0}, wsum = 0;
    for (int j = 0; j < ky; j++) {
        footprints_step(&src->view, jb->dst, rotation_of(jb), s, plane,
                        x - 0.5 + 0.5 / kx, 1.0 / kx, y - 0.5 + (j + 0.5) / ky, kx);
        for (int i = 0; i < kx; i++)
            for (int r = 0; r < 2; r++)
                s->J[i][r][0] *= 1.0 / kx, s->J[i][r][1] *= 1.0 / ky;
        wp__ewa_row(src, kx, s->pl, s->sx, s->sy, (const double(*)[2][2])s->J, s->ok, val,
                    ch);
        for (int i = 0; i < kx; i++) {
            double a[3];
            for (int c = 0; c < 3; c++) {
                int c1 = (c + 1) % 3, c2 = (c + 2) % 3;
                a[c] = s->jt[0][c1][i] * s->jt[1][c2][i] - s->jt[0][c2][i] * s->jt[1][c1][i];
            }
            double w = sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
            double ox = (i + 0.5) / kx - 0.5, oy = (j + 0.5) / ky - 0.5, off = 0;
            const double *d[3] = {s->dx, s->dy, s->dz};
            for (int c = 0; c < 3; c++) {
                double e = d[c][i] - c0[c] - t->jt[0][c][ti] * ox - t->jt[1][c][ti] * oy;
                off += e * e;
            }
            if (!s->ok[i] || !(w < 1e300) || off > reach * reach)
                return; /* the centre's value stays */
            wsum += w;
            for (int c = 0; c < ch; c++)
                acc[c] += w * val[i * ch + c];
        }
    }
    if (!(wsum > 0))
        return; /* the centre's value stays */
    for (int c = 0; c < ch; c++)
        out[c] = (float)(acc[c] / wsum);
}

/* The row's bent pixels (see BEND) refiltered; the others keep EWA's
 * values. */
static void bend_row(job *jb, const trace *t, int plane, double x0, double y, int n,
                     float *out, ptrdiff_t ostep)
{
    double F = 0;
    for (int i = 0; i < n; i++)
        if (t->ok[i]) {
            const double(*J)[2] = t->J[i];
            F = fmax(F, J[0][0] * J[0][0] + J[0][1] * J[0][1] + J[1][0] * J[1][0] +
                            J[1][1] * J[1][1]);
        }
    if (!(F > BEND_MINIFY * BEND_MINIFY))
        return;
    trace *t2 = malloc(sizeof *t2);
    if (!t2)
        return; /* unrefined: EWA's values stay */
    /* The next row's Jacobians (the last row: the one before). */
    double y2 = y + 1 < jb->dst->height ? y + 1 : y - 1;
    footprints(&jb->src->view, jb->dst, rotation_of(jb), t2, plane, x0, y2, n);
    bool has2 = y2 > 0;
    int kx[EWA_TRACE], ky[EWA_TRACE];
    for (int i = 0; i < n; i++)
        bend_split(t, t2, has2, i, n, &kx[i], &ky[i]);
    for (int i = 0; i < n; i++)
        if (kx[i] > 1 || ky[i] > 1)
            bend_pixel(jb, t2, t, i, plane, x0 + i, y, kx[i], ky[i],
                       out + (ptrdiff_t)i * ostep);
    free(t2);
}

static void do_row_ewa(job *jb, trace *t, int plane, int y)
{
    const wp_source *src = jb->src;
    int w = jb->dst->width;
    const wp__out_map *m = &jb->map[plane];
    float *row = m->base + (ptrdiff_t)y * m->dy;
    for (int x0 = 0; x0 < w; x0 += EWA_TRACE) {
        int n = w - x0 < EWA_TRACE ? w - x0 : EWA_TRACE;
        float *out = row + (ptrdiff_t)x0 * m->dx;
        if (src->fn) {
            trace_dirs(jb->dst, rotation_of(jb), t, plane, x0 + 0.5, 1.0, y + 0.5, n,
                       false);
            trace_fn(src, t, n, out, m->dx);
            continue;
        }
        footprints(&src->view, jb->dst, rotation_of(jb), t, plane, x0 + 0.5, y + 0.5, n);
        const wp__pyramid *pyr = src->pyramid;
        if (pyr && wp__pyramid_built(src) < pyr->levels &&
            !ensure_levels(jb, ewa_levels_read(n, (const double(*)[2][2])t->J, t->ok)))
            return;
        wp__ewa_row(src, n, t->pl, t->sx, t->sy, (const double(*)[2][2])t->J, t->ok,
                    out, m->dx);
        bend_row(jb, t, plane, x0 + 0.5, y + 0.5, n, out, m->dx);
    }
}

static void do_row(job *jb, trace *t, int plane, int y)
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
        if (r0 >= jb->total_rows || atomic_load(&jb->failed))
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
    atomic_init(&jb.failed, 0);
    pthread_mutex_init(&jb.err_lock, NULL);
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
    pthread_mutex_destroy(&jb.err_lock);
    if (atomic_load(&jb.failed)) {
        if (err)
            *err = jb.err;
        return jb.err.status ? jb.err.status : WP_ERR_INTERNAL;
    }
    return WP_OK;
}

/* Single samples, outside the engine: by filter at a position, by a
 * direction with its derivatives, by a cone. */
void wp_source_sample(const wp_source *src, wp_filter filter, int plane,
                      double x, double y, const double J[2][2], float *out)
{
    const wp_plane *p = &src->vplane[plane];
    switch (filter) {
    case WP_FILTER_NEAREST:
        wp__filter_nearest(p, x, y, out);
        break;
    case WP_FILTER_BICUBIC:
        wp__filter_bicubic(p, x, y, out);
        break;
    case WP_FILTER_EWA:
        /* Any level may be read: a lazy pyramid is completed (bilinear
         * where it cannot be). */
        if (wp__pyramid_ensure(src, WP__EWA_MAX_LEVELS, NULL) == WP_OK)
            wp__filter_ewa(src, plane, x, y, J, out);
        else
            wp__filter_bilinear(p, x, y, out);
        break;
    case WP_FILTER_BILINEAR:
    case WP_FILTER_SUPERSAMPLE:
        wp__filter_bilinear(p, x, y, out);
        break;
    default:
        if (wp__kernel_of(filter))
            wp__filter_kernel(p, wp__kernel_of(filter), x, y, out);
        else
            wp__filter_bilinear(p, x, y, out);
        break;
    }
}

bool wp_source_sample_footprint(const wp_source *src, wp_filter filter,
                                const double dir[3], const double du[3],
                                const double dv[3], float *out)
{
    if (src->fn) {
        src->fn(src->fn_user, dir, out);
        return true;
    }
    int pl;
    double x, y, Jf[2][3];
    if (!wp_proj_from_dir(&src->view, dir, &pl, &x, &y, Jf)) {
        memset(out, 0, sizeof(float) * (size_t)src->channels);
        return false;
    }
    /* du, dv are derivatives of the unit direction; Jf is for dir as
     * given, and scales as 1/|dir|. */
    double n = sqrt(dir[0] * dir[0] + dir[1] * dir[1] + dir[2] * dir[2]);
    double J[2][2];
    for (int i = 0; i < 2; i++) {
        J[i][0] = n * (Jf[i][0] * du[0] + Jf[i][1] * du[1] + Jf[i][2] * du[2]);
        J[i][1] = n * (Jf[i][0] * dv[0] + Jf[i][1] * dv[1] + Jf[i][2] * dv[2]);
    }
    wp_source_sample(src, filter, pl, x, y, (const double(*)[2])J, out);
    return true;
}

bool wp_source_sample_cone(const wp_source *src, wp_filter filter,
                           const double dir[3], double half_angle, float *out)
{
    double n = sqrt(dir[0] * dir[0] + dir[1] * dir[1] + dir[2] * dir[2]);
    double d[3] = {dir[0] / n, dir[1] / n, dir[2] / n};
    /* A unit tangent: d × the axis least aligned with d. */
    double ax[3] = {0, 0, 0};
    double a0 = fabs(d[0]), a1 = fabs(d[1]), a2 = fabs(d[2]);
    ax[a0 <= a1 && a0 <= a2 ? 0 : (a1 <= a2 ? 1 : 2)] = 1;
    double t1[3] = {d[1] * ax[2] - d[2] * ax[1], d[2] * ax[0] - d[0] * ax[2],
                    d[0] * ax[1] - d[1] * ax[0]};
    double l = sqrt(t1[0] * t1[0] + t1[1] * t1[1] + t1[2] * t1[2]);
    /* A footprint of pixel derivatives du, dv gets the covariance of the
     * pixel's box, |du|²/12; σ = tan(θ)/2 asks for |du| = √3·tan θ. */
    double r = sqrt(3.0) * tan(fmin(fmax(half_angle, 0.0), 85.0 * M_PI / 180.0));
    for (int i = 0; i < 3; i++)
        t1[i] /= l;
    double t2[3] = {d[1] * t1[2] - d[2] * t1[1], d[2] * t1[0] - d[0] * t1[2],
                    d[0] * t1[1] - d[1] * t1[0]};
    double du[3], dv[3];
    for (int i = 0; i < 3; i++) {
        du[i] = r * t1[i];
        dv[i] = r * t2[i];
    }
    return wp_source_sample_footprint(src, filter, d, du, dv, out);
}
