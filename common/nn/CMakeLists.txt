ubsrl_library(ubsrl_nn
  SOURCES
    activation.cc
    adam.cc
    bf16_gemm.cc
    dense.cc
    gemm.cc
    grad_clip.cc
    init.cc
    jvp.cc
    loss.cc
    mlp.cc
    parameter_set.cc
    serialization.cc
    sum_of_squares.cc
    target_update.cc
  DEPS ubsrl_common Eigen3::Eigen ubsrl_proto absl::status absl::statusor absl::str_format
       absl::strings)
# oneDNN stays behind bf16_gemm.cc: no oneDNN headers for our other targets. No source is
# compiled with -fopenmp (linking OpenMP::OpenMP_CXX would compile all of ubsrl_nn with it):
# Eigen turns its expression products (jvp.cc: CPO's Fisher-vector products) into OpenMP
# teams under that flag, and a team of 2 per run oversubscribes the cores beside another run
# (`ubsrl compare --jobs 2`: each of two CPO runs took 2.4x its time alone). bf16_gemm.cc
# only calls omp_set_num_threads(), so it needs the OpenMP runtime, not the flag.
target_link_libraries(ubsrl_nn PRIVATE DNNL::dnnl ${OpenMP_CXX_LIBRARIES})

if(UBSRL_BUILD_BENCHMARKS)
  ubsrl_benchmark(ubsrl-bench-gemm SOURCES bench/bench_gemm.cc DEPS ubsrl_nn)
endif()
