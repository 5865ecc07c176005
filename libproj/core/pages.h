/* pages.h — PRIVATE to libproj: page advice for the large buffers that
 * images (core/image.c, which owns pixel memory), the codecs (io/) and the
 * sampling planes (sampling/source.c) fill.
 */
#ifndef WP_PAGES_H
#define WP_PAGES_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

/* populate faults in the whole pages of [p, p + n) for writing in one
 * call (MADV_POPULATE_WRITE; the contents are unchanged), since a buffer
 * filled by read() or an encoder otherwise takes a page fault each 4 KiB,
 * which in a virtual machine cost a pipe's reader 0.1 s for its 40 MB;
 * advise_huge marks the whole 2 MiB pages inside a block of at least
 * 4 MiB for transparent huge pages. Both do nothing where the kernel
 * lacks them. */
void wp__populate(void *p, size_t n);
void wp__advise_huge(void *p, size_t n);

#ifdef __cplusplus
}
#endif

#endif
