/* envinfo — what a file is: its projection, layout and face order, size,
 * angular resolution, channels, pixel type, colour space, the metadata it
 * carries, and how it was identified and how surely; as text or JSON.
 *
 * Each FILE is read as every tool reads it (cli_read, into linear light)
 * and identified by the same step (wp_envmap_identify_image), so what
 * envinfo says is what the other tools will do with it. A file that cannot
 * be identified is described with its candidates, and the status is 65.
 */
#include "cli.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const int shared[] = {OPT_FROM, OPT_IN_LAYOUT, OPT_IN_FACE_ORDER,
                             OPT_IN_FACE_ROTATION, OPT_CS_IN, OPT_HELP, OPT_VERSION, 0};

enum { OPT_JSON = OPT_TOOL_BASE };

static const cli_option own[] = {
    {OPT_JSON, "json", 0, NULL, "print one JSON array, an object per FILE"},
    {0, NULL, 0, NULL, NULL},
};

static bool json;

static bool handle(void *ctx, int id, const char *v)
{
    (void)ctx;
    (void)v;
    if (id == OPT_JSON)
        json = true;
    return id == OPT_JSON;
}

static const cli_tool tool = {
    .name = "envinfo",
    .summary = "Say what environment-map files are: projection, layout, size, "
               "metadata, and how they were identified.",
    .usage = "[options] FILE...",
    .details = "FILE may be '-' for standard input; a name containing %s reads six\n"
               "face files px nx py ny pz nz. --from and --in-layout check what a\n"
               "file would be taken as when named so. A file that cannot be\n"
               "identified is listed with its candidates and the status is 65.\n",
    .shared = shared,
    .own = own,
    .positional = -1,
    .handle = handle,
};

/* A JSON string (the names, messages and attribute values are ours or the
 * file's: quotes, backslashes and control characters are escaped). */
static void json_string(const char *s)
{
    putchar('"');
    for (; *s; s++) {
        unsigned char c = (unsigned char)*s;
        if (c == '"' || c == '\\')
            printf("\\%c", c);
        else if (c < 0x20)
            printf("\\u%04x", c);
        else
            putchar(c);
    }
    putchar('"');
}

static void json_number(double x)
{
    if (isfinite(x))
        printf("%.6g", x);
    else
        printf("null");
}

typedef struct facts {
    const char *file;
    const wp_image *img;
    const wp_envmap_identity *id;
    const char *problem; /* NULL when identified */
    int face;            /* cube face size */
    double degrees;      /* per pixel */
    char order[16], rotation[16];
    const char *colorspace;
} facts;

/* The face size, angular resolution and face order of what was found. */
static void measure(facts *f)
{
    const wp_envmap_kind *k = &f->id->kind;
    f->degrees = NAN;
    f->order[0] = f->rotation[0] = '\0';
    if (f->problem || !k->cls)
        return;
    int w = f->img->width, h = f->img->height;
    if (k->cls->planes == 6) {
        const wp_layout *L = &k->layout;
        f->face = L->separate ? w : w / L->cols;
        w = h = f->face;
        wp_meta m = {0};
        wp_error err;
        if (!L->separate && wp_layout_to_meta(L, &m, &err) == WP_OK) {
            const char *o = wp_meta_get(&m, "worldproj:face-order");
            const char *r = wp_meta_get(&m, "worldproj:face-rotation");
            snprintf(f->order, sizeof f->order, "%s", o ? o : "");
            snprintf(f->rotation, sizeof f->rotation, "%s", r ? r : "");
        }
    }
    if (k->full_w > 0) /* a cropped panorama: the whole one's pixels */
        w = k->full_w, h = k->full_h;
    wp_proj p;
    wp_error err;
    if (wp_proj_init(&p, k->cls, w, h, &err) == WP_OK) {
        memcpy(p.param, k->param, sizeof p.param);
        f->degrees = wp_envmap_degrees_per_pixel(&p);
    }
}

static void print_text(const facts *f)
{
    const wp_image *img = f->img;
    const wp_envmap_identity *id = f->id;
    printf("%s\n", f->file);
    printf("  size:        %d×%d, %d channel%s (", img->width, img->height,
           img->channels, img->channels == 1 ? "" : "s");
    for (int c = 0; c < img->channels; c++)
        printf("%s%s", c ? " " : "", img->chname[c]);
    printf("), %s, colour space %s\n", wp_pixeltype_name(img->type), f->colorspace);
    if (f->problem) {
        printf("  identified:  no: %s\n", f->problem);
    } else {
        char name[96], option[128];
        wp_envmap_describe(&id->kind, name, sizeof name, option, sizeof option);
        printf("  projection:  %s\n", id->kind.cls->name);
        if (id->kind.cls->planes == 6) {
            printf("  layout:      %s, faces of %d×%d", id->kind.layout.name, f->face, f->face);
            if (f->order[0])
                printf(", face order %s, rotation %s", f->order, f->rotation);
            printf("\n");
        }
        printf("  resolution:  %.4g° per pixel at the horizon\n", f->degrees);
        printf("  identified:  by %s: %s\n", id->how, id->why);
        if (!strcmp(id->how, "content") && isfinite(id->margin))
            printf("  sure:        continuity %.2f (about 1 when right), the next "
                   "candidate %.3g× worse\n", id->score, id->margin);
        else if (!strcmp(id->how, "content"))
            printf("  sure:        continuity %.2f (about 1 when right), no other "
                   "candidate\n", id->score);
        printf("  options:     %s\n", option);
    }
    printf("  metadata:   ");
    int shown = 0;
    for (int i = 0; i < img->meta.count; i++) {
        if (!strcmp(img->meta.attr[i].name, "worldproj:source-colorspace"))
            continue;
        printf("%s %s = %s\n", shown++ ? "             " : "", img->meta.attr[i].name,
               img->meta.attr[i].value);
    }
    if (!shown)
        printf(" (none)\n");
}

static void print_json(const facts *f, bool first)
{
    const wp_image *img = f->img;
    const wp_envmap_identity *id = f->id;
    printf("%s{\"file\": ", first ? "" : ",\n ");
    json_string(f->file);
    printf(", \"width\": %d, \"height\": %d, \"channels\": %d, \"channel_names\": [",
           img->width, img->height, img->channels);
    for (int c = 0; c < img->channels; c++) {
        printf(c ? ", " : "");
        json_string(img->chname[c]);
    }
    printf("], \"type\": ");
    json_string(wp_pixeltype_name(img->type));
    printf(", \"colorspace\": ");
    json_string(f->colorspace);
    printf(", \"identified\": %s", f->problem ? "false" : "true");
    if (f->problem) {
        printf(", \"problem\": ");
        json_string(f->problem);
    } else {
        printf(", \"projection\": ");
        json_string(id->kind.cls->name);
        if (id->kind.cls->planes == 6) {
            printf(", \"layout\": ");
            json_string(id->kind.layout.name);
            printf(", \"face_size\": %d", f->face);
            if (f->order[0]) {
                printf(", \"face_order\": ");
                json_string(f->order);
                printf(", \"face_rotation\": ");
                json_string(f->rotation);
            }
        }
        printf(", \"degrees_per_pixel\": ");
        json_number(f->degrees);
        printf(", \"how\": ");
        json_string(id->how);
        printf(", \"why\": ");
        json_string(id->why);
    }
    printf(", \"score\": ");
    json_number(id->score);
    printf(", \"margin\": ");
    json_number(id->margin);
    printf(", \"candidates\": [");
    for (int i = 0; i < id->count; i++) {
        printf(i ? ", {\"name\": " : "{\"name\": ");
        json_string(id->cand[i].name);
        printf(", \"option\": ");
        json_string(id->cand[i].option);
        printf(", \"score\": ");
        json_number(id->cand[i].score);
        printf("}");
    }
    printf("], \"metadata\": {");
    int shown = 0;
    for (int i = 0; i < img->meta.count; i++) {
        if (!strcmp(img->meta.attr[i].name, "worldproj:source-colorspace"))
            continue;
        printf(shown++ ? ", " : "");
        json_string(img->meta.attr[i].name);
        printf(": ");
        json_string(img->meta.attr[i].value);
    }
    printf("}}");
}

int main(int argc, char **argv)
{
    cli_opts o;
    cli_parse(&tool, argc, argv, &o);
    wp_error err = {0};
    wp_color *color = NULL;
    if (cli_color(&o, &color, &err) != WP_OK)
        cli_fail(&err);
    wp_envmap_identity *id = malloc(sizeof *id);
    if (!id) {
        wp_error_set(&err, WP_ERR_INTERNAL, "out of memory");
        cli_fail(&err);
    }
    wp_layout named;
    const wp_layout *layout = cli_in_layout(&o, &named);
    int status = 0;
    if (json)
        printf("[");
    for (int i = 0; i < o.npos; i++) {
        const char *path = o.args[i];
        wp_image *images[6] = {0};
        int n = 0;
        if (cli_read(&o, color, path, images, &n, &err) != WP_OK)
            cli_fail(&err);
        facts f = {.file = strcmp(path, "-") ? path : "<stdin>", .img = images[0], .id = id};
        const char *cs = wp_meta_get(&images[0]->meta, "worldproj:source-colorspace");
        f.colorspace = cs ? cs : images[0]->colorspace;
        wp_status s = wp_envmap_identify_image(images[0], o.from,
                                               n == 6 ? wp_layout_find("faces") : layout,
                                               id, &err);
        if (s != WP_OK) {
            f.problem = err.msg;
            status = wp_status_exit_code(s);
            fprintf(stderr, "%s: %s: not identified (its description lists the "
                    "candidates)\n", cli_progname, f.file);
        }
        measure(&f);
        if (json)
            print_json(&f, i == 0);
        else
            print_text(&f);
        for (int k = 0; k < n; k++)
            wp_image_destroy(images[k]);
    }
    if (json)
        printf("]\n");
    free(id);
    wp_color_destroy(color);
    return status;
}
