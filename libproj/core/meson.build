# core/ — what every other folder stands on: error codes and messages
# (error.c), owned float images with their metadata, flipped and
# transposed (orient.c), and the overflow-checked
# size arithmetic (image.c, wp_image.h), page advice for large buffers
# (pages.h) and the fast approximations the hot loops share (fastmath.h).
# Public headers: wp_error.h, wp_image.h.
# May use: nothing.
# All of core is also built into the OpenImageIO module (../meson.build).
libproj_core = files(
  'error.c',
  'image.c',
  'orient.c',
)
libproj_sources += libproj_core
