/* wp_image.h — owned float images and their metadata.
 *
 * In memory every image is 32-bit float, scene-linear (once the colour
 * module has linearised it), interleaved, with any number of channels.
 * Pixel (x, y) channel c is data[y * stride + x * channels + c]; stride is
 * counted in floats. Metadata is a small list of string attributes: the
 * I/O module translates file attributes to and from it (the EXR `envmap`
 * attribute becomes "envmap" = "latlong" | "cube"; `worldproj:*` attributes
 * are kept as they are), so the rest of the library never sees a file
 * format.
 */
#ifndef WP_IMAGE_H
#define WP_IMAGE_H

#include <stdbool.h>
#include <stddef.h>

#include "wp_error.h"

#ifdef __cplusplus
extern "C" {
#endif

#define WP_MAX_CHANNELS 64
#define WP_CHANNEL_NAME_SIZE 32
#define WP_META_MAX 48
#define WP_META_NAME_SIZE 64
#define WP_META_VALUE_SIZE 256

/* Pixel type of a file's samples (the in-memory type is always float). */
typedef enum wp_pixeltype {
    WP_TYPE_UNKNOWN = 0,
    WP_TYPE_UINT8,
    WP_TYPE_UINT16,
    WP_TYPE_HALF,
    WP_TYPE_FLOAT
} wp_pixeltype;

typedef struct wp_attr {
    char name[WP_META_NAME_SIZE];
    char value[WP_META_VALUE_SIZE];
} wp_attr;

typedef struct wp_meta {
    int count;
    wp_attr attr[WP_META_MAX];
} wp_meta;

/* Images read from files (wp_image_read) have a border of this many
 * pixels of room on every side, the width a sampler's padded plane needs,
 * so that wp_source_create can sample them in place instead of copying. */
#define WP_IMAGE_PAD 4

typedef struct wp_image {
    int width, height, channels;
    size_t stride;  /* floats from one row to the next */
    float *data;    /* pixel (0, 0); owned */
    float *mem;     /* the allocation when it is not data (a padded image);
                       NULL once a source has taken the pixels over */
    int border;     /* pixels of room around the image in mem (0 or more) */
    wp_pixeltype type; /* type of the file it came from, or to write */
    int alpha;      /* index of the alpha channel, or -1 */
    char colorspace[64]; /* colour space of data: "linear" after linearising */
    char chname[WP_MAX_CHANNELS][WP_CHANNEL_NAME_SIZE];
    wp_meta meta;
    struct wp__populate *populating; /* private to image.c (its page-populating thread) */
} wp_image;

/* Allocates a zero-filled width × height × channels image with default
 * channel names (R G B A, then C4, C5, ...), alpha = 3 when channels == 4,
 * type float, colour space "linear" and no metadata. */
wp_status wp_image_create(wp_image **out, int width, int height, int channels,
                          wp_error *err);

/* The same with `border` pixels of room on every side (stride counts
 * them; the room is zero too). */
wp_status wp_image_create_padded(wp_image **out, int width, int height,
                                 int channels, int border, wp_error *err);

/* A new image of the given size with img's channel layout, names, alpha,
 * type, colour space and metadata (pixels zero). */
wp_status wp_image_create_like(wp_image **out, const wp_image *img, int width,
                               int height, wp_error *err);

wp_status wp_image_create_padded_like(wp_image **out, const wp_image *like,
                                      int width, int height, int border,
                                      wp_error *err);

/* A deep copy. */
wp_status wp_image_clone(wp_image **out, const wp_image *img, wp_error *err);

void wp_image_destroy(wp_image *img); /* accepts NULL */

/* Mirrors img in place, left for right and/or top for bottom (orient.c). */
void wp_image_flip(wp_image *img, bool horizontal, bool vertical);
/* *out = the transpose of img (pixel (x, y) at (y, x); img's channels,
 * type and metadata) with `border` pixels of room (orient.c). */
wp_status wp_image_transpose(wp_image **out, const wp_image *img, int border,
                             wp_error *err);

static inline float *wp_image_pixel(const wp_image *img, int x, int y)
{
    return img->data + (size_t)y * img->stride + (size_t)x * (size_t)img->channels;
}

/* Metadata. get returns NULL when absent; set replaces or appends (an error
 * when the list is full or a name/value is too long); remove is a no-op
 * when absent. */
const char *wp_meta_get(const wp_meta *meta, const char *name);
wp_status wp_meta_set(wp_meta *meta, const char *name, const char *value,
                      wp_error *err);
void wp_meta_remove(wp_meta *meta, const char *name);

/* Name of a pixel type ("uint8", "uint16", "half", "float") and back;
 * parse returns WP_TYPE_UNKNOWN for an unknown name. */
const char *wp_pixeltype_name(wp_pixeltype t);
wp_pixeltype wp_pixeltype_parse(const char *name);

#ifdef __cplusplus
}
#endif
#endif
