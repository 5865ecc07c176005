/* identify.c — what an image holds, decided once for every tool (see
 * wp_envmap.h, wp_envmap_identify_image).
 *
 * The caller's names come first, then the file's metadata ("envmap",
 * "worldproj:*"), then the pixels. From the proportions alone an image
 * allows a few interpretations; each is scored by the image's own
 * continuity across the seams it implies, and the best is taken only when
 * it is good in itself and clearly better than the next. Otherwise the
 * step fails with every candidate and the options that pick it, so that no
 * tool reads a file as something it is not.
 *
 * Cubes. A strip or grid of six cells is tried in each common face order
 * (v360's rludfb, OpenEXR's lrudfb, front-right-back-left-up-down); a 4:3
 * or 3:4 grid in every net of a ring of four side faces with the up and
 * down faces above and below any of them (the crosses and the tees). For
 * each placement the faces' quarter turns are not guessed but solved: the
 * score of a layout is Σ cross / Σ within over the twelve cube edges
 * (wp__layout_edge), and each edge depends only on the turns of its two
 * faces, so the 16 turn pairs of each edge are measured once and the 4096
 * turn vectors summed from that table. A placement that leaves a cell
 * empty while that cell holds more than half the mean detail of the cells
 * it uses is dropped. Where nothing varies (a uniform image, faces of one
 * pixel) nothing is solved: the built-in layouts of that shape are
 * offered.
 *
 * Panoramas (2:1) are judged by their wrap-around seam: the left and right
 * columns are neighbours on the sphere (one uniform there is taken too:
 * the shape, not the content, is what says latlong). Latitude-longitude
 * and equal-area maps have the same shape and seam; latlong is taken, and
 * said to be a convention (--from equalarea names the other).
 *
 * Squares. A disc on a dark surround (corners outside the inscribed
 * circle dark against the disc) is a whole-sphere disc when its rim is
 * one direction (nearly uniform: the angular map and the mirror ball,
 * which the content cannot tell apart, so both are listed) and a 180°
 * fisheye otherwise. A square without one is a half cube if the seams
 * between its folded-out walls join, and join clearly better than the
 * same seams paired the wrong way round.
 */
#include "wp_envmap.h"
#include "wp_fisheye.h"
#include "proj/layout.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

/* A candidate is taken when its score is at most ACCEPT and the next one's
 * is at least MARGIN times its own. Measured (tests/test_identify.c): a
 * right layout scores 0.4 to 1.8 on photographs and direction images, 4.2
 * on Hazelden's rendered layouts (their faces meet with a small
 * misregistration); a wrong face order or turn scores 9 and more. */
#define ACCEPT 6.0
#define MARGIN 2.0
#define LISTED 4 /* candidates a refusal lists */
#define EDGE_SAMPLES 512

static const char face_letter[] = "lrudfb"; /* indexed by face */

/* Edge sums already measured: the tees of one grid share most of their
 * edges (the ring's, and each placement of the up and down faces), so
 * each pair of oriented cells is read from the image once. */
typedef struct edge_memo {
    wp_layout_cell a, b;
    double cross, within;
} edge_memo;

typedef struct memo {
    edge_memo *m;
    int count, size;
} memo;

static bool same_cell(const wp_layout_cell *a, const wp_layout_cell *b)
{
    return a->face == b->face && a->col == b->col && a->row == b->row &&
           !memcmp(a->U, b->U, 3) && !memcmp(a->V, b->V, 3);
}

static void edge_sums(const wp_image *img, int n, const wp_layout_cell *a,
                      const wp_layout_cell *b, memo *cache, double *cross,
                      double *within)
{
    for (int i = 0; i < cache->count; i++) {
        const edge_memo *e = &cache->m[i];
        if (same_cell(&e->a, a) && same_cell(&e->b, b)) {
            *cross = e->cross;
            *within = e->within;
            return;
        }
    }
    *cross = *within = 0;
    wp__layout_edge(img, n, a, b, EDGE_SAMPLES, cross, within);
    if (cache->count < cache->size)
        cache->m[cache->count++] = (edge_memo){*a, *b, *cross, *within};
}

typedef struct placement {
    int cols, rows;
    int cell[6]; /* cell index (row · cols + col) of each face */
} placement;

static void add(wp_envmap_identity *id, const wp_proj_class *cls,
                const wp_layout *L, double score)
{
    if (id->count >= WP_IDENTIFY_MAX)
        return;
    wp_envmap_candidate *c = &id->cand[id->count++];
    memset(c, 0, sizeof *c);
    c->kind.cls = cls;
    if (L)
        c->kind.layout = *L;
    c->score = score;
    wp_envmap_describe(&c->kind, c->name, sizeof c->name, c->option,
                       sizeof c->option);
}

/* A built-in layout with the same cells, so that a solved layout is
 * reported by its name ("vcross", not a face order). */
static void canonical(wp_layout *L)
{
    for (const wp_layout *const *all = wp_layout_all(); *all; all++) {
        const wp_layout *B = *all;
        if (B->separate || B->cols != L->cols || B->rows != L->rows)
            continue;
        bool same = true;
        for (int f = 0; f < 6 && same; f++)
            same = B->cell[f].col == L->cell[f].col &&
                   B->cell[f].row == L->cell[f].row &&
                   memcmp(B->cell[f].U, L->cell[f].U, 3) == 0 &&
                   memcmp(B->cell[f].V, L->cell[f].V, 3) == 0;
        if (same) {
            *L = *B;
            return;
        }
    }
}

/* Detail inside cell (col, row): the mean neighbour difference over a
 * sparse grid of its pixels. */
static double cell_detail(const wp_image *img, int n, int col, int row)
{
    double within = 0;
    int step = n > 32 ? n / 32 : 1, count = 0;
    for (int y = step / 2; y + 1 < n; y += step)
        for (int x = step / 2; x + 1 < n; x += step) {
            const float *p = wp_image_pixel(img, col * n + x, row * n + y);
            const float *q = wp_image_pixel(img, col * n + x + 1, row * n + y);
            const float *r = wp_image_pixel(img, col * n + x, row * n + y + 1);
            for (int ch = 0; ch < img->channels && ch < 3; ch++)
                if (ch != img->alpha)
                    within += fabs(p[ch] - q[ch]) + fabs(p[ch] - r[ch]);
            count++;
        }
    return count ? within / count : 0;
}

/* Places the faces as p says, solves their quarter turns (see the opening
 * comment) and returns the score of the best, with its layout in *L. */
static double solve(const wp_image *img, const placement *p, memo *cache,
                    wp_layout *L)
{
    const wp_layout *v360 = wp_layout_find("6x1");
    int n = img->width / p->cols;
    wp_layout_cell base[6];
    for (int f = 0; f < 6; f++) {
        base[f] = v360->cell[f];
        base[f].col = p->cell[f] % p->cols;
        base[f].row = p->cell[f] / p->cols;
    }
    int ef[12], eg[12], ne = 0;
    double cross[12][4][4], within[12][4][4];
    for (int f = 0; f < 6; f++)
        for (int g = f + 1; g < 6; g++)
            if (f / 2 != g / 2) {
                ef[ne] = f;
                eg[ne] = g;
                wp_layout_cell a = base[f];
                for (int ra = 0; ra < 4; ra++, wp__layout_turn(&a)) {
                    wp_layout_cell b = base[g];
                    for (int rb = 0; rb < 4; rb++, wp__layout_turn(&b)) {
                        edge_sums(img, n, &a, &b, cache, &cross[ne][ra][rb],
                                  &within[ne][ra][rb]);
                    }
                }
                ne++;
            }
    double best = NAN;
    int best_rot = 0;
    for (int code = 0; code < 4096; code++) {
        int r[6];
        for (int f = 0; f < 6; f++)
            r[f] = (code >> (2 * f)) & 3;
        double c = 0, w = 0;
        for (int e = 0; e < ne; e++) {
            c += cross[e][r[ef[e]]][r[eg[e]]];
            w += within[e][r[ef[e]]][r[eg[e]]];
        }
        double s = w > 0 ? c / w : c > 0 ? INFINITY : NAN;
        if (!isnan(s) && (isnan(best) || s < best)) {
            best = s;
            best_rot = code;
        }
    }
    memset(L, 0, sizeof *L);
    snprintf(L->name, sizeof L->name, "custom");
    L->cols = p->cols;
    L->rows = p->rows;
    for (int f = 0; f < 6; f++) {
        L->cell[f] = base[f];
        for (int k = 0; k < ((best_rot >> (2 * f)) & 3); k++)
            wp__layout_turn(&L->cell[f]);
    }
    canonical(L);
    return best;
}

static void try_order(const wp_image *img, int cols, int rows,
                      const char *order, memo *cache, wp_envmap_identity *id)
{
    placement p = {cols, rows, {0}};
    int used = 0;
    for (int i = 0; order[i]; i++) {
        const char *q = strchr(face_letter, order[i]);
        if (q && *q) {
            p.cell[q - face_letter] = i;
            used |= 1 << i;
        }
    }
    wp_layout L;
    double score = solve(img, &p, cache, &L);
    /* Nothing to solve the turns by: a built-in layout with these cells
     * is the likeliest reading, and the one to offer. */
    for (const wp_layout *const *all = wp_layout_all(); isnan(score) && *all; all++) {
        const wp_layout *B = *all;
        bool same = !B->separate && B->cols == cols && B->rows == rows;
        for (int f = 0; f < 6 && same; f++)
            same = B->cell[f].row * cols + B->cell[f].col == p.cell[f];
        if (same)
            L = *B;
    }
    /* A cell left empty must hold much less than the cells used hold on
     * average (Debevec's crosses carry a copyright notice in one). */
    if (cols * rows > 6 && !isnan(score)) {
        int n = img->width / cols;
        double mean_used = 0, most_empty = 0;
        for (int i = 0; i < cols * rows; i++) {
            double d = cell_detail(img, n, i % cols, i / cols);
            if (used & (1 << i))
                mean_used += d / 6;
            else
                most_empty = fmax(most_empty, d);
        }
        if (most_empty > 0.5 * mean_used)
            score = INFINITY;
    }
    add(id, &wp_proj_cube, &L, score);
}

static void cube_candidates(const wp_image *img, memo *cache,
                            wp_envmap_identity *id)
{
    long w = img->width, h = img->height;
    int cols = 0, rows = 0;
    if (h > 0 && w == 6 * h)
        cols = 6, rows = 1;
    else if (w > 0 && h == 6 * w)
        cols = 1, rows = 6;
    else if (h > 0 && 2 * w == 3 * h && w % 3 == 0)
        cols = 3, rows = 2;
    else if (w > 0 && 3 * w == 2 * h && w % 2 == 0)
        cols = 2, rows = 3;
    if (cols) {
        static const char *const orders[] = {"rludfb", "lrudfb", "frblud"};
        for (int i = 0; i < 3; i++)
            try_order(img, cols, rows, orders[i], cache, id);
        return;
    }
    /* 4:3 and 3:4: the ring of side faces in the middle row (left, front,
     * right, back) or column (up, front, down, back, as the vertical
     * cross holds them), the remaining two faces beside any of its cells. */
    char order[13];
    if (h > 0 && 3 * w == 4 * h && w % 4 == 0) {
        for (int up = 0; up < 4; up++)
            for (int down = 0; down < 4; down++) {
                memset(order, '.', 12);
                order[12] = '\0';
                memcpy(order + 4, "lfrb", 4);
                order[up] = 'u';
                order[8 + down] = 'd';
                try_order(img, 4, 3, order, cache, id);
            }
    } else if (w > 0 && 4 * w == 3 * h && w % 3 == 0) {
        for (int left = 0; left < 4; left++)
            for (int right = 0; right < 4; right++) {
                memset(order, '.', 12);
                order[12] = '\0';
                const char ring[] = "ufdb";
                for (int r = 0; r < 4; r++)
                    order[3 * r + 1] = ring[r];
                order[3 * left] = 'l';
                order[3 * right + 2] = 'r';
                try_order(img, 3, 4, order, cache, id);
            }
    }
}

/* The wrap-around seam of a 2:1 map: column 0 against column w − 1, as
 * neighbours, against each one's neighbour inside. */
static double wrap_score(const wp_image *img)
{
    double cross = 0, within = 0;
    int w = img->width;
    for (int y = 0; y < img->height && w > 2; y++) {
        const float *l = wp_image_pixel(img, 0, y), *l1 = wp_image_pixel(img, 1, y);
        const float *r = wp_image_pixel(img, w - 1, y), *r1 = wp_image_pixel(img, w - 2, y);
        for (int ch = 0; ch < img->channels && ch < 3; ch++) {
            if (ch == img->alpha)
                continue;
            double L = log1p(fabs(l[ch])), L1 = log1p(fabs(l1[ch]));
            double R = log1p(fabs(r[ch])), R1 = log1p(fabs(r1[ch]));
            cross += fabs(L - R);
            within += 0.5 * (fabs(L - L1) + fabs(R - R1));
        }
    }
    return within > 0 ? cross / within : cross > 0 ? INFINITY : NAN;
}

static double luma(const wp_image *img, int x, int y)
{
    const float *p = wp_image_pixel(img, x, y);
    double s = 0;
    int k = 0;
    for (int ch = 0; ch < img->channels && k < 3; ch++)
        if (ch != img->alpha) {
            s += log1p(fabs(p[ch]));
            k++;
        }
    return k ? s / k : 0;
}

/* Mean of |difference| between successive points of the ring of radius
 * r (in units of the inscribed circle's radius), against the mean value
 * inside the disc. */
static double ring_variation(const wp_image *img, double r)
{
    int m = 256;
    double c = img->width / 2.0, R = img->width / 2.0, sum = 0, prev = 0;
    for (int i = 0; i <= m; i++) {
        double a = 2 * M_PI * i / m;
        int x = (int)(c + r * R * cos(a)), y = (int)(c + r * R * sin(a));
        if (x < 0 || y < 0 || x >= img->width || y >= img->height)
            continue;
        double v = luma(img, x, y);
        if (i)
            sum += fabs(v - prev);
        prev = v;
    }
    return sum / m;
}

/* The half cube's folded-out walls meet across the corner squares: the
 * front wall's right side at row y is the right wall's top side at column
 * 2N − 1 − y (proj_halfcube.c), and so on by symmetry. */
static double halfcube_score(const wp_image *img, bool decoy)
{
    int w = img->width, q = w / 4;
    if (w % 4 || q < 2)
        return NAN;
    double cross = 0, within = 0;
    /* Only the outer half of each corner's seam: nearer the corner the
     * two sides are close in the image too, and any smooth picture would
     * join there. */
    for (int corner = 0; corner < 4; corner++)
        for (int y = 0; y < q / 2; y++) {
            /* Top-right corner, mirrored into the others. */
            /* The decoy pairs the same two sides the wrong way round. */
            int ax = 3 * q - 1, ay = y, bx = decoy ? w - q + y : w - 1 - y, by = q;
            int ax1 = ax - 1, by1 = by + 1;
            if (corner & 1) { /* left */
                ax = w - 1 - ax; bx = w - 1 - bx; ax1 = w - 1 - ax1;
            }
            if (corner & 2) { /* bottom */
                ay = w - 1 - ay; by = w - 1 - by; by1 = w - 1 - by1;
            }
            double A = luma(img, ax, ay), B = luma(img, bx, by);
            cross += fabs(A - B);
            within += 0.5 * (fabs(A - luma(img, ax1, ay)) +
                             fabs(B - luma(img, bx, by1)));
        }
    return within > 0 ? cross / within : cross > 0 ? INFINITY : NAN;
}

static void square_candidates(const wp_image *img, wp_envmap_identity *id,
                              char *why, size_t size)
{
    int w = img->width;
    double inside = 0, outside = 0;
    int ni = 0, no = 0, step = w > 128 ? w / 128 : 1;
    for (int y = step / 2; y < w; y += step)
        for (int x = step / 2; x < w; x += step) {
            double dx = (x + 0.5) / (w / 2.0) - 1, dy = (y + 0.5) / (w / 2.0) - 1;
            double r = sqrt(dx * dx + dy * dy);
            if (r < 0.95) {
                inside += luma(img, x, y);
                ni++;
            } else if (r > 1.05) {
                outside += luma(img, x, y);
                no++;
            }
        }
    inside = ni ? inside / ni : 0;
    outside = no ? outside / no : 0;
    if (no && inside > 0 && outside <= 0.05 * inside) {
        double rim = ring_variation(img, 0.97), mid = ring_variation(img, 0.5);
        if (!(mid > 0)) { /* a uniform disc: nothing says which */
            add(id, &wp_proj_angular, NULL, NAN);
            add(id, &wp_proj_mirrorball, NULL, NAN);
            add(id, &wp_proj_equidistant, NULL, NAN);
        } else if (rim < 0.25 * mid) {
            snprintf(why, size, "a disc on a dark surround whose rim is one "
                     "direction (rim variation %.2f of the middle's)", rim / mid);
            add(id, &wp_proj_angular, NULL, 1.0);
            add(id, &wp_proj_mirrorball, NULL, 1.0);
        } else {
            snprintf(why, size, "a disc on a dark surround whose rim varies "
                     "(%.2f of the middle's): a 180° fisheye", mid > 0 ? rim / mid : 0);
            add(id, &wp_proj_equidistant, NULL, 1.0);
        }
        return;
    }
    /* A lone candidate is judged against a decoy: the same seams paired
     * the wrong way round must join clearly worse, or the picture is just
     * smooth there (sky in every corner) and says nothing. */
    double s = halfcube_score(img, false), decoy = halfcube_score(img, true);
    snprintf(why, size, "a square with no dark surround; its half-cube walls "
             "join with continuity %.2f (paired the wrong way, %.2f)", s, decoy);
    add(id, &wp_proj_halfcube, NULL, s);
    if (!(decoy >= MARGIN * s))
        id->cand[id->count - 1].score = INFINITY;
}

/* Best first; among equals (a uniform image), the built-in layouts
 * before face orders, so that a refusal lists the likely ones. */
static int by_score(const void *a, const void *b)
{
    const wp_envmap_candidate *p = a, *q = b;
    double x = p->score, y = q->score;
    if (isnan(x) != isnan(y))
        return isnan(x) - isnan(y);
    if (!isnan(x) && x != y)
        return (x > y) - (x < y);
    int cp = !strcmp(p->kind.layout.name, "custom"), cq = !strcmp(q->kind.layout.name, "custom");
    return cp - cq;
}

bool wp_envmap_is_2to1(int w, int h)
{
    /* Within half a percent of the width: a few pixels of a large map,
     * none of a small one (a 3 × 1 or 1 × 1 image is no 2:1 map). */
    return h > 0 && w > 1 && labs((long)w - 2L * h) <= (long)w / 200;
}

void wp_envmap_describe(const wp_envmap_kind *k, char *name, size_t name_size,
                        char *option, size_t option_size)
{
    const wp_layout *L = &k->layout;
    if (k->cls->planes != 6) {
        snprintf(name, name_size, "%s", k->cls->name);
        snprintf(option, option_size, "--from %s", k->cls->name);
        return;
    }
    char pad[48] = "";
    if (L->pad != 0)
        snprintf(pad, sizeof pad, " --in-pad %g", L->pad);
    if (strcmp(L->name, "custom") != 0) {
        snprintf(name, name_size, "cube, layout %s%s", L->name, pad[0] ? ", padded" : "");
        snprintf(option, option_size, "--from cube --in-layout %s%s", L->name, pad);
        return;
    }
    wp_meta meta = {0};
    wp_error err;
    const char *order = "?", *rot = "?";
    if (wp_layout_to_meta(L, &meta, &err) == WP_OK) {
        order = wp_meta_get(&meta, "worldproj:face-order");
        rot = wp_meta_get(&meta, "worldproj:face-rotation");
    }
    snprintf(name, name_size, "cube, %dx%d grid, face order %s, rotation %s",
             L->cols, L->rows, order ? order : "?", rot ? rot : "?");
    snprintf(option, option_size,
             "--from cube --in-layout %dx%d --in-face-order %s "
             "--in-face-rotation %s%s", L->cols, L->rows, order ? order : "?",
             rot ? rot : "?", pad);
}

/* The failure that lists every candidate with the options that pick it. */
static wp_status refuse(const wp_envmap_identity *id, const char *problem,
                        wp_error *err)
{
    char list[sizeof err->msg];
    size_t used = 0;
    list[0] = '\0';
    for (int i = 0; i < id->count && i < LISTED && used + 1 < sizeof list; i++) {
        const wp_envmap_candidate *c = &id->cand[i];
        int k = snprintf(list + used, sizeof list - used, "%s%s (%s; continuity %.2f)",
                         i ? "; " : "", c->name, c->option, c->score);
        if (k < 0)
            break;
        used += (size_t)k < sizeof list - used ? (size_t)k : sizeof list - used - 1;
    }
    char more[32] = "";
    if (id->count > LISTED)
        snprintf(more, sizeof more, "; %d more", id->count - LISTED);
    return wp_error_set(err, WP_ERR_DATA, "%s; %s%s%s", problem,
                        id->count ? "candidates: " : "",
                        id->count ? list : "name it with --from (and --in-layout for a cube)",
                        more);
}

/* GPano field f ("GPano:<f>") as a whole number in [0, 2^30]: -1 when
 * absent, -2 when it is not one. */
static long gpano_int(const wp_image *img, const char *f)
{
    char key[WP_META_NAME_SIZE];
    snprintf(key, sizeof key, "GPano:%s", f);
    const char *v = wp_meta_get(&img->meta, key);
    if (!v)
        return -1;
    char *end;
    while (*v == ' ')
        v++;
    long n = strtol(v, &end, 10);
    while (*end == ' ')
        end++;
    return end == v || *end || n < 0 || n > (1L << 30) ? -2 : n;
}

/* A latlong's GPano pose (Google's Photo Sphere XMP: PoseHeadingDegrees,
 * PosePitchDegrees, PoseRollDegrees, each optional, 0 when absent): the
 * camera's orientation, which the tools undo (wp_envmap_apply_pose). A
 * value that is not a number in its range (heading −360 to 360, pitch −90
 * to 90, roll −180 to 180) is refused as the crop's are. */
static wp_status gpano_pose(const wp_image *img, wp_envmap_kind *kind, char *why,
                            size_t why_size, wp_error *err)
{
    static const char *const f[3] = {"PoseHeadingDegrees", "PosePitchDegrees",
                                     "PoseRollDegrees"};
    static const double lim[3] = {360, 90, 180};
    for (int i = 0; i < 3; i++) {
        char key[WP_META_NAME_SIZE], tail;
        snprintf(key, sizeof key, "GPano:%s", f[i]);
        const char *v = wp_meta_get(&img->meta, key);
        double a = 0;
        if (v && (sscanf(v, "%lf %c", &a, &tail) != 1 || !(fabs(a) <= lim[i])))
            return wp_error_set(err, WP_ERR_DATA,
                                "GPano:%s '%s' is not an angle from %g to %g degrees "
                                "(--from latlong reads the image as it is)",
                                f[i], v, -lim[i], lim[i]);
        kind->pose[i] = a;
        kind->posed |= v && a != 0;
    }
    if (kind->posed) {
        size_t n = strlen(why);
        snprintf(why + n, why_size - n, "; GPano's pose: heading %g°, pitch %g°, roll %g°",
                 kind->pose[0], kind->pose[1], kind->pose[2]);
    }
    return WP_OK;
}

/* A latlong's GPano cropped area (Google's Photo Sphere XMP): the full
 * panorama's size and the window's place, scaled to the image's pixels
 * when it was resized after the fields were written. A whole panorama
 * leaves kind->full_w 0. */
static wp_status gpano_crop(const wp_image *img, wp_envmap_kind *kind, char *why,
                            size_t why_size, wp_error *err)
{
    static const char *const f[6] = {"FullPanoWidthPixels",         "FullPanoHeightPixels",
                                     "CroppedAreaImageWidthPixels", "CroppedAreaImageHeightPixels",
                                     "CroppedAreaLeftPixels",       "CroppedAreaTopPixels"};
    long v[6];
    int present = 0;
    for (int i = 0; i < 6; i++) {
        v[i] = gpano_int(img, f[i]);
        if (v[i] == -2)
            return wp_error_set(err, WP_ERR_DATA,
                                "GPano:%s is not a pixel count (--from latlong reads "
                                "the image as a whole panorama)", f[i]);
        present += v[i] >= 0;
    }
    if (present == 0)
        return WP_OK;
    if (present < 6) {
        for (int i = 0; i < 6; i++)
            if (v[i] < 0)
                return wp_error_set(err, WP_ERR_DATA,
                                    "GPano metadata without GPano:%s (--from latlong reads "
                                    "the image as a whole panorama)", f[i]);
    }
    long fw = v[0], fh = v[1], cw = v[2], ch = v[3], cl = v[4], ct = v[5];
    if (cl == 0 && ct == 0 && cw == fw && ch == fh)
        return WP_OK; /* the whole panorama (whatever its size now) */
    if (fw < 2 || fh < 1 || !wp_envmap_is_2to1((int)fw, (int)fh) || cw < 1 || ch < 1 ||
        cw > fw || ch > fh || cl >= fw || ct + ch > fh)
        return wp_error_set(err, WP_ERR_DATA,
                            "GPano's cropped area (%ld×%ld at %ld,%ld of a %ld×%ld panorama) "
                            "is not a window of a 2:1 panorama (--from latlong reads the "
                            "image as a whole one)", cw, ch, cl, ct, fw, fh);
    double sx = (double)img->width / (double)cw, sy = (double)img->height / (double)ch;
    if (fabs(sx - sy) > 0.01 * sx + 1.0 / ch)
        return wp_error_set(err, WP_ERR_DATA,
                            "a %d×%d image cannot be GPano's %ld×%ld cropped area (another "
                            "aspect ratio; --from latlong reads it as a whole panorama)",
                            img->width, img->height, cw, ch);
    double full_h = floor(fh * sx + 0.5), full_w = 2 * full_h;
    double image_px = (double)img->width * img->height;
    if (full_w * full_h > 2147483648.0 || full_w * full_h > 1024 * image_px)
        return wp_error_set(err, WP_ERR_DATA,
                            "GPano's full panorama of %ld×%ld is too large for a cropped "
                            "area of %ld×%ld (--from latlong reads the image as a whole "
                            "panorama)", fw, fh, cw, ch);
    kind->full_w = (int)full_w;
    kind->full_h = (int)full_h;
    kind->left = (int)floor(cl * sx + 0.5) % kind->full_w;
    kind->top = (int)floor(ct * sx + 0.5);
    snprintf(why, why_size,
             "GPano's cropped area: %ld×%ld at (%ld, %ld) of a %ld×%ld panorama", cw, ch, cl,
             ct, fw, fh);
    return WP_OK;
}

/* The parameters an output's metadata gives back (envmap.c writes them):
 * "worldproj:fov" for a projection with a field of view, a fisheye's
 * "worldproj:circle" (centre x, y and radius in pixels) and a Pannini
 * view's distance "worldproj:pannini" (0 kept as the tiny distance that
 * means it, param[0] 0 being the default). Values that do not parse or do
 * not fit are left to the defaults. */
static void params_from_meta(const wp_image *img, wp_envmap_kind *kind)
{
    const char *v = wp_meta_get(&img->meta, "worldproj:fov");
    char tail;
    double fov, c[3];
    wp_error ignored;
    if (v && sscanf(v, "%lf%c", &fov, &tail) == 1 && wp_envmap_fov(kind->cls, kind->param) == 0)
        (void)wp_envmap_set_fov(kind, fov, &ignored);
    v = wp_meta_get(&img->meta, "worldproj:circle");
    if (v && wp_fisheye_is(kind->cls) &&
        sscanf(v, "%lf,%lf,%lf%c", &c[0], &c[1], &c[2], &tail) == 3 && isfinite(c[0]) &&
        isfinite(c[1]) && c[2] > 0 && isfinite(c[2])) {
        kind->param[WP_FISHEYE_CX] = c[0];
        kind->param[WP_FISHEYE_CY] = c[1];
        kind->param[WP_FISHEYE_RADIUS] = c[2];
    }
    v = wp_meta_get(&img->meta, "worldproj:pannini");
    if (v && kind->cls == &wp_proj_pannini && sscanf(v, "%lf%c", &c[0], &tail) == 1 &&
        c[0] >= 0 && c[0] <= 1e6)
        kind->param[0] = c[0] > 1e-9 ? c[0] : 1e-9;
}

/* The projection and, for a cube, the layout named by the caller or the
 * metadata; *done false when the pixels must decide. */
static wp_status named(const wp_image *img, const char *projection,
                       const wp_layout *layout, wp_envmap_identity *id,
                       bool *done, wp_error *err)
{
    const char *env = wp_meta_get(&img->meta, "envmap");
    const char *wp = wp_meta_get(&img->meta, "worldproj:projection");
    const char *gp = wp_meta_get(&img->meta, "GPano:ProjectionType");
    bool gpano = gp && strcasecmp(gp, "equirectangular") == 0;
    const char *name = projection ? projection : wp ? wp : env ? env : gpano ? "latlong" : NULL;
    *done = false;
    if (!name) {
        if (!layout)
            return WP_OK;
        name = "cube"; /* a layout names a cube */
    }
    id->kind.cls = wp_proj_find(name);
    if (!id->kind.cls)
        return wp_error_set(err, projection ? WP_ERR_USAGE : WP_ERR_DATA,
                            "unknown projection '%s'%s", name,
                            projection ? "" : " in the file's metadata (--from names another)");
    id->how = projection ? "named" : "metadata";
    snprintf(id->why, sizeof id->why, "%s", projection ? "named by the caller"
             : wp ? "the worldproj:projection attribute" : env ? "the envmap attribute"
             : "GPano's ProjectionType equirectangular (XMP)");
    if (id->kind.cls->planes != 6) {
        /* A sky view's band or scale, as its maker tagged it. */
        wp_sky_view_from_meta(&img->meta, id->kind.cls, id->kind.param);
        *done = true;
        if (!projection)
            params_from_meta(img, &id->kind);
        if (!projection && gpano && id->kind.cls == &wp_proj_latlong) {
            wp_status s = gpano_crop(img, &id->kind, id->why, sizeof id->why, err);
            return s == WP_OK ? gpano_pose(img, &id->kind, id->why, sizeof id->why, err) : s;
        }
        return WP_OK;
    }
    if (layout) {
        id->kind.layout = *layout;
        id->how = "named";
        snprintf(id->why, sizeof id->why, "layout named by the caller");
        *done = true;
        return WP_OK;
    }
    if (env || wp_meta_get(&img->meta, "worldproj:layout")) {
        *done = true;
        wp_status s = wp_layout_detect(img, &id->kind.layout, err);
        if (s != WP_OK)
            wp_error_prefix(err, "the layout in the file's metadata (--in-layout names another)");
        return s;
    }
    *done = false; /* a cube of unknown layout: the pixels decide */
    return WP_OK;
}

wp_status wp_envmap_identify_image(const wp_image *img, const char *projection,
                                   const wp_layout *layout,
                                   wp_envmap_identity *id, wp_error *err)
{
    memset(id, 0, sizeof *id);
    id->score = NAN;
    id->margin = INFINITY;
    bool done;
    wp_status s = named(img, projection, layout, id, &done, err);
    if (s != WP_OK || done)
        return s;
    bool cube_only = id->kind.cls != NULL; /* the cube was named, not its layout */
    int w = img->width, h = img->height;
    char why[200] = "";
    if (!cube_only && wp_envmap_is_2to1(w, h)) {
        double seam = wrap_score(img);
        add(id, &wp_proj_latlong, NULL, seam);
        add(id, &wp_proj_equalarea, NULL, seam);
        id->kind = id->cand[0].kind;
        id->how = "content";
        id->score = seam;
        snprintf(id->why, sizeof id->why,
                 "2:1, its left and right edges join (continuity %.2f); latlong "
                 "by convention (an equal-area map has the same shape: --from "
                 "equalarea)", seam);
        if (isnan(seam)) /* uniform there: the shape's convention stands */
            snprintf(id->why, sizeof id->why,
                     "2:1 and uniform at its seam; latlong by convention "
                     "(--from equalarea names the other 2:1 map)");
        else if (!(seam <= ACCEPT))
            return refuse(id, "2:1, but its left and right edges do not join "
                          "as a panorama's do", err);
        return WP_OK;
    }
    /* At most 16 placements × 12 edges × 16 turn pairs. */
    memo cache = {calloc(3072, sizeof(edge_memo)), 0, 3072};
    if (!cache.m)
        return wp_error_set(err, WP_ERR_INTERNAL, "out of memory");
    cube_candidates(img, &cache, id);
    free(cache.m);
    /* A square too small to hold a disc and its surround is none. */
    if (!cube_only && id->count == 0 && w == h && w >= 16)
        square_candidates(img, id, why, sizeof why);
    qsort(id->cand, (size_t)id->count, sizeof id->cand[0], by_score);
    if (id->count == 0) {
        return wp_error_set(err, WP_ERR_DATA,
                            "cannot tell what a %d×%d image holds: no world "
                            "projection has those proportions (2:1 latlong, "
                            "1:6 / 6:1 / 3:2 / 2:3 / 3:4 / 4:3 cube, square "
                            "disc or half cube); name it with --from%s",
                            w, h, cube_only ? " and --in-layout" : "");
    }
    const wp_envmap_candidate *best = &id->cand[0];
    if (best->kind.cls->planes == 6 && isnan(best->score) &&
        w / best->kind.layout.cols < 2)
        return refuse(id, "faces of one pixel have no content to identify "
                      "their layout by", err);
    id->score = best->score;
    if (id->count > 1)
        id->margin = isnan(id->cand[1].score) ? INFINITY
                     : best->score > 0 ? id->cand[1].score / best->score
                                       : INFINITY;
    id->kind = best->kind;
    id->how = "content";
    if (isnan(best->score))
        return refuse(id, "the image is uniform where the candidates differ: "
                      "nothing to identify it by", err);
    if (!(best->score <= ACCEPT))
        return refuse(id, "no interpretation of the image joins across its "
                      "seams", err);
    if (id->margin < MARGIN)
        return refuse(id, "the image's content does not tell its candidates "
                      "apart", err);
    if (why[0])
        snprintf(id->why, sizeof id->why, "%s", why);
    else
        if (id->count > 1 && isfinite(id->cand[1].score))
            snprintf(id->why, sizeof id->why,
                     "its cube edges join (continuity %.2f; the next best %.2f, %s)",
                     best->score, id->cand[1].score, id->cand[1].name);
        else
            snprintf(id->why, sizeof id->why,
                     "its cube edges join (continuity %.2f; no other candidate's do)",
                     best->score);
    return WP_OK;
}
