# Tests mirror actors/ (the gRPC stream itself is tested end to end with a real learner, not
# mocked here).
foreach(name backoff batcher handshake unacked_buffer)
  ubsrl_test(actors_${name}_test SOURCES ${name}_test.cc DEPS ubsrl_actor)
endforeach()
# The stepping tests take their snapshots from a real algorithm (test_snapshot.h).
ubsrl_test(actors_env_batch_test SOURCES env_batch_test.cc DEPS ubsrl_actor ubsrl_algo)
# Replaces the global operator new to count allocations, so it gets a binary of its own.
ubsrl_test(actors_env_batch_allocation_test SOURCES env_batch_allocation_test.cc
           DEPS ubsrl_actor ubsrl_algo ubsrl_test_alloc_counter)
