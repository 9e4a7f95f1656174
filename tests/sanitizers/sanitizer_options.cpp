// The sanitizer runtimes read these before main (tests/cmake/sanitizers.cmake links this file into every
// sanitized test binary). ASAN_OPTIONS and UBSAN_OPTIONS in the environment still override them.

extern "C" {

// Leaks fail the run; globals' constructors may not read another file's uninitialised globals; an allocation the
// machine cannot serve returns null (std::bad_alloc from new and Eigen), as without ASan, so that the tests of
// what the library does then can run.
const char* __asan_default_options() {
  return "detect_leaks=1:check_initialization_order=1:strict_init_order=1:allocator_may_return_null=1";
}

// A report shows its whole stack and stops the test at once, so no later test hides it.
const char* __ubsan_default_options() { return "print_stacktrace=1:halt_on_error=1"; }

}
