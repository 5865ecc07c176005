/* wp_color.h — colour conversion through OpenColorIO (color.cpp, the
 * tree's other C++ file).
 *
 * The configuration is the user's $OCIO when set, else a small one built
 * into the library with the colour spaces "linear" (scene-linear Rec.709
 * primaries, the working space), "sRGB" (the sRGB transfer function),
 * "rec709" (BT.709 OETF), "gamma22", and "raw" (data, never converted).
 * Images are filtered in linear light only: tools linearise 8-bit and
 * 16-bit integer inputs on reading and re-encode on integer outputs. The
 * alpha channel is never converted.
 */
#ifndef WP_COLOR_H
#define WP_COLOR_H

#include <stdbool.h>

#include "wp_image.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct wp_color wp_color;

/* Loads the configuration: config_path if not NULL, else $OCIO if set and
 * not empty, else the built-in one. A missing or broken configuration
 * gives WP_ERR_CONFIG naming the file. */
wp_status wp_color_create(wp_color **out, const char *config_path,
                          wp_error *err);
void wp_color_destroy(wp_color *c);

/* The configuration's name for the scene-linear working space. */
const char *wp_color_linear_name(const wp_color *c);

/* Checks that a colour space name exists (WP_ERR_CONFIG if not), so that
 * tools can fail before writing anything. */
wp_status wp_color_check(const wp_color *c, const char *space, wp_error *err);

/* Converts img's colour channels in place from its colour space
 * (img->colorspace) to `to`, and sets img->colorspace = to. A no-op when
 * both name the same space or either is "raw". */
wp_status wp_color_convert(const wp_color *c, wp_image *img, const char *to,
                           wp_error *err);

/* The same on `threads` threads (0: one per core), each converting a band
 * of rows: the result does not depend on the count. */
wp_status wp_color_convert_threads(const wp_color *c, wp_image *img, const char *to,
                                   int threads, wp_error *err);

/* For decoders that convert as they decode (wp_read_options'
 * decode_table): fills table[3 × codes] (codes 256 for a uint8 img, 65536
 * for uint16) with what wp_color_convert would make of each code value
 * code / (codes − 1) in space `from`, converted to `to`: code k's R, G and
 * B at 3k, 3k+1, 3k+2 (a grey channel takes R). img describes the image
 * (size, channels, alpha, type; its pixels are not read). False, with the
 * table untouched, unless wp_color_convert would use such a table for
 * every sample of img: an image with alpha, a conversion that mixes
 * channels, one that changes nothing (the same space, data), an unknown
 * name, or an image too small for a table (under 4 × codes pixels) are
 * left to wp_color_convert. */
bool wp_color_code_table(const wp_color *c, const wp_image *img, const char *from,
                         const char *to, float *table);

#ifdef __cplusplus
}
#endif
#endif
