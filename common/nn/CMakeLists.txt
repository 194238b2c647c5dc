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
# oneDNN stays behind bf16_gemm.cc: no -fopenmp or oneDNN headers for our other targets.
target_link_libraries(ubsrl_nn PRIVATE DNNL::dnnl OpenMP::OpenMP_CXX)

if(UBSRL_BUILD_BENCHMARKS)
  ubsrl_benchmark(ubsrl-bench-gemm SOURCES bench/bench_gemm.cc DEPS ubsrl_nn)
endif()
