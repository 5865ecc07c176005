# Unit tests (one per module), CLI tests per tool, pipeline tests.
# Test data from ../shared/data is found through WORLDPROJ_DATA (set by
# tests/run; tests skip, saying so, when it is absent).

test_env = environment()
test_env.set('WORLDPROJ_BUILD', meson.project_build_root())
test_env.set('WORLDPROJ_SOURCE', meson.project_source_root())

unit_tests = {
  'io' : files('test_io.c'),
  'color' : files('test_color.c'),
}

foreach name, srcs : unit_tests
  exe = executable('test_' + name, srcs, dependencies : [worldproj_dep])
  test(name, exe, env : test_env, suite : 'unit', timeout : 300)
endforeach
