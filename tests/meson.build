# Lib tests use Debian's static Check. Element tests (tests/elements) must use
# gstcheck instead: libgstcheck bundles its own Check, and mixing both makes a
# test run zero checks (see ../shared/STYLE.md).
check_dep = dependency('check')

test_env = environment()
test_env.set('CK_DEFAULT_TIMEOUT', '120')
test_env.set('TH_SOURCE_DIR', meson.project_source_root())
test_env.set('TH_FIXTURES', meson.current_source_dir() / 'fixtures')
test_env.set('G_DEBUG', 'fatal-criticals')

# name : [sources, should_fail]
lib_tests = {
  'phoneme' : ['lib/test-phoneme.c'],
  'timing' : ['lib/test-timing.c'],
  'cost' : ['lib/test-cost.c'],
  'viterbi' : ['lib/test-viterbi.c'],
  'metrics' : ['lib/test-metrics.c'],
}

foreach name, srcs : lib_tests
  exe = executable('test-' + name, srcs,
    dependencies : [th_dep, check_dep])
  test(name, exe, env : test_env, suite : 'lib', timeout : 300)
endforeach

# Meant to fail: proves that the runner counts checks (a runner linked wrongly
# against two Check copies runs zero checks and "passes").
must_fail = executable('test-must-fail', 'lib/test-must-fail.c',
  dependencies : [th_dep, check_dep])
test('must-fail', must_fail, env : test_env, suite : 'lib', should_fail : true)
