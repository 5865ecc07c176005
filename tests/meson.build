# Unit tests (one per module), CLI tests per tool, pipeline tests.
# Test data from ../shared/data is found through WORLDPROJ_DATA (set by
# tests/run; tests skip, saying so, when it is absent).

test_env = environment()
test_env.set('WORLDPROJ_BUILD', meson.project_build_root())
test_env.set('WORLDPROJ_SOURCE', meson.project_source_root())
# Every program may load the OpenImageIO module (from the build tree).
tools += [oiio_module]

unit_tests = {
  'core' : files('test_core.c'),
  'proj' : files('test_proj.c'),
  'resample' : files('test_resample.c'),
  'layout' : files('test_layout.c'),
  'io' : files('test_io.c'),
  'color' : files('test_color.c'),
  'ewa' : files('test_ewa.c'),
  'sh' : files('test_sh.c'),
  'prefilter' : files('test_prefilter.c'),
  'fisheye' : files('test_fisheye.c'),
  'shade' : files('test_shade.c'),
  'frames' : files('test_frames.c'),
  'jpeg' : files('test_jpeg.c'),
  'identify' : files('test_identify.c'),
  'ktx' : files('test_ktx.c'),
  'brdf' : files('test_brdf.c'),
  'stream' : files('test_stream.c'),
  'sky' : files('test_sky.c'),
  'pyramid' : files('test_pyramid.c'),
}

foreach name, srcs : unit_tests
  exe = executable('test_' + name, srcs, dependencies : [worldproj_dep])
  test(name, exe, env : test_env, suite : 'unit', timeout : 300)
endforeach

# The direct copy of uncompressed EXR against OpenEXR's reader, damaged
# files included (files written with OpenEXR itself).
test('exr-read', executable('test_exr_read', 'test_exr_read.cpp',
                            dependencies : [worldproj_dep, openexr_dep]),
     env : test_env, suite : 'unit', timeout : 300)

# The tree's rules: every include and every call between the library's
# files goes the way libproj/'s folders say (tests/tree.py).
test('tree', find_program('python3'),
     args : [files('tree.py'), meson.project_source_root(), libworldproj.get_static_lib()],
     suite : 'unit')

openexr_dep = dependency('OpenEXR', required : false)
if openexr_dep.found()
  imf = executable('test_imfenvmap', 'test_imfenvmap.cpp', dependencies : [worldproj_dep, openexr_dep])
  test('imfenvmap', imf, env : test_env, suite : 'unit')
endif

# The v360 rows of the layout table against FFmpeg itself (skips without
# ffmpeg).
test('layout-ffmpeg',
  executable('test_layout_ffmpeg', 'test_layout_ffmpeg.c',
             dependencies : [worldproj_dep]),
  env : test_env, suite : 'unit', timeout : 300)
# Cube padding, flips and transposes against FFmpeg's v360 (skips
# without ffmpeg).
test('v360-options',
  executable('test_v360_options', 'test_v360_options.c', dependencies : [worldproj_dep]),
  env : test_env, suite : 'unit', timeout : 300)
# The projections v360 shares (EAC, dual fisheye, ...) against FFmpeg
# itself, both ways (skips without ffmpeg).
test('proj-ffmpeg',
  executable('test_proj_ffmpeg', 'test_proj_ffmpeg.c', dependencies : [worldproj_dep]),
  env : test_env, suite : 'unit', timeout : 300)

# The direct PNG codec against the OpenImageIO module (loaded by the test).
# The module's reader allocates 64 MB a read (OpenImageIO's scanline
# buffer), which meson's MALLOC_PERTURB_ would fill hundreds of times.
# It calls OpenImageIO's PNG plugin in-process, whose leak is suppressed by
# name in tests/lsan.supp: the name is only on the stack when LeakSanitizer
# unwinds malloc's callers slowly (libstdc++ has no frame pointers).
png_env = environment({'MALLOC_PERTURB_' : '0'})
png_env.append('LSAN_OPTIONS', 'fast_unwind_on_malloc=0', separator : ':')
test('png', executable('test_png', 'test_png.c', dependencies : [worldproj_dep, png_dep, zlib_dep]),
     env : png_env, suite : 'unit', timeout : 300, depends : [oiio_module])

# The direct TIFF reader against the module (TIFFs written with libtiff).
test('tiff', executable('test_tiff', 'test_tiff.c', dependencies : [worldproj_dep, tiff_dep]),
     env : png_env, suite : 'unit', timeout : 300, depends : [oiio_module])

# The CLI tests' measuring instrument, and the CLI and pipeline tests:
# real processes, real files, real pipes. Each script is one test.
wpcheck = executable('wpcheck', 'wpcheck.c', dependencies : [worldproj_dep])
cli_tests = ['geometry', 'pipes', 'module', 'errors', 'manpages', 'colour', 'realdata', 'v360', 'lighting', 'fisheye', 'shade', 'ktx', 'shformats']
cli_tests += ['ident']
cli_tests += ['untrusted']
cli_tests += ['envconvert']
cli_tests += ['meta']
cli_tests += ['sky']
cli_tests += ['v360opts']
foreach name : cli_tests
  test('cli-' + name, find_program('bash'), args : [files('cli' / name + '.sh')],
       env : test_env, suite : 'cli', timeout : 600,
       depends : [wpcheck] + tools)
endforeach
# Hundreds of runs of every tool: a longer time limit.
test('cli-hostile', find_program('bash'), args : [files('cli/hostile.sh')],
     env : test_env, suite : 'cli', timeout : 1800, depends : [wpcheck] + tools)

# Frames (cube2omnimax, cube2persp, sequences): many short processes.
test('cli-frames', find_program('bash'), args : [files('cli/frames.sh')],
     env : test_env, suite : 'cli', timeout : 1200, depends : [wpcheck] + tools)
# Sequences and streams in every tool, ffmpeg's pipes and remap maps.
test('cli-seq', find_program('bash'), args : [files('cli/seq.sh')],
     env : test_env, suite : 'cli', timeout : 900, depends : [wpcheck] + tools)

# Not tests: `meson test -C build --benchmark`, or run the programs.
ewa_speed = executable('ewa_speed', 'bench/ewa_speed.c',
                       dependencies : [worldproj_dep])
benchmark('ewa-speed', ewa_speed, suite : 'bench', timeout : 600)

# The accuracy benchmark's measuring instrument (tests/bench/accuracy.sh).
accuracy = executable('accuracy', 'bench/accuracy.c',
                      dependencies : [worldproj_dep])
test('cli-instrument', find_program('bash'), args : [files('cli/instrument.sh')],
     env : test_env, suite : 'cli', timeout : 300, depends : [accuracy] + tools)

bench_lighting = executable('bench_lighting', 'bench/lighting.c',
                            dependencies : [worldproj_dep])
benchmark('lighting', bench_lighting, env : test_env, suite : 'bench', timeout : 1800)

# The compute floor and thread scaling (tests/bench/run.sh reports them).
gather_floor = executable('gather_floor', 'bench/gather_floor.c',
                          dependencies : [worldproj_dep])
benchmark('gather-floor', gather_floor, suite : 'bench', timeout : 600)
# Motion blur against the average of many instantaneous frames
# (tests/bench/motionblur.c; tests/bench/motionblur-results.md).
bench_motionblur = executable('bench_motionblur', 'bench/motionblur.c',
                              dependencies : [worldproj_dep])
benchmark('motionblur', bench_motionblur, suite : 'bench', timeout : 1800)
# The direct PNG codec alone: encode with 1, 2, … threads and through the
# module, decode both ways (tests/bench/png_speed.c).
png_speed = executable('png_speed', 'bench/png_speed.c', dependencies : [worldproj_dep])
benchmark('png-speed', png_speed, suite : 'bench', timeout : 600, depends : [oiio_module])
# What decoding in a child costs per file (tests/bench/child_cost.c).
child_cost = executable('child_cost', 'bench/child_cost.c', dependencies : [worldproj_dep])
# The direct EXR codec alone: GB/s of float pixels decoded and encoded,
# each compression's size (tests/bench/exr_speed.c).
exr_speed = executable('exr_speed', 'bench/exr_speed.c', dependencies : [worldproj_dep])
subdir('fuzz')

# Outputs: full disks (a tmpfs mounted by the test), odd targets, signals.
test('cli-outputs', find_program('bash'), args : [files('cli/outputs.sh')],
     env : test_env, suite : 'cli', timeout : 900, depends : [wpcheck] + tools)
