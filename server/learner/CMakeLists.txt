# The learner service (docs/design.md §3): gRPC ingestion with validation, the actor registry, the rate
# limiter, the learner thread that owns both stores and the algorithm, status.
ubsrl_library(ubsrl_learner
  SOURCES actor_registry.cc batch_validation.cc learner.cc learner_service.cc prometheus_text.cc
          rate_limiter.cc service_io.cc
  DEPS ubsrl_trainer ubsrl_proto_v1 ubsrl_concurrency ubsrl_cli ubsrl_net ubsrl_log ubsrl_algo ubsrl_common
       gRPC::grpc++ Boost::headers absl::synchronization absl::status absl::str_format absl::strings)
ubsrl_binary(ubsrl-learner SOURCES learner_main.cc
             DEPS ubsrl_learner ubsrl_tool gRPC::grpc++_reflection)

if(UBSRL_BUILD_BENCHMARKS)
  # Issue 12's benchmarks (never run by ctest): ingest into the learner's stores against raw
  # gRPC, many streams held, and env steps/s of real actor processes.
  ubsrl_library(ubsrl_learner_bench
    SOURCES bench/bench_support.cc bench/learner_process.cc bench/raw_ingest_service.cc
            bench/synthetic_actor.cc
    DEPS ubsrl_actor ubsrl_proto_v1 ubsrl_transition ubsrl_cli ubsrl_common gRPC::grpc++
         absl::random_random absl::status absl::statusor absl::str_format absl::strings
         absl::synchronization)
  ubsrl_binary(ubsrl-bench-ingest SOURCES bench/bench_ingest.cc
               DEPS ubsrl_learner_bench ubsrl_learner ubsrl_sim absl::flags absl::flags_parse
                    absl::flags_usage)
  ubsrl_binary(ubsrl-bench-actors SOURCES bench/bench_actors.cc
               DEPS ubsrl_learner_bench absl::flags absl::flags_parse absl::flags_usage)
  # They run these binaries from build/bin.
  add_dependencies(ubsrl-bench-ingest ubsrl-learner)
  add_dependencies(ubsrl-bench-actors ubsrl-learner ubsrl-actor)
endif()

if(UBSRL_SANITIZE STREQUAL "thread")
  # Boost.Asio's completion handlers end with std::atomic_thread_fence, which GCC warns
  # ThreadSanitizer does not model (-Wtsan, an error here with -Werror). Asio's hand-overs
  # between threads are mutexes and its reactor's syscalls, which it does model.
  set_source_files_properties(service_io.cc PROPERTIES COMPILE_OPTIONS -Wno-tsan)
endif()
