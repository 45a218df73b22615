# SPDX-License-Identifier: LGPL-2.1-or-later
# Fuzz targets (-Dfuzz=enabled; scripts/fuzz.sh builds and runs them, docs/fuzzing.md).
# Under clang each target is a libFuzzer binary (the project is then built with
# -fsanitize=fuzzer-no-link for coverage, see scripts/fuzz.sh); elsewhere it links
# standalone-main.c and replays the files it is given.
# (libFuzzer brings its own main: a check program must not have one)
use_libfuzzer = cc.get_id() == 'clang' and cc.links(
  'int LLVMFuzzerTestOneInput (const unsigned char *d, unsigned long n) { return 0; }',
  args : ['-fsanitize=fuzzer'], name : 'libFuzzer')
# scripts/fuzz.sh reads which kind of driver it has (a libFuzzer binary given folders
# without -runs fuzzes forever, writing into them)
configure_file(output : 'driver.txt', configuration : {'DRIVER' : use_libfuzzer ? 'libfuzzer' : 'standalone'},
  input : 'driver.txt.in')
fuzz_link_args = use_libfuzzer ? ['-fsanitize=fuzzer'] : []
fuzz_main = use_libfuzzer ? [] : files('standalone-main.c')
fuzz_inc = include_directories('.', '../lib')

# One line per timing reader of lib/th-timing-readers.c ('auto': the detection);
# scripts/fuzz.sh fails when a reader of the library has no line here.
fuzz_timing_readers = [
  'auto',
  'textgrid',
  'json',
  'polly',
  'azure',
  'elevenlabs',
  'google',
  'festival',
  'htk',
  'grid',
]

fuzz_targets = []
foreach reader : fuzz_timing_readers
  fuzz_targets += executable('fuzz-timing-' + reader, 'fuzz-timing.c', fuzz_main,
    c_args : ['-DTH_FUZZ_READER="' + reader + '"'],
    link_args : fuzz_link_args,
    include_directories : fuzz_inc,
    dependencies : th_dep)
endforeach
fuzz_targets += executable('fuzz-db', 'fuzz-db.c', fuzz_main,
  link_args : fuzz_link_args, include_directories : fuzz_inc, dependencies : th_dep)
fuzz_targets += executable('fuzz-stream', 'fuzz-stream.c', fuzz_main,
  link_args : fuzz_link_args, include_directories : fuzz_inc, dependencies : th_dep)

# The reader names of the library, for scripts/fuzz.sh's check against the table above.
executable('fuzz-list-readers', 'list-readers.c', dependencies : th_dep)
