/* prefilter.c — prefiltered cube pyramids (see wp_prefilter.h).
 *
 * Each lobe level is rendered by the one engine from a function source
 * whose value at a direction is the lobe's integral there, from a tree
 * walk over the work cube's mip-map quadtree (below): the engine supplies
 * the threads (a fixed split of the output, so any thread count gives the
 * same result) and the cube geometry; the walk knows nothing of faces
 * beyond its own quadtree. Level 0 of ggx (a mirror) is the plain EWA
 * resampling, as for box.
 */
#include "wp_prefilter.h"
#include "wp_envmap.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static const char *const names[] = {"box", "phong", "ggx", "charlie"};

int wp_prefilter_parse(const char *name)
{
    for (int i = 0; i < 4; i++)
        if (!strcmp(name, names[i]))
            return i;
    return -1;
}

const char *wp_prefilter_name(wp_prefilter_kind k)
{
    return (unsigned)k < 4 ? names[k] : "?";
}

void wp_prefilter_options_init(wp_prefilter_options *opt)
{
    memset(opt, 0, sizeof *opt);
    opt->kind = WP_PREFILTER_GGX;
    opt->face = 256;
    wp_rotation_identity(opt->rotation);
}

int wp_prefilter_level_count(int face)
{
    if (face < 1 || (face & (face - 1)))
        return 0;
    int n = 1;
    while (face > 1) {
        face /= 2;
        n++;
    }
    return n;
}

wp_lobe wp_prefilter_lobe(wp_prefilter_kind kind, int level, int levels, int face)
{
    wp_lobe lobe;
    if (kind == WP_PREFILTER_PHONG) {
        double n = ldexp(face, -level);
        lobe.kind = WP_LOBE_PHONG;
        lobe.param = n * n;
    } else {
        lobe.kind = kind == WP_PREFILTER_CHARLIE ? WP_LOBE_CHARLIE : WP_LOBE_GGX;
        lobe.param = levels > 1 ? (double)level / (levels - 1) : 0;
        if (kind == WP_PREFILTER_CHARLIE && lobe.param < 0.1) /* α ≥ 0.01 (wp_convolve.h) */
            lobe.param = 0.1;
    }
    return lobe;
}

/* The lobe integral as a tree walk (Barnes & Hut's, on the cube's own
 * mip-map quadtree). Every node, a texel of some level of the work cube,
 * stores its solid angle Ω, its solid-angle centroid g, its radiance ΣLΩ
 * per channel and the centroid l of that radiance (weighted by the sum of
 * |channels|). A node far from the axis compared with its size, or small
 * compared with the lobe, contributes w(a·l)·ΣLΩ to the integral and
 * w(a·g)·Ω to the normaliser; otherwise its four children are visited. Evaluating
 * at the radiance's centroid makes a small bright source (a sun inside a
 * coarse node) exact to first order; the normaliser's centroid keeps a
 * constant constant. */
enum { MAX_LEVELS = 16 };

/* A node opens while K_NEAR·ρ exceeds its angle from the axis, and only
 * while K_WIDE·ρ exceeds the lobe's width (ρ: the level's texel radius;
 * twice K_WIDE for lobes wider than a radian). */
#define K_NEAR 3.0
#define K_WIDE 4.0

typedef struct node {
    float g[3], omega, l[3], pad;
} node;

typedef struct lobe_tree {
    int top, channels; /* levels 0 (1-pixel faces) … top (the work cube) */
    node *n[MAX_LEVELS];
    float *mass[MAX_LEVELS];
    double cos_open[MAX_LEVELS], sin_rho[MAX_LEVELS], rho[MAX_LEVELS];
    /* per lobe */
    wp_lobe lobe;
    double a2;
    int leaf;    /* the finest level visited */
    int horizon; /* nodes across the horizon open down to this level */
} lobe_tree;

static void tree_destroy(lobe_tree *t)
{
    for (int s = 0; s < MAX_LEVELS; s++) {
        free(t->n[s]);
        free(t->mass[s]);
    }
}

static wp_status tree_build(lobe_tree *t, wp_image *const faces[6], wp_error *err)
{
    const int F = faces[0]->width, C = faces[0]->channels;
    memset(t, 0, sizeof *t);
    t->channels = C;
    t->top = wp_prefilter_level_count(F) - 1;
    for (int s = 0; s <= t->top; s++) {
        size_t M = (size_t)1 << s, count = 6 * M * M;
        t->n[s] = malloc(count * sizeof(node));
        t->mass[s] = malloc(count * (size_t)C * sizeof(float));
        if (!t->n[s] || !t->mass[s]) {
            tree_destroy(t);
            return wp_error_set(err, WP_ERR_INTERNAL, "out of memory");
        }
        t->rho[s] = atan(M_SQRT2 / (double)M);
        t->sin_rho[s] = sin(t->rho[s]);
        t->cos_open[s] = K_NEAR * t->rho[s] >= M_PI ? -2 : cos(K_NEAR * t->rho[s]);
    }
    /* Unnormalised sums first (g = ΣΩd, l = Σmd), normalised at the end. */
    wp_proj cube;
    wp_status st = wp_proj_init(&cube, &wp_proj_cube, F, F, err);
    double *dir = malloc(sizeof(double) * 4 * (size_t)F);
    if (st != WP_OK || !dir) {
        free(dir);
        tree_destroy(t);
        return st != WP_OK ? st : wp_error_set(err, WP_ERR_INTERNAL, "out of memory");
    }
    double *om = dir + 3 * (size_t)F;
    for (int f = 0; f < 6; f++)
        for (int y = 0; y < F; y++) {
            wp_texel_row(&cube, f, y, dir, om);
            for (int x = 0; x < F; x++) {
                size_t i = ((size_t)f * F + y) * F + x;
                node *nd = &t->n[t->top][i];
                const float *v = wp_image_pixel(faces[f], x, y);
                float *ms = t->mass[t->top] + i * C;
                double m = 0;
                for (int c = 0; c < C; c++) {
                    ms[c] = (float)(v[c] * om[x]);
                    m += fabs(v[c]);
                }
                m *= om[x];
                for (int k = 0; k < 3; k++) {
                    nd->g[k] = (float)(om[x] * dir[3 * x + k]);
                    nd->l[k] = (float)(m * dir[3 * x + k]);
                }
                nd->omega = (float)om[x];
                nd->pad = 0;
            }
        }
    free(dir);
    for (int s = t->top - 1; s >= 0; s--) {
        const size_t M = (size_t)1 << s;
        for (size_t f = 0; f < 6; f++)
            for (size_t y = 0; y < M; y++)
                for (size_t x = 0; x < M; x++) {
                    size_t i = (f * M + y) * M + x;
                    node *nd = &t->n[s][i];
                    float *ms = t->mass[s] + i * C;
                    memset(nd, 0, sizeof *nd);
                    memset(ms, 0, sizeof(float) * C);
                    for (size_t q = 0; q < 4; q++) {
                        size_t j = (f * 2 * M + 2 * y + q / 2) * 2 * M + 2 * x + q % 2;
                        const node *ch = &t->n[s + 1][j];
                        for (int k = 0; k < 3; k++) {
                            nd->g[k] += ch->g[k];
                            nd->l[k] += ch->l[k];
                        }
                        nd->omega += ch->omega;
                        for (int c = 0; c < C; c++)
                            ms[c] += t->mass[s + 1][j * C + c];
                    }
                }
    }
    for (int s = 0; s <= t->top; s++) {
        size_t count = 6 * ((size_t)1 << s) * ((size_t)1 << s);
        for (size_t i = 0; i < count; i++) {
            node *nd = &t->n[s][i];
            double lg = sqrt((double)nd->g[0] * nd->g[0] + (double)nd->g[1] * nd->g[1] +
                             (double)nd->g[2] * nd->g[2]);
            double ll = sqrt((double)nd->l[0] * nd->l[0] + (double)nd->l[1] * nd->l[1] +
                             (double)nd->l[2] * nd->l[2]);
            for (int k = 0; k < 3; k++) {
                nd->g[k] = lg > 0 ? (float)(nd->g[k] / lg) : 0;
                nd->l[k] = ll > 1e-30 ? (float)(nd->l[k] / ll) : nd->g[k];
            }
        }
    }
    return WP_OK;
}

static void tree_set_lobe(lobe_tree *t, const wp_lobe *lobe)
{
    t->lobe = *lobe;
    double r = lobe->param < 0 ? 0 : lobe->param > 1 ? 1 : lobe->param;
    t->a2 = r * r * r * r;
    double width = wp_lobe_width(lobe);
    t->leaf = 0;
    /* Wide lobes need finer texels against their width: their weight
     * bends over the whole hemisphere (measured: level 6 of 9, worst error
     * 1.8% with 4, 1.1% with 8). */
    const double k = width > 1 ? 2 * K_WIDE : K_WIDE;
    while (t->leaf < t->top && k * t->rho[t->leaf] > width)
        t->leaf++;
    /* A wide lobe still weighs the horizon, where the weight has a kink
     * (max(0, c)): nodes across it are refined three levels further. */
    t->horizon = width > 1 ? (t->leaf + 3 < t->top ? t->leaf + 3 : t->top) : 0;
}

/* The lobe's weight up to a constant factor (which the normaliser
 * removes). */
static inline double weight(const lobe_tree *t, double c)
{
    if (c <= 0)
        return 0;
    if (t->lobe.kind == WP_LOBE_PHONG)
        return t->lobe.param <= 0 ? 1 : pow(c > 1 ? 1 : c, t->lobe.param);
    if (t->lobe.kind == WP_LOBE_CHARLIE)
        return wp_lobe_weight(&t->lobe, c);
    double q = (1 + c) / 2 * (t->a2 - 1) + 1;
    return c / (q * q);
}

typedef struct item {
    int s, f, x, y;
} item;

static void tree_eval(const void *user, const double d[3], float *out)
{
    const lobe_tree *t = user;
    const int C = t->channels;
    double len = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    const double a[3] = {d[0] / len, d[1] / len, d[2] / len};
    double acc[WP_MAX_CHANNELS] = {0}, wsum = 0;
    item stack[6 + 3 * MAX_LEVELS + 4];
    struct nearest {
        double c;
        int s;
        size_t i;
    } near = {-2, 0, 0};
    int sp = 0;
    for (int f = 5; f >= 0; f--)
        stack[sp++] = (item){0, f, 0, 0};
    while (sp > 0) {
        item it = stack[--sp];
        const size_t M = (size_t)1 << it.s, i = ((size_t)it.f * M + it.y) * M + it.x;
        const node *nd = &t->n[it.s][i];
        double c = a[0] * nd->g[0] + a[1] * nd->g[1] + a[2] * nd->g[2];
        if (c < -t->sin_rho[it.s])
            continue; /* wholly behind: no weight */
        if ((it.s < t->leaf && c > t->cos_open[it.s]) ||
            (it.s < t->horizon && c < t->sin_rho[it.s])) {
            for (int q = 3; q >= 0; q--)
                stack[sp++] = (item){it.s + 1, it.f, 2 * it.x + q % 2, 2 * it.y + q / 2};
            continue;
        }
        if (c > near.c)
            near = (struct nearest){c, it.s, i};
        double wg = weight(t, c);
        wsum += wg * nd->omega;
        /* (a texel of the work cube is its own centroid) */
        double wl = it.s == t->top
                        ? wg
                        : weight(t, a[0] * nd->l[0] + a[1] * nd->l[1] + a[2] * nd->l[2]);
        if (wl != 0) {
            const float *ms = t->mass[it.s] + i * C;
            for (int k = 0; k < C; k++)
                acc[k] += wl * ms[k];
        }
    }
    if (!(wsum > 0)) { /* a lobe far narrower than the texels: the nearest */
        const float *ms = t->mass[near.s] + near.i * C;
        const float om = t->n[near.s][near.i].omega;
        for (int k = 0; k < C; k++)
            out[k] = om > 0 ? ms[k] / om : 0;
        return;
    }
    for (int k = 0; k < C; k++)
        out[k] = (float)(acc[k] / wsum);
}

static void box_reduce(const wp_image *a, wp_image *b)
{
    const int C = a->channels;
    for (int y = 0; y < b->height; y++)
        for (int x = 0; x < b->width; x++) {
            float *o = wp_image_pixel(b, x, y);
            const float *p0 = wp_image_pixel(a, 2 * x, 2 * y);
            const float *p1 = wp_image_pixel(a, 2 * x, 2 * y + 1);
            for (int c = 0; c < C; c++)
                o[c] = 0.25f * (p0[c] + p0[c + C] + p1[c] + p1[c + C]);
        }
}

wp_status wp_prefilter_cube(wp_source *src, const wp_prefilter_options *opt,
                            wp_image **out, int *levels, wp_error *err)
{
    int all = wp_prefilter_level_count(opt->face);
    if (!all)
        return wp_error_set(err, WP_ERR_USAGE,
                            "a prefiltered cube's face must be a power of two (got %d)",
                            opt->face);
    int n = opt->levels > 0 && opt->levels < all ? opt->levels : all;
    *levels = 0;
    wp_status s = src->fn ? WP_OK : wp_source_build_pyramid(src, err);
    wp_resample_options ro;
    wp_resample_options_init(&ro);
    ro.threads = opt->threads;
    memcpy(ro.rotation, opt->rotation, sizeof ro.rotation);
    double done = 0, total = 0;
    for (int L = 0; L < n; L++)
        total += ldexp(1, -2 * L);
    /* The lobes' work cube: the input's area means at level 0's face, in
     * the input's frame (the engine rotates the lookups). */
    lobe_tree tree;
    bool have_tree = false;
    wp_image *work[6] = {0};
    for (int L = 0; L < n && s == WP_OK; L++) {
        int face = opt->face >> L;
        for (int f = 0; f < 6 && s == WP_OK; f++)
            s = wp_image_create(&out[L * 6 + f], face, face, src->channels, err);
        if (s != WP_OK)
            break;
        *levels = L + 1;
        wp_proj cube;
        s = wp_proj_init(&cube, &wp_proj_cube, face, face, err);
        if (s != WP_OK)
            break;
        if (opt->kind == WP_PREFILTER_BOX && L > 0) {
            for (int f = 0; f < 6; f++)
                box_reduce(out[(L - 1) * 6 + f], out[L * 6 + f]);
        } else if (L == 0 && (opt->kind == WP_PREFILTER_GGX || opt->kind == WP_PREFILTER_BOX)) {
            ro.filter = src->fn ? WP_FILTER_SUPERSAMPLE : WP_FILTER_EWA;
            s = wp_resample(src, &cube, &out[0], &ro, err);
        } else {
            if (!have_tree) {
                /* Twice level 0's face when the input has the detail. */
                int natural = 0, h, wf = opt->face;
                if (!src->fn)
                    wp_envmap_default_size(src, &wp_proj_cube, 0, &natural, &h);
                if (natural >= 2 * wf)
                    wf *= 2;
                s = wp_cube_area_mean(src, wf, opt->threads, work, err);
                if (s == WP_OK)
                    s = tree_build(&tree, work, err);
                for (int f = 0; f < 6; f++) {
                    wp_image_destroy(work[f]);
                    work[f] = NULL;
                }
                if (s != WP_OK)
                    break;
                have_tree = true;
            }
            wp_lobe lobe = wp_prefilter_lobe(opt->kind, L, all, opt->face);
            tree_set_lobe(&tree, &lobe);
            wp_source *fn = NULL;
            s = wp_source_create_fn(&fn, src->channels, tree_eval, &tree, err);
            ro.filter = WP_FILTER_BILINEAR;
            if (s == WP_OK)
                s = wp_resample(fn, &cube, &out[L * 6], &ro, err);
            wp_source_destroy(fn);
        }
        done += ldexp(1, -2 * L);
        if (opt->progress)
            opt->progress(opt->progress_user, done / total);
    }
    if (have_tree)
        tree_destroy(&tree);
    if (s != WP_OK) {
        for (int i = 0; i < *levels * 6; i++) {
            wp_image_destroy(out[i]);
            out[i] = NULL;
        }
        *levels = 0;
    }
    return s;
}
