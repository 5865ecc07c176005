/* image.c — owned float images and string metadata.
 *
 * An image is one allocation of width × height × channels floats (the
 * size checked for overflow), rows packed (stride = width × channels),
 * or for a padded image the same with a border of room on every side.
 *
 * Large images (4 MiB and more) are marked for transparent huge pages:
 * filling a fresh image otherwise takes a page fault every 4 KiB, and on a
 * virtual machine the faults cost more than the decoding. They come from
 * calloc, which leaves a block fresh from the kernel untouched (its pages
 * are zero already), so that the pages are first touched, and zeroed by
 * the kernel, by whoever fills them, in parallel where that is threaded,
 * rather than by a serial memset here. The memory is released with free().
 *
 * Whoever fills an image often does it on one thread (a decoder, a layout
 * copy), and on a virtual machine the kernel's zeroing of fresh pages cost
 * about as much as the filling. So an image of 8 MiB or more gets a thread
 * that populates its pages (MADV_POPULATE_WRITE: faulted in as a write
 * would, contents unchanged, so it is safe while the image is written)
 * from the last page backwards, meeting the filler somewhere in the middle;
 * wp_image_destroy waits for it. Populating memory that was freed meanwhile
 * (a source that took the pixels over and was destroyed first) fails or
 * touches nothing that matters: it never changes a byte.
 */
#define _DEFAULT_SOURCE /* madvise */
#include "wp_image.h"
#include "core/pages.h"

#include <pthread.h>
#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <unistd.h>

#define HUGE_PAGE ((size_t)2 << 20)

/* The whole pages of size `page` inside [p, p + n), as [*a, *b). */
static bool inner_pages(const void *p, size_t n, uintptr_t page, uintptr_t *a, uintptr_t *b)
{
    *a = ((uintptr_t)p + page - 1) & ~(page - 1);
    *b = ((uintptr_t)p + n) & ~(page - 1);
    return *b > *a;
}

void wp__advise_huge(void *p, size_t n)
{
#ifdef MADV_HUGEPAGE
    uintptr_t a, b;
    if (p && n >= 2 * HUGE_PAGE && inner_pages(p, n, HUGE_PAGE, &a, &b))
        (void)madvise((void *)a, b - a, MADV_HUGEPAGE);
#else
    (void)p, (void)n;
#endif
}

void wp__populate(void *p, size_t n)
{
#ifdef MADV_POPULATE_WRITE
    uintptr_t a, b;
    if (inner_pages(p, n, 4096, &a, &b))
        (void)madvise((void *)a, b - a, MADV_POPULATE_WRITE);
#else
    (void)p, (void)n;
#endif
}

/* n zero bytes; the whole huge pages inside a large block marked for
 * transparent huge pages before anything touches them. */
static void *alloc_pixels(size_t n)
{
    void *p = calloc(1, n);
    wp__advise_huge(p, n);
    return p;
}

#define POPULATE_MIN ((size_t)8 << 20)

struct wp__populate {
    pthread_t tid;
    unsigned char *start;
    size_t bytes;
};

static void *populate_run(void *arg)
{
#ifdef MADV_POPULATE_WRITE
    struct wp__populate *pp = arg;
    for (size_t end = pp->bytes; end > 0;) {
        size_t n = end < HUGE_PAGE ? end : HUGE_PAGE;
        wp__populate(pp->start + end - n, n);
        end -= n;
    }
#else
    (void)arg;
#endif
    return NULL;
}

/* Starts the populating thread over the n bytes at p (nothing when small,
 * or when the thread cannot start). */
static struct wp__populate *populate_start(void *p, size_t n)
{
#ifdef MADV_POPULATE_WRITE
    uintptr_t a, b;
    if (n < POPULATE_MIN || !inner_pages(p, n, 4096, &a, &b))
        return NULL;
    struct wp__populate *pp = malloc(sizeof *pp);
    if (!pp)
        return NULL;
    pp->start = (unsigned char *)a;
    pp->bytes = b - a;
    if (pthread_create(&pp->tid, NULL, populate_run, pp) != 0) {
        free(pp);
        return NULL;
    }
    return pp;
#else
    (void)p;
    (void)n;
    return NULL;
#endif
}

static void default_names(wp_image *img)
{
    static const char *const rgba[4] = {"R", "G", "B", "A"};
    for (int c = 0; c < img->channels; c++) {
        if (img->channels == 1)
            snprintf(img->chname[c], WP_CHANNEL_NAME_SIZE, "Y");
        else if (c < 4)
            snprintf(img->chname[c], WP_CHANNEL_NAME_SIZE, "%s", rgba[c]);
        else
            snprintf(img->chname[c], WP_CHANNEL_NAME_SIZE, "C%d", c);
    }
}

wp_status wp_image_create(wp_image **out, int width, int height, int channels,
                          wp_error *err)
{
    return wp_image_create_padded(out, width, height, channels, 0, err);
}

wp_status wp_image_create_padded(wp_image **out, int width, int height,
                                 int channels, int border, wp_error *err)
{
    *out = NULL;
    if (width <= 0 || height <= 0)
        return wp_error_set(err, WP_ERR_DATA, "image size %d×%d is empty",
                            width, height);
    if (channels <= 0 || channels > WP_MAX_CHANNELS)
        return wp_error_set(err, WP_ERR_DATA,
                            "%d channels (1 to %d are supported)", channels,
                            WP_MAX_CHANNELS);
    size_t n, pw = (size_t)width + 2 * (size_t)border;
    size_t ph = (size_t)height + 2 * (size_t)border;
    if (border < 0 || wp_size_mul3(&n, pw, ph, (size_t)channels) ||
        wp_size_mul(&n, n, sizeof(float)))
        return wp_error_set(err, WP_ERR_DATA, "image size %d×%d×%d is too large",
                            width, height, channels);
    wp_image *img = calloc(1, sizeof *img);
    if (!img)
        return wp_error_set(err, WP_ERR_INTERNAL, "out of memory");
    img->mem = alloc_pixels(n);
    if (!img->mem) {
        free(img);
        return wp_error_set(err, WP_ERR_INTERNAL,
                            "out of memory for a %d×%d×%d image", width,
                            height, channels);
    }
    img->populating = populate_start(img->mem, n);
    img->width = width;
    img->height = height;
    img->channels = channels;
    img->stride = pw * (size_t)channels;
    img->border = border;
    img->data = img->mem + (size_t)border * img->stride + (size_t)border * (size_t)channels;
    if (!border)
        img->mem = NULL;
    img->type = WP_TYPE_FLOAT;
    img->alpha = channels == 4 ? 3 : (channels == 2 ? 1 : -1);
    snprintf(img->colorspace, sizeof img->colorspace, "linear");
    default_names(img);
    if (channels == 2)
        snprintf(img->chname[1], WP_CHANNEL_NAME_SIZE, "A");
    *out = img;
    return WP_OK;
}

wp_status wp_image_create_like(wp_image **out, const wp_image *like, int width,
                               int height, wp_error *err)
{
    return wp_image_create_padded_like(out, like, width, height, 0, err);
}

wp_status wp_image_create_padded_like(wp_image **out, const wp_image *like,
                                      int width, int height, int border,
                                      wp_error *err)
{
    wp_status s = wp_image_create_padded(out, width, height, like->channels,
                                         border, err);
    if (s != WP_OK)
        return s;
    wp_image *img = *out;
    img->type = like->type;
    img->alpha = like->alpha;
    memcpy(img->colorspace, like->colorspace, sizeof img->colorspace);
    memcpy(img->chname, like->chname, sizeof img->chname);
    img->meta = like->meta;
    return WP_OK;
}

wp_status wp_image_clone(wp_image **out, const wp_image *img, wp_error *err)
{
    wp_status s = wp_image_create_like(out, img, img->width, img->height, err);
    if (s != WP_OK)
        return s;
    for (int y = 0; y < img->height; y++)
        memcpy(wp_image_pixel(*out, 0, y), wp_image_pixel(img, 0, y),
               (size_t)img->width * (size_t)img->channels * sizeof(float));
    return WP_OK;
}

void wp_image_destroy(wp_image *img)
{
    if (img) {
        if (img->populating) {
            pthread_join(img->populating->tid, NULL);
            free(img->populating);
        }
        if (img->mem || !img->border) /* else a source owns the pixels */
            free(img->mem ? img->mem : img->data);
        free(img);
    }
}

const char *wp_meta_get(const wp_meta *meta, const char *name)
{
    for (int i = 0; i < meta->count; i++)
        if (strcmp(meta->attr[i].name, name) == 0)
            return meta->attr[i].value;
    return NULL;
}

wp_status wp_meta_set(wp_meta *meta, const char *name, const char *value,
                      wp_error *err)
{
    if (strlen(name) >= WP_META_NAME_SIZE || strlen(value) >= WP_META_VALUE_SIZE)
        return wp_error_set(err, WP_ERR_DATA, "metadata %s is too long", name);
    int i = 0;
    while (i < meta->count && strcmp(meta->attr[i].name, name) != 0)
        i++;
    if (i == meta->count) {
        if (meta->count == WP_META_MAX)
            return wp_error_set(err, WP_ERR_DATA,
                                "too many metadata attributes (%d at most)",
                                WP_META_MAX);
        meta->count++;
    }
    snprintf(meta->attr[i].name, WP_META_NAME_SIZE, "%s", name);
    snprintf(meta->attr[i].value, WP_META_VALUE_SIZE, "%s", value);
    return WP_OK;
}

void wp_meta_remove(wp_meta *meta, const char *name)
{
    for (int i = 0; i < meta->count; i++) {
        if (strcmp(meta->attr[i].name, name) == 0) {
            memmove(&meta->attr[i], &meta->attr[i + 1],
                    (size_t)(meta->count - i - 1) * sizeof meta->attr[0]);
            meta->count--;
            return;
        }
    }
}

static const char *const type_names[] = {"unknown", "uint8", "uint16", "half",
                                         "float"};

const char *wp_pixeltype_name(wp_pixeltype t)
{
    return (unsigned)t < 5 ? type_names[t] : "unknown";
}

wp_pixeltype wp_pixeltype_parse(const char *name)
{
    for (int i = 1; i < 5; i++)
        if (strcmp(name, type_names[i]) == 0)
            return (wp_pixeltype)i;
    return WP_TYPE_UNKNOWN;
}
