project('worldproj', 'c', 'cpp',
  version : '0.1.0',
  license : 'BSD-3-Clause',
  meson_version : '>= 1.0.0',
  default_options : ['c_std=c11', 'cpp_std=c++17', 'warning_level=3',
                     'buildtype=release', 'b_ndebug=if-release'])

cc = meson.get_compiler('c')
m_dep = cc.find_library('m', required : false)
thread_dep = dependency('threads')
dl_dep = dependency('dl')
oiio_dep = dependency('OpenImageIO', version : '>= 2.4')
openexr_dep = dependency('OpenEXR', version : '>= 3.1')
jpeg_dep = dependency('libjpeg')
ocio_dep = dependency('OpenColorIO', version : '>= 2.1')
png_dep = dependency('libpng', version : '>= 1.6')
# TIFFOpenOptionsSetMaxSingleMemAlloc and the per-file error handlers: 4.5.
tiff_dep = dependency('libtiff-4', version : '>= 4.5')
zlib_dep = dependency('zlib')
# EXR ZIP output compressed here (libproj/io/io_exr.cpp): zlib streams, faster.
deflate_dep = dependency('libdeflate')

add_project_arguments('-D_XOPEN_SOURCE=700', language : 'c')
# Nothing reads errno after a math call or tests floating-point exception
# flags; without these the compiler does not vectorise loops over sqrt or
# with comparisons (the engine's rows, libproj/sampling/resample.c). Results are
# unchanged: both only let the compiler drop side effects nobody reads.
add_project_arguments('-fno-math-errno', '-fno-trapping-math',
                      language : ['c', 'cpp'])
# -Dfuzz=true: coverage for libFuzzer in everything the targets reach.
if get_option('fuzz')
  add_project_arguments('-fsanitize=fuzzer-no-link', language : ['c', 'cpp'])
endif

subdir('libproj')
subdir('tools')
subdir('man')
subdir('tests')
