/* layout.c — the table of cube layouts, and moving faces in and out of them.
 *
 * A layout says, for each of the six faces, which cell of a cols × rows grid
 * of N × N cells holds it and which world vectors U, V point along the
 * cell's right and down: the cell shows direction F + u·U + v·V, with u, v ∈
 * [−1, 1] across it (F the face's axis). The in-memory face shows F + a·Uf +
 * b·Vf (ImfEnvmap orientation, wp_proj.h), so a = u (U·Uf) + v (V·Uf) and b
 * = u (U·Vf) + v (V·Vf). U and V are signed axes perpendicular to F, so this
 * is one of the eight symmetries of the square, and with pixel centres at u
 * = (2s + 1)/N − 1 it becomes an exact integer map from cell pixel (s, t) to
 * face pixel (x, y): x = x0 + xs·s + xt·t, y = y0 + ys·s + yt·t. Splitting
 * and joining are that permutation of pixels, nothing is resampled.
 *
 * Custom layouts are built the way FFmpeg's v360 reads in_forder/in_frot:
 * cell i (row by row) holds the face its letter names, in v360's own
 * orientation for that face turned clockwise rot[i] quarter turns.
 */
#include "wp_layout.h"
#include "proj/layout.h"

#include <ctype.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "wp_proj.h"

#define XP {1, 0, 0}
#define XN {-1, 0, 0}
#define YP {0, 1, 0}
#define YN {0, -1, 0}
#define ZP {0, 0, 1}
#define ZN {0, 0, -1}

#define CELL(f, c, r, u, v) [f] = {f, c, r, u, v}

/* The one table of every cube layout. Each row was checked against the
 * tool that defines the layout (tests/test_layout.c checks every row for
 * mirroring, coverage and edge adjacency; tests/test_layout_ffmpeg.c checks
 * the v360 rows pixel for pixel against ffmpeg).
 *
 * exr: ImfEnvmap.h's strip, the in-memory orientation itself.
 *
 * 6x1, 1x6, 3x2: FFmpeg v360's c6x1, c1x6, c3x2, face order "rludfb",
 * rotations 0. Found by running v360 (interp=near) from an equirectangular
 * image whose pixels hold their own direction by our latlong formula and
 * reading the directions back at each cell's centre, right and bottom. v360's
 * equirectangular images are ours pixel for pixel: its front is the centre
 * (+Z) and its right face `r` is to the right of the centre, our −X; the
 * round trip e → cube → e is exact to the interpolation. Per face:
 *
 *     letter  face  U (right)  V (down)
 *     r       −X    −Z         −Y        (as ImfEnvmap)
 *     l       +X    +Z         −Y        (as ImfEnvmap)
 *     u       +Y    −X         +Z        (ImfEnvmap turned 180°: front at the bottom)
 *     d       −Y    −X         −Z        (ImfEnvmap turned 180°: front at the top)
 *     f       +Z    −X         −Y        (as ImfEnvmap)
 *     b       −Z    +X         −Y        (as ImfEnvmap)
 *
 * vcross, hcross: HDRShop's crosses, folded so that every pair of touching
 * cells shares the cube edge between them: side faces upright, the up face
 * with the front at its bottom edge, the down face with the front at its
 * top; in the vertical cross the back hangs below the down face and is
 * therefore upside down (world up at the bottom of its square).
 *
 * faces: OpenGL / Khronos cube maps (OpenGL's "Selection of cube map
 * images": +rx: sc = −rz, tc = −ry; −rx: sc = +rz, tc = −ry; +ry: sc = +rx,
 * tc = +rz; −ry: sc = +rx, tc = −rz; +rz: sc = +rx, tc = −ry; −rz: sc =
 * −rx, tc = −ry; the file's first row at t = 0). OpenGL's cube world is
 * mirrored in x relative to ours (GL +X = our −X; GL +Z, the front, = our
 * +Z), which is what makes its faces unmirrored when seen from inside: the
 * file "px" holds our −X face, "nx" our +X, and the others keep their tag.
 * In our world the GL faces come out oriented exactly as v360's. For this
 * layout a cell's col is the index in wp_face_tag of the file holding the
 * face (row is 0).
 */
static const wp_layout layouts[] = {
    {"exr", 1, 6, false,
     {CELL(WP_FACE_PX, 0, 0, ZP, YN), CELL(WP_FACE_NX, 0, 1, ZN, YN),
      CELL(WP_FACE_PY, 0, 2, XP, ZN), CELL(WP_FACE_NY, 0, 3, XP, ZP),
      CELL(WP_FACE_PZ, 0, 4, XN, YN), CELL(WP_FACE_NZ, 0, 5, XP, YN)}, 0},
    {"6x1", 6, 1, false,
     {CELL(WP_FACE_NX, 0, 0, ZN, YN), CELL(WP_FACE_PX, 1, 0, ZP, YN),
      CELL(WP_FACE_PY, 2, 0, XN, ZP), CELL(WP_FACE_NY, 3, 0, XN, ZN),
      CELL(WP_FACE_PZ, 4, 0, XN, YN), CELL(WP_FACE_NZ, 5, 0, XP, YN)}, 0},
    {"1x6", 1, 6, false,
     {CELL(WP_FACE_NX, 0, 0, ZN, YN), CELL(WP_FACE_PX, 0, 1, ZP, YN),
      CELL(WP_FACE_PY, 0, 2, XN, ZP), CELL(WP_FACE_NY, 0, 3, XN, ZN),
      CELL(WP_FACE_PZ, 0, 4, XN, YN), CELL(WP_FACE_NZ, 0, 5, XP, YN)}, 0},
    {"3x2", 3, 2, false,
     {CELL(WP_FACE_NX, 0, 0, ZN, YN), CELL(WP_FACE_PX, 1, 0, ZP, YN),
      CELL(WP_FACE_PY, 2, 0, XN, ZP), CELL(WP_FACE_NY, 0, 1, XN, ZN),
      CELL(WP_FACE_PZ, 1, 1, XN, YN), CELL(WP_FACE_NZ, 2, 1, XP, YN)}, 0},
    {"vcross", 3, 4, false,
     {CELL(WP_FACE_PY, 1, 0, XN, ZP), CELL(WP_FACE_PX, 0, 1, ZP, YN),
      CELL(WP_FACE_PZ, 1, 1, XN, YN), CELL(WP_FACE_NX, 2, 1, ZN, YN),
      CELL(WP_FACE_NY, 1, 2, XN, ZN), CELL(WP_FACE_NZ, 1, 3, XN, YP)}, 0},
    {"hcross", 4, 3, false,
     {CELL(WP_FACE_PY, 1, 0, XN, ZP), CELL(WP_FACE_PX, 0, 1, ZP, YN),
      CELL(WP_FACE_PZ, 1, 1, XN, YN), CELL(WP_FACE_NX, 2, 1, ZN, YN),
      CELL(WP_FACE_NZ, 3, 1, XP, YN), CELL(WP_FACE_NY, 1, 2, XN, ZN)}, 0},
    {"faces", 1, 1, true,
     {CELL(WP_FACE_NX, 0, 0, ZN, YN), CELL(WP_FACE_PX, 1, 0, ZP, YN),
      CELL(WP_FACE_PY, 2, 0, XN, ZP), CELL(WP_FACE_NY, 3, 0, XN, ZN),
      CELL(WP_FACE_PZ, 4, 0, XN, YN), CELL(WP_FACE_NZ, 5, 0, XP, YN)}, 0},
};

#define NLAYOUTS (sizeof layouts / sizeof layouts[0])

const char *const wp_face_tag[6] = {"px", "nx", "py", "ny", "pz", "nz"};

static const char face_letters[] = "lrudfb"; /* indexed by face */

/* The in-memory orientation of each face (wp_proj.h). */
static const signed char mem_U[6][3] = {ZP, ZN, XP, XP, XN, XP};
static const signed char mem_V[6][3] = {YN, YN, ZN, ZP, YN, YN};

static const char *const layout_keys[] = {
    "envmap", "worldproj:projection", "worldproj:layout",
    "worldproj:face-order", "worldproj:face-rotation", "worldproj:cube-pad"};

const wp_layout *wp_layout_find(const char *name)
{
    for (size_t i = 0; i < NLAYOUTS; i++)
        if (strcmp(layouts[i].name, name) == 0)
            return &layouts[i];
    return NULL;
}

const wp_layout *const *wp_layout_all(void)
{
    static const wp_layout *const all[] = {
        &layouts[0], &layouts[1], &layouts[2], &layouts[3],
        &layouts[4], &layouts[5], &layouts[6], NULL};
    _Static_assert(sizeof all / sizeof all[0] == NLAYOUTS + 1,
                   "wp_layout_all lists every row of the table");
    return all;
}

static int dot(const signed char a[3], const signed char b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static void face_axis(int f, signed char F[3])
{
    F[0] = F[1] = F[2] = 0;
    F[f / 2] = (signed char)(f % 2 ? -1 : 1);
}

static bool is_axis(const signed char a[3])
{
    return abs(a[0]) + abs(a[1]) + abs(a[2]) == 1 &&
           (a[0] == 0 || a[1] == 0) && (a[1] == 0 || a[2] == 0) &&
           (a[0] == 0 || a[2] == 0);
}

/* Checks what split and join rely on: a face in every cell once, inside
 * the grid, and U, V signed axes spanning the face's plane. */
static wp_status check_layout(const wp_layout *L, wp_error *err)
{
    if (L->cols < 1 || L->rows < 1 || L->cols > 6 || L->rows > 6)
        return wp_error_set(err, WP_ERR_USAGE,
                            "layout %s: a %d×%d grid of faces is not a cube "
                            "layout", L->name, L->cols, L->rows);
    if (!(L->pad >= 0 && L->pad <= WP_LAYOUT_MAX_PAD))
        return wp_error_set(err, WP_ERR_USAGE,
                            "layout %s: a cube pad of %g is not a fraction of the "
                            "face from 0 to %g", L->name, L->pad, WP_LAYOUT_MAX_PAD);
    for (int f = 0; f < 6; f++) {
        const wp_layout_cell *c = &L->cell[f];
        signed char F[3];
        face_axis(f, F);
        if (c->face != f)
            return wp_error_set(err, WP_ERR_USAGE,
                                "layout %s: cell %d is not indexed by its face",
                                L->name, f);
        if (!is_axis(c->U) || !is_axis(c->V) || dot(c->U, F) != 0 ||
            dot(c->V, F) != 0 || dot(c->U, c->V) != 0)
            return wp_error_set(err, WP_ERR_USAGE,
                                "layout %s: face %s is not turned by quarter "
                                "turns and flips", L->name, wp_face_tag[f]);
        if (L->separate)
            continue;
        if (c->col < 0 || c->col >= L->cols || c->row < 0 || c->row >= L->rows)
            return wp_error_set(err, WP_ERR_USAGE,
                                "layout %s: face %s lies outside the %d×%d grid",
                                L->name, wp_face_tag[f], L->cols, L->rows);
        for (int g = 0; g < f; g++)
            if (L->cell[g].col == c->col && L->cell[g].row == c->row)
                return wp_error_set(err, WP_ERR_USAGE,
                                    "layout %s: two faces share cell (%d, %d)",
                                    L->name, c->col, c->row);
    }
    return WP_OK;
}

typedef struct cell_map {
    int x0, xs, xt; /* face x = x0 + xs·s + xt·t */
    int y0, ys, yt; /* face y = y0 + ys·s + yt·t */
} cell_map;

/* The exact map from a cell pixel (s, t) to the in-memory face pixel, for
 * faces of n × n. With S = 2s + 1 − n (so u = S/n) and A = ±S or ±T, the
 * face pixel is (A + n − 1)/2; the offset (n − 1)(1 − xs − xt)/2 is an
 * integer because exactly one of xs, xt is ±1. */
static cell_map make_map(const wp_layout_cell *c, int n)
{
    const signed char *Uf = mem_U[c->face], *Vf = mem_V[c->face];
    cell_map m;
    m.xs = dot(c->U, Uf);
    m.xt = dot(c->V, Uf);
    m.ys = dot(c->U, Vf);
    m.yt = dot(c->V, Vf);
    m.x0 = (n - 1) * (1 - m.xs - m.xt) / 2;
    m.y0 = (n - 1) * (1 - m.ys - m.yt) / 2;
    return m;
}


wp_status wp__layout_map(const wp_layout *L, int f, const wp_image *img,
                         wp__out_map *map, wp_error *err)
{
    wp_status s = check_layout(L, err);
    if (s != WP_OK)
        return s;
    const wp_layout_cell *c = &L->cell[f];
    int n = L->separate ? img->width : img->width / L->cols;
    int col = L->separate ? 0 : c->col, row = L->separate ? 0 : c->row;
    cell_map m = make_map(c, n);
    /* The inverse of a signed permutation is its transpose. */
    ptrdiff_t ch = img->channels, st = (ptrdiff_t)img->stride;
    ptrdiff_t s0 = -(ptrdiff_t)m.xs * m.x0 - (ptrdiff_t)m.ys * m.y0;
    ptrdiff_t t0 = -(ptrdiff_t)m.xt * m.x0 - (ptrdiff_t)m.yt * m.y0;
    map->base = img->data + ((ptrdiff_t)row * n + t0) * st + ((ptrdiff_t)col * n + s0) * ch;
    map->dx = m.xs * ch + m.xt * st;
    map->dy = m.ys * ch + m.yt * st;
    return WP_OK;
}

static void copy_pixel(float *dst, const float *src, int channels)
{
    memcpy(dst, src, (size_t)channels * sizeof(float));
}

/* The rotation of (U, V) by one clockwise quarter turn of the picture: what
 * was up (−V) now points right, what was right points down. */
static void turn_clockwise(signed char U[3], signed char V[3])
{
    for (int i = 0; i < 3; i++) {
        signed char u = U[i];
        U[i] = (signed char)-V[i];
        V[i] = u;
    }
}

static size_t count_dots(const char *s)
{
    size_t n = 0;
    for (; *s; s++)
        n += *s == '.';
    return n;
}

wp_status wp_layout_custom(wp_layout *out, int cols, int rows,
                           const char *order, const int rot[6], wp_error *err)
{
    bool grid12 = (cols == 4 && rows == 3) || (cols == 3 && rows == 4);
    if (!((cols == 6 && rows == 1) || (cols == 1 && rows == 6) ||
          (cols == 3 && rows == 2) || (cols == 2 && rows == 3) || grid12))
        return wp_error_set(err, WP_ERR_USAGE,
                            "a custom layout is a 6x1, 1x6, 3x2, 2x3, 4x3 or "
                            "3x4 grid of faces, not %dx%d", cols, rows);
    size_t cells = (size_t)(cols * rows);
    if (!order || strlen(order) != cells || count_dots(order) != cells - 6)
        return wp_error_set(err, WP_ERR_USAGE,
                            "face order \"%s\" must be %s", order ? order : "",
                            grid12 ? "twelve cells, six letters of rludfb and "
                                     "six '.' for empty cells"
                                   : "six letters of rludfb");
    const wp_layout *v360 = wp_layout_find("6x1");
    memset(out, 0, sizeof *out);
    snprintf(out->name, sizeof out->name, "custom");
    out->cols = cols;
    out->rows = rows;
    out->separate = false;
    bool seen[6] = {false};
    for (int i = 0, k = -1; i < (int)cells; i++) {
        if (order[i] == '.')
            continue;
        k++; /* rotations count the faces, not the empty cells */
        const char *p = strchr(face_letters, tolower((unsigned char)order[i]));
        if (!p || !*p)
            return wp_error_set(err, WP_ERR_USAGE,
                                "face order \"%s\": '%c' is not one of rludfb",
                                order, order[i]);
        int f = (int)(p - face_letters);
        if (seen[f])
            return wp_error_set(err, WP_ERR_USAGE,
                                "face order \"%s\" names '%c' twice", order,
                                order[i]);
        seen[f] = true;
        wp_layout_cell *c = &out->cell[f];
        *c = v360->cell[f];
        c->col = i % cols;
        c->row = i / cols;
        int r = rot ? rot[k] : 0;
        if (r < 0 || r > 3)
            return wp_error_set(err, WP_ERR_USAGE,
                                "face rotation %d of face %d is not 0, 1, 2 or "
                                "3 quarter turns", r, k);
        for (int k = 0; k < r; k++)
            turn_clockwise(c->U, c->V);
    }
    return WP_OK;
}

static bool same(const signed char a[3], const signed char b[3])
{
    return a[0] == b[0] && a[1] == b[1] && a[2] == b[2];
}

static bool opposite(const signed char a[3], const signed char b[3])
{
    return a[0] == -b[0] && a[1] == -b[1] && a[2] == -b[2];
}

/* Whether cell a, left of (dx = 1) or above (dx = 0) cell b, shares its
 * cube edge with b there: the face beyond a's right (bottom) side is b's
 * and the other way round, and the edge runs the same way in both. */
static bool joins(const wp_layout_cell *a, const wp_layout_cell *b, bool dx)
{
    signed char Fa[3], Fb[3];
    face_axis(a->face, Fa);
    face_axis(b->face, Fb);
    if (dx)
        return same(a->U, Fb) && opposite(b->U, Fa) && same(a->V, b->V);
    return same(a->V, Fb) && opposite(b->V, Fa) && same(a->U, b->U);
}

/* The number of decided cells beside cell c (face f) that it joins. */
static int joined(const wp_layout *L, const int at[12], const bool decided[6], int f)
{
    const wp_layout_cell *c = &L->cell[f];
    static const int step[4][2] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}};
    int n = 0;
    for (int k = 0; k < 4; k++) {
        int col = c->col + step[k][0], row = c->row + step[k][1];
        if (col < 0 || col >= L->cols || row < 0 || row >= L->rows)
            continue;
        int g = at[row * L->cols + col];
        if (g < 0 || !decided[g])
            continue;
        const wp_layout_cell *d = &L->cell[g];
        n += k % 2 == 0 ? joins(c, d, k == 0) : joins(d, c, k == 1);
    }
    return n;
}

wp_status wp_layout_parse(wp_layout *out, const char *spec, wp_error *err)
{
    int cols, rows, used = 0; /* %n is left alone when the ':' is missing */
    if (sscanf(spec, "%dx%d:%n", &cols, &rows, &used) != 2 || used == 0 ||
        cols < 1 || rows < 1 || cols * rows > 12)
        return wp_error_set(err, WP_ERR_USAGE,
                            "layout \"%s\" is not COLSxROWS:ROW/ROW/... (e.g. "
                            "4x3:.u../lfrb/.d..)", spec);
    char order[13];
    int rot[6] = {0}, faces = 0, cells = 0, row = 0, col = 0;
    bool given[6] = {false};
    for (const char *p = spec + used;; p++) {
        if (*p == '/' || *p == '\0') {
            if (col != cols)
                return wp_error_set(err, WP_ERR_USAGE,
                                    "layout \"%s\": row %d has %d cells, not %d",
                                    spec, row + 1, col, cols);
            row++;
            col = 0;
            if (*p == '\0')
                break;
            continue;
        }
        if (row >= rows || col >= cols)
            return wp_error_set(err, WP_ERR_USAGE, "layout \"%s\": more than %d×%d cells",
                                spec, cols, rows);
        const char *letter = strchr(face_letters, *p);
        if (*p != '.' && (!letter || !*p))
            return wp_error_set(err, WP_ERR_USAGE,
                                "layout \"%s\": '%c' is not a face letter (rludfb), a "
                                "quarter-turn digit after one, or '.'", spec, *p);
        order[cells++] = *p;
        col++;
        if (*p == '.')
            continue;
        if (faces == 6)
            return wp_error_set(err, WP_ERR_USAGE, "layout \"%s\": more than six faces",
                                spec);
        if (p[1] >= '0' && p[1] <= '3') {
            rot[faces] = p[1] - '0';
            given[letter - face_letters] = true;
            p++;
        }
        faces++;
    }
    if (row != rows)
        return wp_error_set(err, WP_ERR_USAGE, "layout \"%s\": %d rows, not %d", spec, row,
                            rows);
    order[cells] = '\0';
    wp_status s = wp_layout_custom(out, cols, rows, order, rot, err);
    if (s != WP_OK)
        return s;
    /* Faces without a digit, turned to join their decided neighbours,
     * from the ones with a digit (or the front, upright) outwards. */
    int at[12];
    for (int i = 0; i < 12; i++)
        at[i] = -1;
    for (int f = 0; f < 6; f++)
        at[out->cell[f].row * cols + out->cell[f].col] = f;
    bool decided[6];
    bool any = false;
    for (int f = 0; f < 6; f++)
        any |= decided[f] = given[f];
    if (!any)
        decided[WP_FACE_PZ] = true;
    for (bool grew = true; grew;) {
        grew = false;
        int best = -1, best_n = 0;
        wp_layout_cell best_cell;
        for (int f = 0; f < 6; f++) {
            if (decided[f])
                continue;
            wp_layout_cell keep = out->cell[f];
            for (int r = 0; r < 4; r++) {
                int n = joined(out, at, decided, f);
                if (n > best_n) {
                    best = f;
                    best_n = n;
                    best_cell = out->cell[f];
                }
                turn_clockwise(out->cell[f].U, out->cell[f].V);
            }
            out->cell[f] = keep;
        }
        if (best >= 0) {
            out->cell[best] = best_cell;
            decided[best] = grew = true;
        }
    }
    return WP_OK;
}

void wp__layout_turn(wp_layout_cell *c)
{
    turn_clockwise(c->U, c->V);
}

/* Where, in cell c of face f, the pixel `depth` steps in from the border
 * that faces the axis G lies, at step k of n along the axis H: the cell
 * shows F + u·U + v·V, so the border towards G is the side where U or V is
 * G, and k runs along whichever of U, V is ±H. */
static void edge_pixel(const wp_layout_cell *c, const signed char G[3],
                       const signed char H[3], int n, int k, int depth,
                       int *x, int *y)
{
    int du = dot(G, c->U), dv = dot(G, c->V);
    int hu = dot(H, c->U), hv = dot(H, c->V);
    int s = du > 0 ? n - 1 - depth : du < 0 ? depth : hu > 0 ? k : n - 1 - k;
    int t = dv > 0 ? n - 1 - depth : dv < 0 ? depth : hv > 0 ? k : n - 1 - k;
    *x = c->col * n + s;
    *y = c->row * n + t;
}

static double compress(float v)
{
    return v >= 0 ? log1p(v) : -log1p(-v);
}

static double pixel_diff(const wp_image *img, int x0, int y0, int x1, int y1)
{
    const float *p = wp_image_pixel(img, x0, y0), *q = wp_image_pixel(img, x1, y1);
    double d = 0;
    int used = 0;
    for (int ch = 0; ch < img->channels && used < 3; ch++) {
        if (ch == img->alpha)
            continue;
        d += fabs(compress(p[ch]) - compress(q[ch]));
        used++;
    }
    return d;
}

void wp__layout_edge(const wp_image *img, int n, const wp_layout_cell *a,
                     const wp_layout_cell *b, int samples, double *cross,
                     double *within)
{
    signed char F[3], G[3], H[3] = {0, 0, 0};
    face_axis(a->face, F);
    face_axis(b->face, G);
    H[3 - a->face / 2 - b->face / 2] = 1; /* the edge's own axis */
    int step = samples > 0 && n > samples ? (n + samples - 1) / samples : 1;
    for (int k = step / 2; k < n; k += step) {
        int ax, ay, bx, by, ax1, ay1, bx1, by1;
        edge_pixel(a, G, H, n, k, 0, &ax, &ay);
        edge_pixel(a, G, H, n, k, n > 1, &ax1, &ay1);
        edge_pixel(b, F, H, n, k, 0, &bx, &by);
        edge_pixel(b, F, H, n, k, n > 1, &bx1, &by1);
        *cross += pixel_diff(img, ax, ay, bx, by);
        *within += 0.5 * (pixel_diff(img, ax, ay, ax1, ay1) +
                          pixel_diff(img, bx, by, bx1, by1));
    }
}

wp_status wp_layout_continuity(const wp_image *img, const wp_layout *L,
                               int samples, double *score, wp_error *err)
{
    *score = NAN;
    int n;
    wp_status s = L->separate ? wp_error_set(err, WP_ERR_USAGE,
                                             "the %s layout is six files, not "
                                             "one image", L->name)
                              : check_layout(L, err);
    if (s == WP_OK)
        s = wp_layout_face_size(L, img->width, img->height, &n, err);
    if (s != WP_OK)
        return s;
    double cross = 0, within = 0;
    for (int f = 0; f < 6; f++)
        for (int g = f + 1; g < 6; g++)
            if (f / 2 != g / 2)
                wp__layout_edge(img, n, &L->cell[f], &L->cell[g], samples,
                                &cross, &within);
    if (within > 0)
        *score = cross / within;
    else if (cross > 0)
        *score = INFINITY;
    return WP_OK;
}

/* Parses "0,1,0,0,2,0" (or FFmpeg's "010020"). */
static bool parse_rotation(const char *s, int rot[6])
{
    int n = 0;
    size_t len = strlen(s);
    if (len == 6 && strspn(s, "0123") == 6) {
        for (int i = 0; i < 6; i++)
            rot[i] = s[i] - '0';
        return true;
    }
    const char *p = s;
    while (n < 6) {
        while (*p == ' ')
            p++;
        if (*p < '0' || *p > '3')
            return false;
        rot[n++] = *p++ - '0';
        while (*p == ' ')
            p++;
        if (n < 6) {
            if (*p != ',')
                return false;
            p++;
        }
    }
    return *p == '\0';
}

static wp_status custom_from_meta(const wp_image *img, wp_layout *out,
                                  wp_error *err)
{
    const char *order = wp_meta_get(&img->meta, "worldproj:face-order");
    const char *rs = wp_meta_get(&img->meta, "worldproj:face-rotation");
    int rot[6] = {0};
    if (!order)
        return wp_error_set(err, WP_ERR_DATA,
                            "a custom cube layout without "
                            "worldproj:face-order");
    if (rs && !parse_rotation(rs, rot))
        return wp_error_set(err, WP_ERR_DATA,
                            "worldproj:face-rotation \"%s\" is not six "
                            "quarter-turn counts 0-3", rs);
    long w = img->width, h = img->height;
    int cols, rows;
    if (w == 6 * h)
        cols = 6, rows = 1;
    else if (h == 6 * w)
        cols = 1, rows = 6;
    else if (2 * w == 3 * h)
        cols = 3, rows = 2;
    else if (3 * w == 2 * h)
        cols = 2, rows = 3;
    else if (3 * w == 4 * h)
        cols = 4, rows = 3;
    else if (4 * w == 3 * h)
        cols = 3, rows = 4;
    else
        return wp_error_set(err, WP_ERR_DATA,
                            "a custom cube layout of %ld×%ld: width:height "
                            "must be 6:1, 1:6, 3:2, 2:3, 4:3 or 3:4", w, h);
    wp_error why;
    if (wp_layout_custom(out, cols, rows, order, rot, &why) != WP_OK)
        return wp_error_set(err, WP_ERR_DATA, "worldproj:face-order: %s",
                            why.msg);
    return WP_OK;
}

static wp_status detect_layout(const wp_image *img, wp_layout *out, wp_error *err);

wp_status wp_layout_detect(const wp_image *img, wp_layout *out, wp_error *err)
{
    wp_status s = detect_layout(img, out, err);
    const char *pad = wp_meta_get(&img->meta, "worldproj:cube-pad");
    if (s != WP_OK || !pad)
        return s;
    char *end;
    double v = strtod(pad, &end);
    if (end == pad || *end || !(v >= 0 && v <= WP_LAYOUT_MAX_PAD))
        return wp_error_set(err, WP_ERR_DATA,
                            "worldproj:cube-pad \"%s\" is not a fraction of the "
                            "face from 0 to %g (--in-pad gives another)", pad,
                            WP_LAYOUT_MAX_PAD);
    out->pad = v;
    return WP_OK;
}

static wp_status detect_layout(const wp_image *img, wp_layout *out, wp_error *err)
{
    const char *env = wp_meta_get(&img->meta, "envmap");
    if (env && strcmp(env, "cube") == 0) {
        *out = *wp_layout_find("exr");
        return WP_OK;
    }
    const char *name = wp_meta_get(&img->meta, "worldproj:layout");
    if (name) {
        if (strcmp(name, "custom") == 0)
            return custom_from_meta(img, out, err);
        const wp_layout *L = wp_layout_find(name);
        if (!L)
            return wp_error_set(err, WP_ERR_DATA,
                                "unknown cube layout \"%s\" in "
                                "worldproj:layout", name);
        *out = *L;
        return WP_OK;
    }
    if (env)
        return wp_error_set(err, WP_ERR_DATA,
                            "the image is marked envmap = %s, not a cube", env);
    long w = img->width, h = img->height;
    const char *found = NULL;
    if (w > 0 && h == 6 * w)
        found = "exr";
    else if (h > 0 && w == 6 * h)
        found = "6x1";
    else if (h > 0 && 2 * w == 3 * h)
        found = "3x2";
    else if (h > 0 && 4 * w == 3 * h)
        found = "vcross";
    else if (h > 0 && 3 * w == 4 * h)
        found = "hcross";
    if (!found)
        return wp_error_set(err, WP_ERR_DATA,
                            "no cube layout is %ld×%ld: width:height must be "
                            "1:6 (exr), 6:1 (6x1), 3:2 (3x2), 3:4 (vcross) or "
                            "4:3 (hcross)", w, h);
    *out = *wp_layout_find(found);
    return WP_OK;
}

wp_status wp_layout_face_size(const wp_layout *L, int width, int height, int *n,
                              wp_error *err)
{
    *n = 0;
    if (L->cols < 1 || L->rows < 1)
        return wp_error_set(err, WP_ERR_USAGE, "layout %s has no cells",
                            L->name);
    if (width <= 0 || height <= 0 || width % L->cols != 0 ||
        height % L->rows != 0 || width / L->cols != height / L->rows) {
        if (L->separate)
            return wp_error_set(err, WP_ERR_DATA,
                                "a face of the %s layout must be square, "
                                "got %d×%d", L->name, width, height);
        return wp_error_set(err, WP_ERR_DATA,
                            "a %s layout needs width:height = %d:%d (%dN×%dN), "
                            "got %d×%d", L->name, L->cols, L->rows, L->cols,
                            L->rows, width, height);
    }
    *n = width / L->cols;
    return WP_OK;
}

static void destroy_faces(wp_image *faces[6])
{
    for (int f = 0; f < 6; f++) {
        wp_image_destroy(faces[f]);
        faces[f] = NULL;
    }
}

wp_status wp_layout_split(const wp_image *img, const wp_layout *L,
                          wp_image *faces[6], wp_error *err)
{
    for (int f = 0; f < 6; f++)
        faces[f] = NULL;
    if (L->separate)
        return wp_error_set(err, WP_ERR_USAGE,
                            "the %s layout is six files: orient each with "
                            "wp_layout_orient_face", L->name);
    wp_status s = check_layout(L, err);
    int n;
    if (s == WP_OK)
        s = wp_layout_face_size(L, img->width, img->height, &n, err);
    /* Padded, so that a source can take the faces as they are. */
    for (int f = 0; s == WP_OK && f < 6; f++)
        s = wp_image_create_padded_like(&faces[f], img, n, n, WP_IMAGE_PAD, err);
    if (s != WP_OK) {
        destroy_faces(faces);
        return s;
    }
    for (int f = 0; f < 6; f++) {
        const wp_layout_cell *c = &L->cell[f];
        cell_map m = make_map(c, n);
        for (int t = 0; t < n; t++) {
            const float *src = wp_image_pixel(img, c->col * n, c->row * n + t);
            for (int sx = 0; sx < n; sx++)
                copy_pixel(wp_image_pixel(faces[f], m.x0 + m.xs * sx + m.xt * t,
                                          m.y0 + m.ys * sx + m.yt * t),
                           src + (size_t)sx * (size_t)img->channels,
                           img->channels);
        }
    }
    return WP_OK;
}

wp_status wp_layout_join(wp_image *const faces[6], const wp_layout *L,
                         wp_image **out, wp_error *err)
{
    *out = NULL;
    if (L->separate)
        return wp_error_set(err, WP_ERR_USAGE,
                            "the %s layout is six files: orient each with "
                            "wp_layout_orient_face", L->name);
    wp_status s = check_layout(L, err);
    if (s != WP_OK)
        return s;
    int n = faces[0]->width;
    for (int f = 0; f < 6; f++) {
        const wp_image *g = faces[f];
        if (g->width != n || g->height != n)
            return wp_error_set(err, WP_ERR_DATA,
                                "cube face %s is %d×%d, expected %d×%d like "
                                "face %s", wp_face_tag[f], g->width, g->height,
                                n, n, wp_face_tag[0]);
        if (g->channels != faces[0]->channels)
            return wp_error_set(err, WP_ERR_DATA,
                                "cube face %s has %d channels, face %s has %d",
                                wp_face_tag[f], g->channels, wp_face_tag[0],
                                faces[0]->channels);
    }
    if (n > INT_MAX / L->cols || n > INT_MAX / L->rows)
        return wp_error_set(err, WP_ERR_DATA, "cube faces of %d×%d are too "
                            "large for a %d×%d layout", n, n, L->cols, L->rows);
    wp_image *img;
    s = wp_image_create_like(&img, faces[0], L->cols * n, L->rows * n, err);
    if (s != WP_OK)
        return s;
    for (size_t k = 0; k < sizeof layout_keys / sizeof layout_keys[0]; k++)
        wp_meta_remove(&img->meta, layout_keys[k]);
    s = wp_layout_to_meta(L, &img->meta, err);
    if (s != WP_OK) {
        wp_image_destroy(img);
        return s;
    }
    for (int f = 0; f < 6; f++) {
        const wp_layout_cell *c = &L->cell[f];
        cell_map m = make_map(c, n);
        for (int t = 0; t < n; t++) {
            float *dst = wp_image_pixel(img, c->col * n, c->row * n + t);
            for (int sx = 0; sx < n; sx++)
                copy_pixel(dst + (size_t)sx * (size_t)img->channels,
                           wp_image_pixel(faces[f], m.x0 + m.xs * sx + m.xt * t,
                                          m.y0 + m.ys * sx + m.yt * t),
                           img->channels);
        }
    }
    *out = img;
    return WP_OK;
}

wp_status wp_layout_orient_face(const wp_image *face, const wp_layout *L, int f,
                                bool to_file, wp_image **out, wp_error *err)
{
    *out = NULL;
    if (f < 0 || f > 5)
        return wp_error_set(err, WP_ERR_USAGE, "cube face %d does not exist", f);
    wp_status s = check_layout(L, err);
    if (s != WP_OK)
        return s;
    if (face->width != face->height)
        return wp_error_set(err, WP_ERR_DATA,
                            "a cube face must be square, got %d×%d",
                            face->width, face->height);
    int n = face->width;
    wp_image *img;
    s = wp_image_create_like(&img, face, n, n, err);
    if (s != WP_OK)
        return s;
    cell_map m = make_map(&L->cell[f], n);
    for (int t = 0; t < n; t++)
        for (int sx = 0; sx < n; sx++) {
            float *file = to_file ? wp_image_pixel(img, sx, t)
                                  : wp_image_pixel(face, sx, t);
            float *mem = wp_image_pixel(to_file ? face : img,
                                        m.x0 + m.xs * sx + m.xt * t,
                                        m.y0 + m.ys * sx + m.yt * t);
            if (to_file)
                copy_pixel(file, mem, face->channels);
            else
                copy_pixel(mem, file, face->channels);
        }
    *out = img;
    return WP_OK;
}

/* The face order and rotations of a custom layout, recovered from its cells
 * against v360's orientation of each face: one letter per cell, row by
 * row ('.' for an empty cell of a 4x3 or 3x4 grid), and one rotation per
 * face in the order the letters come. */
static wp_status describe_custom(const wp_layout *L, char order[13],
                                 char rotation[16], wp_error *err)
{
    const wp_layout *v360 = wp_layout_find("6x1");
    int cells = L->cols * L->rows, turns[12];
    if (cells > 12)
        return wp_error_set(err, WP_ERR_USAGE, "layout %s: too many cells",
                            L->name);
    memset(order, '.', (size_t)cells);
    order[cells] = '\0';
    for (int f = 0; f < 6; f++) {
        const wp_layout_cell *c = &L->cell[f];
        int i = c->row * L->cols + c->col;
        if (i < 0 || i >= cells)
            return wp_error_set(err, WP_ERR_USAGE,
                                "layout %s: face %s lies outside the grid",
                                L->name, wp_face_tag[f]);
        signed char U[3], V[3];
        memcpy(U, v360->cell[f].U, 3);
        memcpy(V, v360->cell[f].V, 3);
        int r = 0;
        while (r < 4 && (memcmp(U, c->U, 3) != 0 || memcmp(V, c->V, 3) != 0)) {
            turn_clockwise(U, V);
            r++;
        }
        if (r == 4)
            return wp_error_set(err, WP_ERR_USAGE,
                                "layout %s: face %s is mirrored, which face "
                                "rotations cannot describe", L->name,
                                wp_face_tag[f]);
        order[i] = face_letters[f];
        turns[i] = r;
    }
    for (int i = 0, k = 0; i < cells; i++)
        if (order[i] != '.') {
            rotation[2 * k] = (char)('0' + turns[i]);
            rotation[2 * k + 1] = k < 5 ? ',' : '\0';
            k++;
        }
    return WP_OK;
}

wp_status wp_layout_to_meta(const wp_layout *L, wp_meta *meta, wp_error *err)
{
    for (size_t k = 0; k < sizeof layout_keys / sizeof layout_keys[0]; k++)
        wp_meta_remove(meta, layout_keys[k]);
    if (L->pad != 0) {
        char v[32];
        snprintf(v, sizeof v, "%.9g", L->pad);
        wp_status s = wp_meta_set(meta, "worldproj:cube-pad", v, err);
        if (s != WP_OK)
            return s;
    }
    if (strcmp(L->name, "exr") == 0)
        return wp_meta_set(meta, "envmap", "cube", err);
    wp_status s = wp_meta_set(meta, "worldproj:projection", "cube", err);
    if (s != WP_OK)
        return s;
    if (wp_layout_find(L->name))
        return wp_meta_set(meta, "worldproj:layout", L->name, err);
    s = wp_meta_set(meta, "worldproj:layout", "custom", err);
    if (s != WP_OK)
        return s;
    char order[13], rotation[16];
    s = describe_custom(L, order, rotation, err);
    if (s == WP_OK)
        s = wp_meta_set(meta, "worldproj:face-order", order, err);
    if (s == WP_OK)
        s = wp_meta_set(meta, "worldproj:face-rotation", rotation, err);
    return s;
}
