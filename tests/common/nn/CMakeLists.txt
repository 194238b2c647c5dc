# One Catch2 binary per source file of common/nn (tests mirror the tree).
foreach(name activation adam bf16_gemm dense gemm grad_clip init jvp loss mlp no_allocation
             parameter_set serialization sum_of_squares target_update)
  ubsrl_test(nn_${name}_test SOURCES ${name}_test.cc DEPS ubsrl_nn)
  if(name STREQUAL "no_allocation")
    target_link_libraries(nn_${name}_test PRIVATE ubsrl_test_alloc_counter)
  endif()
endforeach()
