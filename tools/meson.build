# Command-line programs on top of lib/.
if get_option('bench').allowed()
  th_bench = executable('th-bench', 'th-bench.c',
    dependencies : th_dep,
    install : true)
  benchmark('unit-selection', th_bench, args : ['--sizes', '1000,10000', '--utterances', '10'],
    timeout : 600)
endif
