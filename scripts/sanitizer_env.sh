# Sourced by scripts/run_sanitizer_tests.sh and scripts/fuzz.sh: sanitizer settings that turn any
# report into a failure (exit code, no recovery), with leak checking on.
_hrisim_root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
export ASAN_OPTIONS="halt_on_error=1:abort_on_error=0:detect_leaks=1:detect_stack_use_after_return=0:strict_string_checks=1:check_initialization_order=1:detect_odr_violation=2${ASAN_OPTIONS:+:$ASAN_OPTIONS}"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1:report_error_type=1${UBSAN_OPTIONS:+:$UBSAN_OPTIONS}"
# Leaks inside third-party libraries only (see the file for why each is there).
export LSAN_OPTIONS="suppressions=${_hrisim_root}/tests/sanitizers/lsan.supp:print_suppressions=0${LSAN_OPTIONS:+:$LSAN_OPTIONS}"
unset _hrisim_root
