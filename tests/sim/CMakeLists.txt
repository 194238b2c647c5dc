ubsrl_test(sim_world_test SOURCES world_test.cc DEPS ubsrl_sim)
ubsrl_test(sim_pseudo_lidar_test SOURCES pseudo_lidar_test.cc DEPS ubsrl_sim)
ubsrl_test(sim_layout_test SOURCES layout_test.cc DEPS ubsrl_sim)
ubsrl_test(sim_safe_planner_test SOURCES safe_planner_test.cc DEPS ubsrl_sim)
ubsrl_test(sim_scenario_contract_test SOURCES scenario_contract_test.cc
           DEPS ubsrl_sim ubsrl_test_alloc_counter)

# One test binary per scenario file: tests/sim/scenarios/<name>_test.cc.
file(GLOB scenario_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/scenarios/*_test.cc)
if(UBSRL_SCENARIOS)
  list(FILTER scenario_tests INCLUDE REGEX "/(${UBSRL_SCENARIOS_REGEX})_test\\.cc$")
endif()
foreach(src IN LISTS scenario_tests)
  get_filename_component(name ${src} NAME_WE)
  ubsrl_test(sim_scenarios_${name} SOURCES ${src} DEPS ubsrl_sim)
endforeach()
