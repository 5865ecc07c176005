/* decode_table.h — the decode-table callback of read_one (tools/cli.c),
 * for tests of the codecs that linearise while decoding: it asks the
 * colour configuration for the table of every code of the image's type
 * and counts its calls. */
#ifndef WP_TEST_DECODE_TABLE_H
#define WP_TEST_DECODE_TABLE_H

#include "wp_color.h"
#include "wp_image.h"

typedef struct decode_ctx {
    wp_color *col;
    int calls;
    float table[3 * 65536]; /* room for 16-bit codes */
} decode_ctx;

static const float *to_linear(void *user, const wp_image *img, const char **space)
{
    decode_ctx *d = user;
    d->calls++;
    if (!wp_color_code_table(d->col, img, img->colorspace, "linear", d->table))
        return NULL;
    *space = "linear";
    return d->table;
}

#endif
