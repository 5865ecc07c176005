/* test_layout.c — unit tests of the cube layout table and of split/join.
 *
 * The table is checked against facts stated independently of it: the
 * in-memory orientation of wp_proj.h (copied here), the OpenGL cube map
 * selection rule, the descriptions of the crosses (touching cells share a
 * cube edge; the vertical cross's back is upside down) and FFmpeg's reading
 * of in_forder/in_frot. The v360 rows themselves are checked pixel for pixel
 * against ffmpeg in test_layout_ffmpeg.c.
 */
#include <stdint.h>
#include <string.h>

#include "check.h"
#include "wp_envmap.h"
#include "wp_layout.h"
#include "wp_proj.h"

/* wp_proj.h's table: face F, U (right), V (down). */
static const int memF[6][3] = {{1, 0, 0},  {-1, 0, 0}, {0, 1, 0},
                               {0, -1, 0}, {0, 0, 1},  {0, 0, -1}};
static const int memU[6][3] = {{0, 0, 1}, {0, 0, -1}, {1, 0, 0},
                               {1, 0, 0}, {-1, 0, 0}, {1, 0, 0}};
static const int memV[6][3] = {{0, -1, 0}, {0, -1, 0}, {0, 0, -1},
                               {0, 0, 1},  {0, -1, 0}, {0, -1, 0}};

/* Direction (unnormalised, times n) at pixel centre (s, t) of a cell of n
 * × n showing F + u U + v V: exact in integers. */
static void cell_dir_n(const int F[3], const signed char U[3],
                       const signed char V[3], int n, int s, int t, long d[3])
{
    long S = 2 * s + 1 - n, T = 2 * t + 1 - n;
    for (int i = 0; i < 3; i++)
        d[i] = (long)n * F[i] + S * U[i] + T * V[i];
}

static void mem_dir_n(int f, int n, int x, int y, long d[3])
{
    signed char U[3], V[3];
    for (int i = 0; i < 3; i++)
        U[i] = (signed char)memU[f][i], V[i] = (signed char)memV[f][i];
    cell_dir_n(memF[f], U, V, n, x, y, d);
}

/* The direction at continuous cell position (u, v) ∈ [−1, 1]², normalised. */
static void cell_dir_uv(const wp_layout_cell *c, double u, double v,
                        double d[3])
{
    double len = 0;
    for (int i = 0; i < 3; i++) {
        d[i] = memF[c->face][i] + u * c->U[i] + v * c->V[i];
        len += d[i] * d[i];
    }
    len = sqrt(len);
    for (int i = 0; i < 3; i++)
        d[i] /= len;
}

static uint32_t rng = 12345;
static float frand(void)
{
    rng = rng * 1664525u + 1013904223u;
    return (float)(rng >> 8) / 16777216.0f;
}

static wp_image *random_image(int w, int h, int ch)
{
    wp_image *img;
    wp_error err;
    if (wp_image_create(&img, w, h, ch, &err) != WP_OK)
        return NULL;
    for (int y = 0; y < h; y++)
        for (int x = 0; x < w * ch; x++)
            wp_image_pixel(img, 0, y)[x] = frand();
    return img;
}

static bool same_pixels(const wp_image *a, const wp_image *b)
{
    if (a->width != b->width || a->height != b->height ||
        a->channels != b->channels)
        return false;
    for (int y = 0; y < a->height; y++)
        if (memcmp(wp_image_pixel(a, 0, y), wp_image_pixel(b, 0, y),
                   (size_t)a->width * (size_t)a->channels * sizeof(float)))
            return false;
    return true;
}

static void test_table(void)
{
    const wp_layout *const *all = wp_layout_all();
    int count = 0;
    for (; all[count]; count++) {
        const wp_layout *L = all[count];
        CHECK(wp_layout_find(L->name) == L, "%s found by name", L->name);
        bool used[6][6] = {{false}};
        for (int f = 0; f < 6; f++) {
            const wp_layout_cell *c = &L->cell[f];
            CHECK(c->face == f, "%s: cell %d holds face %d", L->name, f,
                  c->face);
            int u2 = 0, v2 = 0, uv = 0, uf = 0, vf = 0;
            for (int i = 0; i < 3; i++) {
                u2 += c->U[i] * c->U[i];
                v2 += c->V[i] * c->V[i];
                uv += c->U[i] * c->V[i];
                uf += c->U[i] * memF[f][i];
                vf += c->V[i] * memF[f][i];
            }
            CHECK(u2 == 1 && v2 == 1 && uv == 0 && uf == 0 && vf == 0,
                  "%s face %d: U, V are axes across the face", L->name, f);
            /* Seen from inside, right × down = forward: not mirrored. */
            int x[3] = {c->U[1] * c->V[2] - c->U[2] * c->V[1],
                        c->U[2] * c->V[0] - c->U[0] * c->V[2],
                        c->U[0] * c->V[1] - c->U[1] * c->V[0]};
            CHECK(x[0] == memF[f][0] && x[1] == memF[f][1] &&
                      x[2] == memF[f][2],
                  "%s face %d is mirrored: U×V = (%d,%d,%d)", L->name, f, x[0],
                  x[1], x[2]);
            int col = c->col, row = L->separate ? 0 : c->row;
            CHECK(col >= 0 && row >= 0 && col < (L->separate ? 6 : L->cols) &&
                      row < L->rows,
                  "%s face %d inside the grid", L->name, f);
            if (col >= 0 && col < 6 && row >= 0 && row < 6) {
                CHECK(!used[col][row], "%s: cell (%d,%d) used twice", L->name,
                      col, row);
                used[col][row] = true;
            }
        }
    }
    CHECK(count == 7, "%d built-in layouts", count);
    CHECK(wp_layout_find("nonesuch") == NULL, "unknown name");
    CHECK(wp_layout_find("custom") == NULL, "custom is not built in");
    /* In-memory table agrees with wp_proj.h for exr (the identity). */
    const wp_layout *exr = wp_layout_find("exr");
    for (int f = 0; f < 6; f++)
        for (int i = 0; i < 3; i++)
            CHECK(exr->cell[f].U[i] == memU[f][i] &&
                      exr->cell[f].V[i] == memV[f][i] &&
                      exr->cell[f].col == 0 && exr->cell[f].row == f,
                  "exr face %d is ImfEnvmap's", f);
}

static void test_exr_strip(void)
{
    const int n = 7;
    wp_image *img = random_image(n, 6 * n, 3);
    wp_image *faces[6];
    wp_error err;
    CHECK(wp_layout_split(img, wp_layout_find("exr"), faces, &err) == WP_OK,
          "%s", err.msg);
    for (int f = 0; f < 6; f++)
        for (int y = 0; y < n; y++)
            CHECK(memcmp(wp_image_pixel(faces[f], 0, y),
                         wp_image_pixel(img, 0, f * n + y),
                         (size_t)n * 3 * sizeof(float)) == 0,
                  "exr face %d row %d is the strip's", f, y);
    for (int f = 0; f < 6; f++)
        wp_image_destroy(faces[f]);
    wp_image_destroy(img);
}

/* Every cell pixel goes to the face pixel that shows the same direction,
 * and split ∘ join and join ∘ split are identities. */
static void check_layout_maps(const wp_layout *L, int n, int ch)
{
    wp_error err;
    int W = L->cols * n, H = L->rows * n;
    /* An image whose channel 0 is its own pixel index. */
    wp_image *idx;
    wp_image_create(&idx, W, H, ch, &err);
    for (int y = 0; y < H; y++)
        for (int x = 0; x < W; x++)
            wp_image_pixel(idx, x, y)[0] = (float)(y * W + x);
    wp_image *faces[6];
    CHECK(wp_layout_split(idx, L, faces, &err) == WP_OK, "%s split: %s",
          L->name, err.msg);
    if (!faces[0])
        return;
    int bad = 0;
    for (int f = 0; f < 6; f++)
        for (int y = 0; y < n; y++)
            for (int x = 0; x < n; x++) {
                int k = (int)wp_image_pixel(faces[f], x, y)[0];
                int X = k % W, Y = k / W;
                const wp_layout_cell *c = &L->cell[f];
                long a[3], b[3];
                mem_dir_n(f, n, x, y, a);
                cell_dir_n(memF[f], c->U, c->V, n, X - c->col * n,
                           Y - c->row * n, b);
                if (X / n != c->col || Y / n != c->row || a[0] != b[0] ||
                    a[1] != b[1] || a[2] != b[2])
                    bad++;
            }
    CHECK(bad == 0, "%s n=%d: %d face pixels show another direction", L->name,
          n, bad);
    for (int f = 0; f < 6; f++)
        wp_image_destroy(faces[f]);
    wp_image_destroy(idx);

    /* join then split. */
    wp_image *in[6], *out[6], *joined;
    for (int f = 0; f < 6; f++)
        in[f] = random_image(n, n, ch);
    CHECK(wp_layout_join(in, L, &joined, &err) == WP_OK, "%s join: %s",
          L->name, err.msg);
    CHECK(joined && joined->width == W && joined->height == H, "%s size",
          L->name);
    CHECK(wp_layout_split(joined, L, out, &err) == WP_OK, "%s: %s", L->name,
          err.msg);
    for (int f = 0; f < 6; f++) {
        CHECK(out[f] && same_pixels(in[f], out[f]),
              "%s n=%d: split(join) face %d", L->name, n, f);
        wp_image_destroy(out[f]);
    }
    /* split then join: identical on cells, zero elsewhere. */
    wp_image *img = random_image(W, H, ch), *back;
    CHECK(wp_layout_split(img, L, out, &err) == WP_OK, "%s", err.msg);
    CHECK(wp_layout_join(out, L, &back, &err) == WP_OK, "%s", err.msg);
    int diff = 0;
    for (int y = 0; y < H; y++)
        for (int x = 0; x < W; x++) {
            bool covered = false;
            for (int f = 0; f < 6; f++)
                covered |= L->cell[f].col == x / n && L->cell[f].row == y / n;
            for (int c = 0; c < ch; c++)
                diff += wp_image_pixel(back, x, y)[c] !=
                        (covered ? wp_image_pixel(img, x, y)[c] : 0.0f);
        }
    CHECK(diff == 0, "%s n=%d: join(split) differs in %d samples", L->name, n,
          diff);
    for (int f = 0; f < 6; f++) {
        wp_image_destroy(in[f]);
        wp_image_destroy(out[f]);
    }
    wp_image_destroy(joined);
    wp_image_destroy(img);
    wp_image_destroy(back);
}

static void test_maps(void)
{
    const wp_layout *const *all = wp_layout_all();
    for (int i = 0; all[i]; i++) {
        if (all[i]->separate)
            continue;
        check_layout_maps(all[i], 1, 1);
        check_layout_maps(all[i], 4, 3);
        check_layout_maps(all[i], 5, 5);
    }
    wp_layout L;
    wp_error err;
    const int rot[6] = {1, 2, 3, 0, 1, 3};
    CHECK(wp_layout_custom(&L, 2, 3, "fbudlr", rot, &err) == WP_OK, "%s",
          err.msg);
    check_layout_maps(&L, 4, 3);
    check_layout_maps(&L, 5, 2);
}

/* A distinct value in the top-left pixel of each in-memory face, and where
 * it lands: derived by hand from each layout's description. */
static void test_labels(void)
{
    const int n = 4;
    struct {
        const char *layout;
        int x[6], y[6]; /* in units: cell corner + offset (see below) */
    } expect[] = {
        /* exr: the strip itself. */
        {"exr", {0, 0, 0, 0, 0, 0}, {0, 4, 8, 12, 16, 20}},
        /* 6x1 (rludfb): r, l, f, b upright; u and d turned 180° (top-left
         * to bottom-right). */
        {"6x1", {4, 0, 11, 15, 16, 20}, {0, 0, 3, 3, 0, 0}},
        {"1x6", {0, 0, 3, 3, 0, 0}, {4, 0, 11, 15, 16, 20}},
        {"3x2", {4, 0, 11, 3, 4, 8}, {0, 0, 3, 7, 4, 4}},
        /* vcross: +X left, −X right, +Z centre upright; up face with the
         * front at its bottom (turned 180° from ImfEnvmap's front-at-top);
         * down face with the front at its top (180° from ImfEnvmap's
         * back-at-top); back upside down (top-left to bottom-right). */
        {"vcross", {0, 8, 7, 7, 4, 7}, {4, 4, 3, 11, 4, 15}},
        {"hcross", {0, 8, 7, 7, 4, 12}, {4, 4, 3, 11, 4, 4}},
    };
    for (size_t k = 0; k < sizeof expect / sizeof expect[0]; k++) {
        const wp_layout *L = wp_layout_find(expect[k].layout);
        wp_image *faces[6], *img;
        wp_error err;
        for (int f = 0; f < 6; f++) {
            wp_image_create(&faces[f], n, n, 1, &err);
            wp_image_pixel(faces[f], 0, 0)[0] = (float)(f + 1);
        }
        CHECK(wp_layout_join(faces, L, &img, &err) == WP_OK, "%s", err.msg);
        for (int f = 0; f < 6; f++) {
            float v = wp_image_pixel(img, expect[k].x[f], expect[k].y[f])[0];
            CHECK(v == (float)(f + 1),
                  "%s: top-left of face %d should land at (%d,%d), found %g",
                  L->name, f, expect[k].x[f], expect[k].y[f], v);
            wp_image_destroy(faces[f]);
        }
        wp_image_destroy(img);
    }
}

/* The direction at a point of cell c's edge: side 0 right, 1 bottom, 2
 * left, 3 top; a ∈ [−1, 1] runs along it (down or right). */
static void edge_dir(const wp_layout_cell *c, int side, double a, double d[3])
{
    double u = side == 0 ? 1 : side == 2 ? -1 : a;
    double v = side == 1 ? 1 : side == 3 ? -1 : a;
    cell_dir_uv(c, u, v, d);
}

/* For every pair of cells that touch in the grid, whether the directions
 * on the two sides of the shared edge agree all along it; returns the
 * number of touching pairs and sets *joined to those that agree. */
static int seams(const wp_layout *L, int *joined)
{
    int pairs = 0;
    *joined = 0;
    for (int f = 0; f < 6; f++)
        for (int g = 0; g < 6; g++) {
            const wp_layout_cell *a = &L->cell[f], *b = &L->cell[g];
            int side;
            if (b->col == a->col + 1 && b->row == a->row)
                side = 0;
            else if (b->row == a->row + 1 && b->col == a->col)
                side = 1;
            else
                continue;
            pairs++;
            double err = 0;
            for (int k = 0; k <= 8; k++) {
                double t = -1 + k / 4.0, da[3], db[3];
                edge_dir(a, side, t, da);
                edge_dir(b, side + 2, t, db);
                for (int i = 0; i < 3; i++)
                    err = fmax(err, fabs(da[i] - db[i]));
            }
            *joined += err < 1e-12;
        }
    return pairs;
}

static void test_adjacency(void)
{
    int joined, pairs;
    pairs = seams(wp_layout_find("vcross"), &joined);
    CHECK(pairs == 5 && joined == 5, "vcross: %d of %d seams join", joined,
          pairs);
    pairs = seams(wp_layout_find("hcross"), &joined);
    CHECK(pairs == 5 && joined == 5, "hcross: %d of %d seams join", joined,
          pairs);
    /* v360's default order puts opposite or unrelated faces side by side:
     * no seam of c6x1, c1x6 or c3x2 joins (test_layout_ffmpeg.c shows the
     * cells themselves are v360's). */
    pairs = seams(wp_layout_find("6x1"), &joined);
    CHECK(pairs == 5 && joined == 0, "6x1: %d of %d seams join", joined, pairs);
    pairs = seams(wp_layout_find("1x6"), &joined);
    CHECK(pairs == 5 && joined == 0, "1x6: %d of %d seams join", joined, pairs);
    pairs = seams(wp_layout_find("3x2"), &joined);
    CHECK(pairs == 7 && joined == 0, "3x2: %d of %d seams join", joined, pairs);
    /* A 3x2 grid whose rows are continuous strips: r f l over u, b, d
     * turned so that the top row reads left-front-right... here "lfr"
     * with v360's orientations (all upright) joins both of its seams. */
    wp_layout L;
    wp_error err;
    const int rot0[6] = {0};
    CHECK(wp_layout_custom(&L, 3, 2, "lfrdbu", rot0, &err) == WP_OK, "%s",
          err.msg);
    pairs = seams(&L, &joined);
    CHECK(joined >= 2, "custom lfr/dbu: %d of %d seams join", joined, pairs);

    /* The descriptions: the crosses' front is upright, right of it −X; the
     * vertical cross's back has world up at the bottom of its square. */
    const char *cross[2] = {"vcross", "hcross"};
    for (int k = 0; k < 2; k++) {
        const wp_layout *X = wp_layout_find(cross[k]);
        double d[3];
        cell_dir_uv(&X->cell[WP_FACE_PZ], 1, 0, d);
        CHECK(d[0] < -0.5, "%s: the front's right is −X", X->name);
        cell_dir_uv(&X->cell[WP_FACE_PZ], 0, -1, d);
        CHECK(d[1] > 0.5, "%s: the front's top is up", X->name);
        CHECK(X->cell[WP_FACE_NX].col == 2 && X->cell[WP_FACE_NX].row == 1,
              "%s: right face to the right", X->name);
    }
    double d[3];
    cell_dir_uv(&wp_layout_find("vcross")->cell[WP_FACE_NZ], 0, 1, d);
    CHECK(d[1] > 0.5, "vcross: the back is upside down");
    cell_dir_uv(&wp_layout_find("hcross")->cell[WP_FACE_NZ], 0, -1, d);
    CHECK(d[1] > 0.5, "hcross: the back is upright");
}

/* The `faces` layout against the OpenGL rule, in GL's axes (x mirrored). */
static void test_gl_faces(void)
{
    const wp_layout *L = wp_layout_find("faces");
    const int n = 6;
    CHECK(L->separate, "faces is separate files");
    for (int f = 0; f < 6; f++) {
        const wp_layout_cell *c = &L->cell[f];
        int file = c->col;
        CHECK(file >= 0 && file < 6, "face %d: file index %d", f, file);
        if (file < 0 || file > 5)
            continue;
        double worst = 0;
        int wrong = 0;
        for (int t = 0; t < n; t++)
            for (int s = 0; s < n; s++) {
                double d[3];
                cell_dir_uv(c, (2 * s + 1.0) / n - 1, (2 * t + 1.0) / n - 1,
                            d);
                double rx = -d[0], ry = d[1], rz = d[2];
                double ax = fabs(rx), ay = fabs(ry), az = fabs(rz), sc, tc,
                       ma;
                int gl;
                if (ax >= ay && ax >= az) {
                    gl = rx > 0 ? 0 : 1;
                    sc = rx > 0 ? -rz : rz;
                    tc = -ry;
                    ma = ax;
                } else if (ay >= az) {
                    gl = ry > 0 ? 2 : 3;
                    sc = rx;
                    tc = ry > 0 ? rz : -rz;
                    ma = ay;
                } else {
                    gl = rz > 0 ? 4 : 5;
                    sc = rz > 0 ? rx : -rx;
                    tc = -ry;
                    ma = az;
                }
                double gs = (sc / ma + 1) / 2 * n, gt = (tc / ma + 1) / 2 * n;
                wrong += gl != file;
                worst = fmax(worst, fmax(fabs(gs - (s + 0.5)),
                                         fabs(gt - (t + 0.5))));
            }
        CHECK(wrong == 0 && worst < 1e-9,
              "face %d in file %s: %d pixels in another GL face, off by %g",
              f, wp_face_tag[file], wrong, worst);
    }
    CHECK(strcmp(wp_face_tag[L->cell[WP_FACE_NX].col], "px") == 0,
          "our −X face is GL's px");
    CHECK(strcmp(wp_face_tag[L->cell[WP_FACE_PZ].col], "pz") == 0,
          "the front is pz");

    /* orient_face: there and back, and pixels land on their directions. */
    wp_error err;
    for (int f = 0; f < 6; f++) {
        wp_image *face, *file, *back;
        wp_image_create(&face, n, n, 1, &err);
        for (int y = 0; y < n; y++)
            for (int x = 0; x < n; x++)
                wp_image_pixel(face, x, y)[0] = (float)(y * n + x);
        CHECK(wp_layout_orient_face(face, L, f, true, &file, &err) == WP_OK,
              "%s", err.msg);
        CHECK(wp_layout_orient_face(file, L, f, false, &back, &err) == WP_OK,
              "%s", err.msg);
        CHECK(same_pixels(face, back), "orient_face %d round trip", f);
        int bad = 0;
        for (int t = 0; t < n; t++)
            for (int s = 0; s < n; s++) {
                int k = (int)wp_image_pixel(file, s, t)[0];
                long a[3], b[3];
                mem_dir_n(f, n, k % n, k / n, a);
                cell_dir_n(memF[f], L->cell[f].U, L->cell[f].V, n, s, t, b);
                bad += a[0] != b[0] || a[1] != b[1] || a[2] != b[2];
            }
        CHECK(bad == 0, "orient_face %d: %d pixels moved wrongly", f, bad);
        wp_image_destroy(face);
        wp_image_destroy(file);
        wp_image_destroy(back);
    }
    wp_image *img = random_image(6, 6, 3), *faces[6];
    CHECK(wp_layout_split(img, L, faces, &err) == WP_ERR_USAGE,
          "split refuses separate files");
    wp_image_destroy(img);
}

static bool same_cells(const wp_layout *a, const wp_layout *b)
{
    if (a->cols != b->cols || a->rows != b->rows)
        return false;
    for (int f = 0; f < 6; f++)
        if (a->cell[f].col != b->cell[f].col ||
            a->cell[f].row != b->cell[f].row ||
            memcmp(a->cell[f].U, b->cell[f].U, 3) ||
            memcmp(a->cell[f].V, b->cell[f].V, 3))
            return false;
    return true;
}

static void test_custom(void)
{
    wp_layout L;
    wp_error err;
    const int rot0[6] = {0};
    CHECK(wp_layout_custom(&L, 6, 1, "rludfb", rot0, &err) == WP_OK, "%s",
          err.msg);
    CHECK(same_cells(&L, wp_layout_find("6x1")), "custom rludfb 6x1 = 6x1");
    CHECK(strcmp(L.name, "custom") == 0, "named custom");
    CHECK(wp_layout_custom(&L, 1, 6, "rludfb", NULL, &err) == WP_OK, "%s",
          err.msg);
    CHECK(same_cells(&L, wp_layout_find("1x6")), "custom rludfb 1x6 = 1x6");
    CHECK(wp_layout_custom(&L, 3, 2, "RLUDFB", rot0, &err) == WP_OK, "%s",
          err.msg);
    CHECK(same_cells(&L, wp_layout_find("3x2")), "custom rludfb 3x2 = 3x2");

    /* One clockwise quarter turn of cell 1 (here the front): the face's up
     * now points right, its right points down. */
    const int rot[6] = {0, 1, 0, 0, 2, 0};
    CHECK(wp_layout_custom(&L, 2, 3, "bfudlr", rot, &err) == WP_OK, "%s",
          err.msg);
    const wp_layout_cell *f = &L.cell[WP_FACE_PZ], *b = &L.cell[WP_FACE_PX];
    CHECK(f->col == 1 && f->row == 0, "front in cell 1");
    CHECK(f->U[1] == 1 && f->V[0] == -1, "front turned clockwise");
    CHECK(b->col == 0 && b->row == 2, "l in cell 4");
    CHECK(b->U[2] == -1 && b->V[1] == 1, "l turned 180°");
    CHECK(L.cell[WP_FACE_NZ].U[0] == 1, "b unturned");

    CHECK(wp_layout_custom(&L, 4, 3, "rludfb", rot0, &err) == WP_ERR_USAGE,
          "4x3 refused");
    CHECK(wp_layout_custom(&L, 6, 1, "rludfr", rot0, &err) == WP_ERR_USAGE,
          "repeated face refused");
    CHECK(wp_layout_custom(&L, 6, 1, "rludfx", rot0, &err) == WP_ERR_USAGE,
          "bad letter refused");
    CHECK(wp_layout_custom(&L, 6, 1, "rludf", rot0, &err) == WP_ERR_USAGE,
          "five letters refused");
    const int rot4[6] = {0, 0, 4, 0, 0, 0};
    CHECK(wp_layout_custom(&L, 6, 1, "rludfb", rot4, &err) == WP_ERR_USAGE,
          "rotation 4 refused");
}

static wp_image *blank(int w, int h)
{
    wp_image *img;
    wp_error err;
    wp_image_create(&img, w, h, 3, &err);
    return img;
}

static void test_detect(void)
{
    wp_layout L;
    wp_error err;
    struct {
        int w, h;
        const char *name;
    } prop[] = {{64, 384, "exr"}, {384, 64, "6x1"},    {192, 128, "3x2"},
                {192, 256, "vcross"}, {256, 192, "hcross"}, {1, 6, "exr"}};
    for (size_t k = 0; k < sizeof prop / sizeof prop[0]; k++) {
        wp_image *img = blank(prop[k].w, prop[k].h);
        CHECK(wp_layout_detect(img, &L, &err) == WP_OK &&
                  strcmp(L.name, prop[k].name) == 0,
              "%d×%d detected as %s", prop[k].w, prop[k].h, prop[k].name);
        wp_image_destroy(img);
    }
    wp_image *img = blank(1000, 700);
    CHECK(wp_layout_detect(img, &L, &err) == WP_ERR_DATA, "1000×700 refused");
    CHECK(strstr(err.msg, "1000×700") && strstr(err.msg, "3:4"), "message: %s",
          err.msg);
    wp_image_destroy(img);
    img = blank(128, 192); /* 2:3 is only ever a custom grid */
    CHECK(wp_layout_detect(img, &L, &err) == WP_ERR_DATA, "2:3 refused");

    /* Metadata wins over proportions. */
    wp_meta_set(&img->meta, "worldproj:layout", "vcross", &err);
    CHECK(wp_layout_detect(img, &L, &err) == WP_OK &&
              strcmp(L.name, "vcross") == 0,
          "worldproj:layout names the layout");
    wp_meta_set(&img->meta, "worldproj:layout", "custom", &err);
    wp_meta_set(&img->meta, "worldproj:face-order", "fbudlr", &err);
    wp_meta_set(&img->meta, "worldproj:face-rotation", "0,1,0,0,2,0", &err);
    wp_layout C;
    const int rot[6] = {0, 1, 0, 0, 2, 0};
    wp_layout_custom(&C, 2, 3, "fbudlr", rot, &err);
    CHECK(wp_layout_detect(img, &L, &err) == WP_OK && same_cells(&L, &C),
          "custom from metadata: %s", err.msg);
    wp_meta_set(&img->meta, "worldproj:face-rotation", "010020", &err);
    CHECK(wp_layout_detect(img, &L, &err) == WP_OK && same_cells(&L, &C),
          "FFmpeg-style rotation string");
    wp_meta_set(&img->meta, "worldproj:face-rotation", "0,1,0,0,5,0", &err);
    CHECK(wp_layout_detect(img, &L, &err) == WP_ERR_DATA, "bad rotation");
    wp_meta_set(&img->meta, "worldproj:face-rotation", "0,1,0", &err);
    CHECK(wp_layout_detect(img, &L, &err) == WP_ERR_DATA, "short rotation");
    wp_meta_set(&img->meta, "worldproj:face-rotation", "0,0,0,0,0,0", &err);
    wp_meta_set(&img->meta, "worldproj:face-order", "fbudll", &err);
    CHECK(wp_layout_detect(img, &L, &err) == WP_ERR_DATA, "bad order: %s",
          err.msg);
    wp_meta_set(&img->meta, "worldproj:layout", "diamond", &err);
    CHECK(wp_layout_detect(img, &L, &err) == WP_ERR_DATA &&
              strstr(err.msg, "diamond"),
          "unknown layout named");
    wp_meta_remove(&img->meta, "worldproj:layout");
    wp_meta_set(&img->meta, "envmap", "cube", &err);
    CHECK(wp_layout_detect(img, &L, &err) == WP_OK &&
              strcmp(L.name, "exr") == 0,
          "envmap cube is exr");
    wp_meta_set(&img->meta, "envmap", "latlong", &err);
    CHECK(wp_layout_detect(img, &L, &err) == WP_ERR_DATA, "latlong refused");
    wp_image_destroy(img);

    int n;
    CHECK(wp_layout_face_size(wp_layout_find("3x2"), 1000, 500, &n, &err) ==
              WP_ERR_DATA,
          "3x2 1000×500");
    CHECK(strstr(err.msg, "3:2") && strstr(err.msg, "1000×500"), "message: %s",
          err.msg);
    CHECK(wp_layout_face_size(wp_layout_find("vcross"), 300, 400, &n, &err) ==
                  WP_OK && n == 100,
          "vcross 300×400 has faces of 100");
    CHECK(wp_layout_face_size(wp_layout_find("exr"), 100, 601, &n, &err) ==
              WP_ERR_DATA,
          "exr 100×601");
    CHECK(wp_layout_face_size(wp_layout_find("faces"), 64, 64, &n, &err) ==
                  WP_OK && n == 64,
          "a face file");
    CHECK(wp_layout_face_size(wp_layout_find("faces"), 64, 32, &n, &err) ==
              WP_ERR_DATA,
          "a face file must be square");
    img = blank(100, 601);
    wp_image *faces[6];
    CHECK(wp_layout_split(img, wp_layout_find("exr"), faces, &err) ==
                  WP_ERR_DATA && faces[0] == NULL,
          "split of a wrong shape");
    wp_image_destroy(img);
}

static void test_meta(void)
{
    wp_error err;
    wp_meta m = {0};
    wp_meta_set(&m, "worldproj:layout", "3x2", &err);
    CHECK(wp_layout_to_meta(wp_layout_find("exr"), &m, &err) == WP_OK, "%s",
          err.msg);
    CHECK(wp_meta_get(&m, "envmap") && !strcmp(wp_meta_get(&m, "envmap"), "cube"),
          "exr: envmap cube");
    CHECK(!wp_meta_get(&m, "worldproj:layout"), "exr: no stale layout");
    CHECK(wp_layout_to_meta(wp_layout_find("hcross"), &m, &err) == WP_OK, "%s",
          err.msg);
    CHECK(!wp_meta_get(&m, "envmap"), "hcross: no envmap");
    CHECK(!strcmp(wp_meta_get(&m, "worldproj:layout"), "hcross") &&
              !strcmp(wp_meta_get(&m, "worldproj:projection"), "cube"),
          "hcross recorded");

    /* A custom layout survives join → detect. */
    wp_layout C, D;
    const int rot[6] = {3, 0, 2, 1, 0, 1};
    wp_layout_custom(&C, 3, 2, "udfblr", rot, &err);
    wp_image *faces[6], *img;
    for (int f = 0; f < 6; f++) {
        faces[f] = random_image(8, 8, 4);
        wp_meta_set(&faces[f]->meta, "envmap", "latlong", &err);
        wp_meta_set(&faces[f]->meta, "owner", "test", &err);
        snprintf(faces[f]->chname[3], WP_CHANNEL_NAME_SIZE, "alpha");
    }
    CHECK(wp_layout_join(faces, &C, &img, &err) == WP_OK, "%s", err.msg);
    CHECK(!wp_meta_get(&img->meta, "envmap"), "join drops envmap");
    CHECK(wp_meta_get(&img->meta, "owner") &&
              !strcmp(wp_meta_get(&img->meta, "owner"), "test"),
          "join keeps other metadata");
    CHECK(!strcmp(img->chname[3], "alpha") && img->alpha == 3,
          "join keeps channel names");
    CHECK(!strcmp(wp_meta_get(&img->meta, "worldproj:face-order"), "udfblr") &&
              !strcmp(wp_meta_get(&img->meta, "worldproj:face-rotation"),
                      "3,0,2,1,0,1"),
          "custom order and rotation recorded: %s %s",
          wp_meta_get(&img->meta, "worldproj:face-order"),
          wp_meta_get(&img->meta, "worldproj:face-rotation"));
    CHECK(wp_layout_detect(img, &D, &err) == WP_OK && same_cells(&C, &D),
          "custom layout detected back: %s", err.msg);
    wp_image *split[6];
    CHECK(wp_layout_split(img, &D, split, &err) == WP_OK, "%s", err.msg);
    for (int f = 0; f < 6; f++) {
        CHECK(split[f] && same_pixels(split[f], faces[f]), "face %d back", f);
        wp_image_destroy(split[f]);
        wp_image_destroy(faces[f]);
    }
    wp_image_destroy(img);

    /* Faces of different sizes. */
    for (int f = 0; f < 6; f++)
        faces[f] = random_image(f == 4 ? 7 : 8, 8, 3);
    CHECK(wp_layout_join(faces, wp_layout_find("6x1"), &img, &err) ==
                  WP_ERR_DATA && img == NULL,
          "join of unequal faces");
    for (int f = 0; f < 6; f++)
        wp_image_destroy(faces[f]);
}

/* Grids spelled cell by cell: the crosses come out as the table's rows,
 * every tee (up and down at any column of the ring l f r b, or left and
 * right at any row of the ring u f d b) joins all its seams, digits are the turns given, a padded tee
 * survives join → detect, and bad specs are refused. */
static void test_parse(void)
{
    wp_layout L, D;
    wp_error err;
    CHECK(wp_layout_parse(&L, "4x3:.u../lfrb/.d..", &err) == WP_OK, "%s", err.msg);
    CHECK(same_cells(&L, wp_layout_find("hcross")), "4x3:.u../lfrb/.d.. is hcross");
    CHECK(wp_layout_parse(&L, "3x4:.u./lfr/.d./.b.", &err) == WP_OK, "%s", err.msg);
    CHECK(same_cells(&L, wp_layout_find("vcross")), "3x4:.u./lfr/.d./.b. is vcross");
    for (int up = 0; up < 4; up++)
        for (int down = 0; down < 4; down++) {
            char spec[64], r0[5] = "....", r2[5] = "....";
            r0[up] = 'u';
            r2[down] = 'd';
            snprintf(spec, sizeof spec, "4x3:%s/lfrb/%s", r0, r2);
            int joined, pairs;
            CHECK(wp_layout_parse(&L, spec, &err) == WP_OK, "%s: %s", spec, err.msg);
            pairs = seams(&L, &joined);
            CHECK(pairs == 5 && joined == 5, "%s: %d of %d seams join", spec, joined, pairs);
        }
    /* Vertical tees: the ring u f d b down the middle, l and r beside
     * any of it. */
    const char *vtees[] = {"3x4:lu./.f./.d./.br", "3x4:.u./.f./ld./.br", "3x4:.ur/.f./.d./lb."};
    for (int k = 0; k < 3; k++) {
        int joined, pairs;
        CHECK(wp_layout_parse(&L, vtees[k], &err) == WP_OK, "%s: %s", vtees[k], err.msg);
        pairs = seams(&L, &joined);
        CHECK(pairs == 5 && joined == 5, "%s: %d of %d seams join", vtees[k], joined, pairs);
    }
    double d[3];
    wp_layout_parse(&L, "4x3:u.../lfrb/d...", &err);
    cell_dir_uv(&L.cell[WP_FACE_PZ], 0, -1, d);
    CHECK(d[1] > 0.5, "tee: the front stays upright");
    /* Digits are quarter turns from v360's orientation, as in
     * wp_layout_custom, and a face with one is not turned again. */
    const int rot[6] = {0, 0, 0, 0, 1, 0};
    CHECK(wp_layout_parse(&L, "3x2:r0l0u0/d0f1b0", &err) == WP_OK, "%s", err.msg);
    CHECK(wp_layout_custom(&D, 3, 2, "rludfb", rot, &err) == WP_OK &&
              same_cells(&L, &D), "3x2:r0l0u0/d0f1b0 is rludfb turned 0,0,0,0,1,0");
    /* Written and read back, padded. */
    CHECK(wp_layout_parse(&L, "4x3:...u/lfrb/..d.", &err) == WP_OK, "%s", err.msg);
    L.pad = 0.125;
    wp_image *faces[6], *img;
    for (int f = 0; f < 6; f++)
        faces[f] = random_image(8, 8, 3);
    CHECK(wp_layout_join(faces, &L, &img, &err) == WP_OK, "%s", err.msg);
    CHECK(wp_layout_detect(img, &D, &err) == WP_OK && same_cells(&L, &D) && D.pad == 0.125,
          "a padded tee detected back (pad %g): %s", D.pad, err.msg);
    for (int f = 0; f < 6; f++)
        wp_image_destroy(faces[f]);
    wp_image_destroy(img);
    const char *bad[] = {"4x3", "4x3:.u../lfrb", "4x3:.u../lfrb/.d..x", "4x3:.u../lfrx/.d..",
                         "4x3:.u../lfrb/.u..", "5x3:.u.../lfrb./.d...", "4x3:.u4../lfrb/.d..",
                         "4x3:.u../lfrbf/.d.."};
    for (size_t k = 0; k < sizeof bad / sizeof bad[0]; k++)
        CHECK(wp_layout_parse(&L, bad[k], &err) == WP_ERR_USAGE, "\"%s\" refused", bad[k]);
}

static void dir_rgb(const void *user, const double d[3], float *out)
{
    (void)user;
    for (int i = 0; i < 3; i++)
        out[i] = (float)d[i];
}

/* wp_envmap_render writes every face straight into its cell (or its
 * file): it must give exactly what rendering the faces and then joining
 * (or orienting) them gives, for every layout, a custom one included. */
static void test_render_in_place(void)
{
    wp_error err = {0};
    wp_source *src;
    CHECK(wp_source_create_fn(&src, 3, dir_rgb, NULL, &err) == WP_OK, "%s", err.msg);
    wp_proj cube;
    CHECK(wp_proj_init(&cube, &wp_proj_cube, 7, 7, &err) == WP_OK, "%s", err.msg);
    wp_resample_options ro;
    wp_resample_options_init(&ro);
    ro.threads = 1;
    wp_image *faces[6];
    for (int f = 0; f < 6; f++)
        CHECK(wp_image_create(&faces[f], 7, 7, 3, &err) == WP_OK, "%s", err.msg);
    CHECK(wp_resample(src, &cube, faces, &ro, &err) == WP_OK, "%s", err.msg);
    wp_layout custom;
    const int rot[6] = {1, 2, 3, 0, 1, 2};
    CHECK(wp_layout_custom(&custom, 3, 2, "fbudlr", rot, &err) == WP_OK, "%s", err.msg);
    const wp_layout *list[64];
    int count = 0;
    for (const wp_layout *const *all = wp_layout_all(); *all && count < 63; all++)
        list[count++] = *all;
    list[count++] = &custom;
    for (int k = 0; k < count; k++) {
        const wp_layout *L = list[k];
        wp_image *out[6] = {0}, *want[6] = {0};
        int n = 0, nw = L->separate ? 6 : 1;
        CHECK(wp_envmap_render(src, &cube, L, NULL, &ro, out, &n, &err) == WP_OK,
              "%s: %s", L->name, err.msg);
        CHECK(n == nw, "%s: %d images", L->name, n);
        for (int i = 0; i < nw; i++) {
            if (L->separate)
                wp_layout_orient_face(faces[i], L, i, true, &want[i], &err);
            else
                wp_layout_join(faces, L, &want[0], &err);
            bool same = out[i] && want[i] && out[i]->width == want[i]->width &&
                        out[i]->height == want[i]->height;
            for (int y = 0; same && y < want[i]->height; y++)
                same = memcmp(wp_image_pixel(out[i], 0, y), wp_image_pixel(want[i], 0, y),
                              sizeof(float) * want[i]->stride) == 0;
            CHECK(same, "%s: image %d differs from the joined faces", L->name, i);
            wp_image_destroy(out[i]);
            wp_image_destroy(want[i]);
        }
    }
    for (int f = 0; f < 6; f++)
        wp_image_destroy(faces[f]);
    wp_source_destroy(src);
}

int main(void)
{
    test_table();
    test_exr_strip();
    test_maps();
    test_labels();
    test_adjacency();
    test_gl_faces();
    test_custom();
    test_detect();
    test_meta();
    test_parse();
    test_render_in_place();
    return check_finish("test_layout");
}
