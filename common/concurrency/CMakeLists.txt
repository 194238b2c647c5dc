# The learner's lock-free primitives (STYLE.md: tiny, isolated, with their own tests): the
# bounded MPSC ingest queue and the latest-snapshot cell, both header templates; futex.cc
# keeps the Linux futex syscall out of the headers.
ubsrl_library(ubsrl_concurrency SOURCES futex.cc DEPS Threads::Threads)
