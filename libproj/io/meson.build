# io/ — image files and colour: EXR, PNG and JPEG read and written directly
# (io_exr.cpp, io_png.c, io_jpeg.c), TIFF read directly (io_tiff.c), KTX and DDS textures (io_ktx.c, io_dds.c), every other format through the
# OpenImageIO module loaded on first use (io_module.c finds it, io_oiio.cpp
# is it), the dispatch and the temp-file-and-rename writes (io.cpp,
# io_common.c), and OpenColorIO conversions (color.cpp). The only C++ of
# the library is here, behind a C interface.
# Public headers: wp_io.h, wp_color.h.
# May use: core.
# io_common.c and xmp.c (the XMP packets every format that has them
# shares) also go into the OpenImageIO module (../meson.build).
libproj_io_common = files('io_common.c', 'xmp.c')
libproj_sources += libproj_io_common + files(
  'io.cpp',
  'io_exr.cpp',
  'io_jpeg.c',
  'io_png.c',
  'io_ktx.c',
  'io_dds.c',
  'io_pnm.c',
  'io_tiff.c',
  'stream.c',
  'turns.c',
  'io_module.c',
  'io_child.c',
  'color.cpp',
)
# Built as its own module by ../meson.build.
libproj_oiio_source = files('io_oiio.cpp')
