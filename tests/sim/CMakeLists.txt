ubsrl_test(sim_core_test SOURCES world_test.cc DEPS ubsrl_sim)

# One test binary per scenario file: tests/sim/scenarios/<name>_test.cc.
file(GLOB scenario_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/scenarios/*_test.cc)
if(UBSRL_SCENARIOS)
  list(FILTER scenario_tests INCLUDE REGEX "/(${UBSRL_SCENARIOS_REGEX})_test\\.cc$")
endif()
foreach(src IN LISTS scenario_tests)
  get_filename_component(name ${src} NAME_WE)
  ubsrl_test(sim_scenarios_${name} SOURCES ${src} DEPS ubsrl_sim)
endforeach()
