/* test_identify.c — identification from the pixels alone (identify.c).
 *
 * Direction-encoded cubes (each pixel holds its own direction) are joined
 * into every layout in every common face order, with every face turned by
 * chosen and by pseudo-random quarter turns, written without metadata and
 * identified: the layout found must be the one joined, cell for cell. The
 * OpenEXR strip and v360's 1x6 strip of the same cube come out apart; a
 * constant image and images of no projection's shape are refused with the
 * options that name what they are; a 2:1 panorama is a latlong, a 3 × 1
 * or 1 × 1 image is not. Then the real files of ../shared/data (Hazelden's
 * labelled layouts, Debevec's crosses, OpenEXR's strip as JPEG, the Humus
 * faces joined into a strip, panoramas) must be identified as their
 * MANIFEST says.
 *
 * With file names as arguments it prints what each is and exits.
 */
#include <string.h>

#include "check.h"
#include "worldproj.h"

/* Six n × n faces in memory orientation holding their directions, as the
 * cube projection gives them. */
static void direction_faces(int n, wp_image *faces[6])
{
    wp_error err;
    wp_proj cube;
    if (wp_proj_init(&cube, &wp_proj_cube, n, n, &err) != WP_OK)
        exit(1);
    for (int f = 0; f < 6; f++) {
        if (wp_image_create(&faces[f], n, n, 3, &err) != WP_OK)
            exit(1);
        for (int y = 0; y < n; y++)
            for (int x = 0; x < n; x++) {
                double d[3];
                wp_proj_to_dir(&cube, f, x + 0.5, y + 0.5, d, NULL);
                float *p = wp_image_pixel(faces[f], x, y);
                for (int i = 0; i < 3; i++)
                    p[i] = (float)((d[i] + 1) / 2);
            }
    }
}

static void strip_meta(wp_image *img)
{
    const char *keys[] = {"envmap", "worldproj:projection", "worldproj:layout",
                          "worldproj:face-order", "worldproj:face-rotation"};
    for (int i = 0; i < 5; i++)
        wp_meta_remove(&img->meta, keys[i]);
}

static bool same_cells(const wp_layout *a, const wp_layout *b)
{
    if (a->cols != b->cols || a->rows != b->rows)
        return false;
    for (int f = 0; f < 6; f++)
        if (a->cell[f].col != b->cell[f].col || a->cell[f].row != b->cell[f].row ||
            memcmp(a->cell[f].U, b->cell[f].U, 3) || memcmp(a->cell[f].V, b->cell[f].V, 3))
            return false;
    return true;
}

/* Joins the faces in L, identifies the result, and checks it is L. */
static void check_layout(wp_image *faces[6], const wp_layout *L, const char *what)
{
    wp_image *img;
    wp_error err = {0};
    if (wp_layout_join(faces, L, &img, &err) != WP_OK) {
        CHECK(0, "%s: join: %s", what, err.msg);
        return;
    }
    strip_meta(img);
    wp_envmap_identity id;
    wp_status s = wp_envmap_identify_image(img, NULL, NULL, &id, &err);
    CHECK(s == WP_OK, "%s: not identified: %s", what, err.msg);
    if (s == WP_OK) {
        CHECK(id.kind.cls == &wp_proj_cube && same_cells(&id.kind.layout, L),
              "%s: identified as %s", what, id.cand[0].name);
        CHECK(strcmp(id.how, "content") == 0, "%s: how %s", what, id.how);
    }
    wp_image_destroy(img);
}

static unsigned rng = 12345;
static int next_rand(void)
{
    rng = rng * 1103515245u + 12345u;
    return (int)((rng >> 16) & 0x7fff);
}

static void test_synthetic(void)
{
    wp_image *faces[6];
    direction_faces(32, faces);
    for (const wp_layout *const *all = wp_layout_all(); *all; all++)
        if (!(*all)->separate)
            check_layout(faces, *all, (*all)->name);
    /* Every common face order in every grid shape, turned. */
    static const char *const orders[] = {"rludfb", "lrudfb", "frblud"};
    static const int shapes[4][2] = {{6, 1}, {1, 6}, {3, 2}, {2, 3}};
    int tried = 0;
    for (int o = 0; o < 3; o++)
        for (int sh = 0; sh < 4; sh++)
            for (int t = 0; t < 10; t++) {
                int rot[6];
                for (int i = 0; i < 6; i++)
                    rot[i] = t == 0 ? 0 : t <= 4 ? (t - 1 + i) % 4 : next_rand() % 4;
                wp_layout L;
                wp_error err;
                if (wp_layout_custom(&L, shapes[sh][0], shapes[sh][1], orders[o], rot,
                                     &err) != WP_OK) {
                    CHECK(0, "custom: %s", err.msg);
                    continue;
                }
                char what[96];
                snprintf(what, sizeof what, "%dx%d %s rotation %d%d%d%d%d%d",
                         shapes[sh][0], shapes[sh][1], orders[o], rot[0], rot[1],
                         rot[2], rot[3], rot[4], rot[5]);
                check_layout(faces, &L, what);
                tried++;
            }
    /* Crosses and tees: up and down beside any cell of the ring. */
    for (int v = 0; v < 2; v++)
        for (int a = 0; a < 4; a++)
            for (int b = 0; b < 4; b++) {
                char order[13];
                memset(order, '.', 12);
                order[12] = '\0';
                if (!v) {
                    memcpy(order + 4, "lfrb", 4);
                    order[a] = 'u';
                    order[8 + b] = 'd';
                } else {
                    for (int r = 0; r < 4; r++)
                        order[3 * r + 1] = "ufdb"[r];
                    order[3 * a] = 'l';
                    order[3 * b + 2] = 'r';
                }
                int rot[6];
                for (int i = 0; i < 6; i++)
                    rot[i] = next_rand() % 4;
                wp_layout L;
                wp_error err;
                if (wp_layout_custom(&L, v ? 3 : 4, v ? 4 : 3, order, rot, &err) != WP_OK) {
                    CHECK(0, "custom %s: %s", order, err.msg);
                    continue;
                }
                check_layout(faces, &L, order);
                tried++;
            }
    printf("synthetic: %d custom layouts identified\n", tried);

    /* OpenEXR's strip and v360's c1x6 of the same cube, told apart. */
    wp_envmap_identity id;
    wp_error err = {0};
    wp_image *exr, *v360;
    if (wp_layout_join(faces, wp_layout_find("exr"), &exr, &err) == WP_OK &&
        wp_layout_join(faces, wp_layout_find("1x6"), &v360, &err) == WP_OK) {
        strip_meta(exr);
        strip_meta(v360);
        CHECK(wp_envmap_identify_image(exr, NULL, NULL, &id, &err) == WP_OK &&
                  strcmp(id.kind.layout.name, "exr") == 0,
              "the exr strip: %s", err.msg);
        CHECK(wp_envmap_identify_image(v360, NULL, NULL, &id, &err) == WP_OK &&
                  strcmp(id.kind.layout.name, "1x6") == 0,
              "the 1x6 strip: %s", err.msg);
        /* Named, the caller's layout wins over the content. */
        CHECK(wp_envmap_identify_image(v360, "cube", wp_layout_find("exr"), &id, &err) == WP_OK &&
                  strcmp(id.kind.layout.name, "exr") == 0 && strcmp(id.how, "named") == 0,
              "a named layout is taken");
        /* A cube named without its layout: the content gives the layout. */
        CHECK(wp_envmap_identify_image(v360, "cube", NULL, &id, &err) == WP_OK &&
                  strcmp(id.kind.layout.name, "1x6") == 0,
              "--from cube alone: %s", err.msg);
        wp_image_destroy(exr);
        wp_image_destroy(v360);
    }
    for (int f = 0; f < 6; f++)
        wp_image_destroy(faces[f]);
}

static void test_refusals(void)
{
    /* Every shape but 2:1, where the shape alone says latlong. */
    static const int sizes[][2] = {{64, 48}, {48, 64}, {192, 32}, {32, 192}, {96, 64},
                                   {64, 96}, {64, 64}};
    wp_error err = {0};
    for (size_t i = 0; i < sizeof sizes / sizeof sizes[0]; i++) {
        wp_image *img;
        if (wp_image_create(&img, sizes[i][0], sizes[i][1], 3, &err) != WP_OK)
            exit(1);
        for (int y = 0; y < img->height; y++)
            for (int x = 0; x < img->width; x++)
                for (int c = 0; c < 3; c++)
                    wp_image_pixel(img, x, y)[c] = 0.5f;
        wp_envmap_identity id;
        wp_status s = wp_envmap_identify_image(img, NULL, NULL, &id, &err);
        CHECK(s == WP_ERR_DATA, "constant %dx%d: status %d", sizes[i][0], sizes[i][1], s);
        CHECK(strstr(err.msg, "--from") != NULL, "constant %dx%d: message names no option: %s",
              sizes[i][0], sizes[i][1], err.msg);
        printf("constant %dx%d: %s\n", sizes[i][0], sizes[i][1], err.msg);
        wp_image_destroy(img);
    }
    wp_image *flat;
    if (wp_image_create(&flat, 128, 64, 3, &err) == WP_OK) {
        wp_envmap_identity id;
        CHECK(wp_envmap_identify_image(flat, NULL, NULL, &id, &err) == WP_OK &&
                  id.kind.cls == &wp_proj_latlong,
              "a uniform 2:1 image: %s", err.msg);
        wp_image_destroy(flat);
    }
    /* No projection's shape; and the 2:1 tolerance is relative. */
    static const int odd[][2] = {{1, 1}, {3, 1}, {5, 2}, {100, 37}};
    for (size_t i = 0; i < sizeof odd / sizeof odd[0]; i++) {
        wp_image *img;
        if (wp_image_create(&img, odd[i][0], odd[i][1], 3, &err) != WP_OK)
            exit(1);
        for (int y = 0; y < img->height; y++)
            for (int x = 0; x < img->width; x++)
                wp_image_pixel(img, x, y)[0] = (float)(x * 7 % 5 + y);
        wp_envmap_identity id;
        wp_status s = wp_envmap_identify_image(img, NULL, NULL, &id, &err);
        CHECK(s == WP_ERR_DATA && strstr(err.msg, "--from"), "%dx%d: status %d (%s)", odd[i][0],
              odd[i][1], s, err.msg);
        wp_envmap_kind kind;
        memset(&kind, 0, sizeof kind);
        kind.cls = &wp_proj_latlong;
        wp_source *src = NULL;
        wp_image *imgs[1] = {img};
        CHECK(wp_envmap_source(&src, imgs, 1, &kind, &err) == WP_ERR_DATA,
              "%dx%d accepted as a 2:1 latlong", odd[i][0], odd[i][1]);
        wp_source_destroy(src);
        wp_image_destroy(img);
    }
    CHECK(wp_envmap_is_2to1(2000, 1000) && wp_envmap_is_2to1(2004, 1000) &&
              !wp_envmap_is_2to1(3, 1) && !wp_envmap_is_2to1(1, 1) &&
              !wp_envmap_is_2to1(2020, 1000),
          "2:1 within half a percent");
}

/* ---- real files ---- */

static wp_image *read_file(const char *path)
{
    wp_image *img = NULL;
    wp_error err = {0};
    if (wp_image_read(&img, path, NULL, &err) != WP_OK) {
        CHECK(0, "%s: %s", path, err.msg);
        return NULL;
    }
    return img;
}

static void report(const char *path, const wp_image *img)
{
    wp_envmap_identity id;
    wp_error err = {0};
    wp_status s = wp_envmap_identify_image(img, NULL, NULL, &id, &err);
    printf("%s: %dx%d %s: %s\n", path, img->width, img->height,
           s == WP_OK ? id.cand[0].name : "refused", s == WP_OK ? id.why : err.msg);
    for (int i = 0; i < id.count && i < 5; i++)
        printf("    %.3f  %s\n", id.cand[i].score, id.cand[i].name);
}

/* The file must be identified as `name` ("cube, layout vcross", ...). */
static void expect(const char *dir, const char *file, const char *name,
                   const wp_layout *cells)
{
    char path[4096];
    snprintf(path, sizeof path, "%s/%s", dir, file);
    wp_image *img = read_file(path);
    if (!img)
        return;
    strip_meta(img);
    report(file, img);
    wp_envmap_identity id;
    wp_error err = {0};
    wp_status s = wp_envmap_identify_image(img, NULL, NULL, &id, &err);
    CHECK(s == WP_OK, "%s: %s", file, err.msg);
    if (s == WP_OK && name)
        CHECK(strcmp(id.cand[0].name, name) == 0, "%s: identified as %s, not %s", file,
              id.cand[0].name, name);
    if (s == WP_OK && cells)
        CHECK(same_cells(&id.kind.layout, cells), "%s: identified as %s", file,
              id.cand[0].name);
    wp_image_destroy(img);
}

static void test_real(void)
{
    static char beside[4096];
    const char *src = getenv("WORLDPROJ_SOURCE");
    struct stat st;
    if (!getenv("WORLDPROJ_DATA") && src &&
        snprintf(beside, sizeof beside, "%s/../shared/data", src) < (int)sizeof beside &&
        stat(beside, &st) == 0)
        setenv("WORLDPROJ_DATA", beside, 0);
    const char *dir = check_data_dir("real layouts identified");
    if (!dir)
        return;
    expect(dir, "debevec/rnl_cross.hdr", "cube, layout vcross", NULL);
    expect(dir, "debevec/stpeters_cross.hdr", "cube, layout vcross", NULL);
    expect(dir, "hazelden_layouts/vertical-cross.jpg", "cube, layout vcross", NULL);
    expect(dir, "hazelden_layouts/horizontal_cross.jpg", "cube, layout hcross", NULL);
    expect(dir, "openexr/StageEnvCube.jpg", "cube, layout exr", NULL);
    /* Hazelden's strip and grid: front, right, back, left, top, bottom
     * (MANIFEST.md), top and bottom turned as v360 turns them; they score
     * what his crosses score (4.15: his faces meet slightly off). */
    wp_error err;
    wp_layout L;
    static const int hz[6] = {0, 0, 0, 0, 0, 0};
    if (wp_layout_custom(&L, 6, 1, "frblud", hz, &err) == WP_OK)
        expect(dir, "hazelden_layouts/horizontal_strip.jpg", NULL, &L);
    if (wp_layout_custom(&L, 3, 2, "frblud", hz, &err) == WP_OK)
        expect(dir, "hazelden_layouts/3x2-cubemap.jpg", NULL, &L);
    expect(dir, "polyhaven/venice_sunset_1k.hdr", "latlong", NULL);
    expect(dir, "ict_probulator/pisa.hdr", "latlong", NULL);
    expect(dir, "pannellum/examplepano.jpg", "latlong", NULL);
    expect(dir, "domemaster3d/fulldome_2K.jpg", "equidistant", NULL);
    /* The Humus faces, read as the faces layout names them, joined into
     * v360's strip without metadata. */
    wp_image *faces[6] = {0};
    static const char *const gl[6] = {"negx", "posx", "posy", "negy", "posz", "negz"};
    int ok = 1;
    for (int f = 0; f < 6 && ok; f++) {
        char path[4096];
        snprintf(path, sizeof path, "%s/humus_bridge2/%s.jpg", dir, gl[f]);
        wp_image *file = read_file(path);
        ok = file && wp_layout_orient_face(file, wp_layout_find("faces"), f, false,
                                           &faces[f], &err) == WP_OK;
        wp_image_destroy(file);
    }
    wp_image *strip;
    if (ok && wp_layout_join(faces, wp_layout_find("6x1"), &strip, &err) == WP_OK) {
        strip_meta(strip);
        report("humus faces as 6x1", strip);
        wp_envmap_identity id;
        CHECK(wp_envmap_identify_image(strip, NULL, NULL, &id, &err) == WP_OK &&
                  strcmp(id.kind.layout.name, "6x1") == 0,
              "the Humus faces joined as 6x1: %s", err.msg);
        wp_image_destroy(strip);
    }
    for (int f = 0; f < 6; f++)
        wp_image_destroy(faces[f]);
}

int main(int argc, char **argv)
{
    if (argc > 1) {
        for (int i = 1; i < argc; i++) {
            wp_image *img = read_file(argv[i]);
            if (img) {
                strip_meta(img);
                report(argv[i], img);
                wp_image_destroy(img);
            }
        }
        return 0;
    }
    test_synthetic();
    test_refusals();
    test_real();
    return check_finish("identify");
}
