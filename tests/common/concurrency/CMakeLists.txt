# Tests mirror common/concurrency; run them in the ThreadSanitizer build too
# (UBSRL_SANITIZE=thread), which is where a wrong memory order shows.
foreach(name bounded_mpsc_queue futex snapshot_cell)
  ubsrl_test(concurrency_${name}_test SOURCES ${name}_test.cc DEPS ubsrl_concurrency)
endforeach()
