# One Catch2 binary per test file here (tests mirror common/algo).
file(GLOB algo_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
foreach(src IN LISTS algo_tests)
  get_filename_component(name ${src} NAME_WE)
  ubsrl_test(algo_${name} SOURCES ${src} DEPS ubsrl_algo ubsrl_test_alloc_counter)
endforeach()
