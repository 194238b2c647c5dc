# Scenarios register by existing: every sim/scenarios/<name>.cc is listed in
# scenario_list.inc, which registry.cc expands.
# UBSRL_SCENARIOS (a ;-list) limits the build to some scenarios, for work on one of them.
file(GLOB scenario_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/scenarios/*.cc)
if(UBSRL_SCENARIOS)
  list(FILTER scenario_sources INCLUDE REGEX "/(${UBSRL_SCENARIOS_REGEX})\\.cc$")
endif()
set(scenario_list "")
foreach(src IN LISTS scenario_sources)
  get_filename_component(name ${src} NAME_WE)
  string(APPEND scenario_list "UBSRL_SCENARIO(${name})\n")
endforeach()
set(generated ${CMAKE_CURRENT_BINARY_DIR}/generated)
file(CONFIGURE OUTPUT ${generated}/scenario_list.inc CONTENT "${scenario_list}")

ubsrl_library(ubsrl_sim
  SOURCES
    layout.cc
    multi_robot.cc
    point_robot.cc
    pseudo_lidar.cc
    registry.cc
    render.cc
    rollout.cc
    safe_planner.cc
    scenario_base.cc
    sketch.cc
    world.cc
    ${scenario_sources}
  DEPS ubsrl_io ubsrl_common PkgConfig::ODE absl::status absl::statusor absl::str_format
       absl::strings)
target_include_directories(ubsrl_sim PRIVATE ${generated})


if(UBSRL_BUILD_BENCHMARKS)
  ubsrl_binary(ubsrl-bench-sim SOURCES bench/bench_sim.cc
               DEPS ubsrl_sim absl::flags absl::flags_parse absl::flags_usage absl::strings)
endif()
