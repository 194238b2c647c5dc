# One Catch2 binary per test file here (tests mirror common/; nn/ and algo/ have their own).
file(GLOB common_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
foreach(src IN LISTS common_tests)
  get_filename_component(name ${src} NAME_WE)
  ubsrl_test(common_${name} SOURCES ${src} DEPS ubsrl_common)
endforeach()
