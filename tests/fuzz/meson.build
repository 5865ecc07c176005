# Fuzz targets. Each is built twice over: with replay.c's main() in every
# build, so that its corpus runs in the test suite (fuzz-replay, below),
# and with -Dfuzz=true as a libFuzzer binary (clang only):
#   CC=clang CXX=clang++ meson setup build-fuzz -Dfuzz=true \
#       -Db_sanitize=address,undefined -Db_lundef=false
#   build-fuzz/tests/fuzz/fuzz_read -max_total_time=600 CORPUS_DIR
# Seed corpora are generated (tests/fuzz/seeds.sh), not committed;
# tests/fuzz/corpus/TARGET/ holds the small inputs that once failed.

cli_fuzz_src = files('../../tools/cli.c')
fuzz_targets = {
  'read' : [files('fuzz_read.c'), [], []],
  'meta' : [files('fuzz_meta.c'), [], []],
  'write' : [files('fuzz_write.c'), [], []],
  'options' : [[files('fuzz_options.c'), cli_fuzz_src], ['-Dexit=fuzz_exit'],
               [include_directories('../../tools')]],
  'seq' : [[files('fuzz_seq.c', '../../tools/seq.c'), cli_fuzz_src], ['-Dexit=fuzz_exit'],
           [include_directories('../../tools')]],
}

fuzz_replays = []
foreach name, t : fuzz_targets
  fuzz_replays += executable('fuzz_' + name + '_replay', [t[0], 'replay.c'],
                             c_args : t[1], include_directories : t[2],
                             dependencies : [worldproj_dep])
  if get_option('fuzz')
    executable('fuzz_' + name, t[0], c_args : t[1] + ['-fsanitize=fuzzer'],
               link_args : ['-fsanitize=fuzzer'], include_directories : t[2],
               dependencies : [worldproj_dep])
  endif
endforeach

test('fuzz-replay', find_program('bash'), args : [files('replay.sh')],
     env : test_env, suite : 'fuzz', timeout : 600,
     depends : fuzz_replays + tools)
