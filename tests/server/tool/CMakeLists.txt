# The ubsrl tool through its built binary.
ubsrl_test(tool_cli_test SOURCES cli_test.cc DEPS ubsrl_test_cli)
add_dependencies(tool_cli_test ubsrl ubsrl-learner ubsrl-actor)
# What `ubsrl --version` must say, and where the README is (its command section is checked).
target_compile_definitions(tool_cli_test PRIVATE
  UBSRL_TEST_VERSION="${PROJECT_VERSION}" UBSRL_TEST_BUILD_TYPE="${CMAKE_BUILD_TYPE}"
  UBSRL_TEST_CODEGEN="$<IF:$<BOOL:${UBSRL_NATIVE}>,native,x86-64-v3>"
  UBSRL_TEST_SANITIZER="$<IF:$<STREQUAL:${UBSRL_SANITIZE},>,none,${UBSRL_SANITIZE}>"
  UBSRL_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# checkpoint.pb and best.pb cut or bit-flipped, through the built binary.
ubsrl_test(tool_damaged_checkpoint_test SOURCES damaged_checkpoint_test.cc DEPS ubsrl_test_cli)
add_dependencies(tool_damaged_checkpoint_test ubsrl)
# `ubsrl plot` on hand-made and trained run folders, through the built binary.
ubsrl_test(tool_plot_test SOURCES plot_test.cc DEPS ubsrl_test_cli)
add_dependencies(tool_plot_test ubsrl)
target_compile_definitions(tool_plot_test PRIVATE UBSRL_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# `ubsrl status`'s table from hand-made status messages (status_table.h).
ubsrl_test(tool_status_table_test SOURCES status_table_test.cc DEPS ubsrl_tool ubsrl_test_cli)
# The plot's axes (plot_axis.h).
ubsrl_test(tool_plot_axis_test SOURCES plot_axis_test.cc DEPS ubsrl_tool)
# `ubsrl compare`'s table arithmetic on hand-made inputs (compare_table.h).
ubsrl_test(tool_compare_table_test SOURCES compare_table_test.cc DEPS ubsrl_tool ubsrl_test_cli)
# `ubsrl compare` end to end through the built binary: tiny runs, rerun, interrupt, bad input.
ubsrl_test(tool_compare_test SOURCES compare_test.cc DEPS ubsrl_test_cli)
add_dependencies(tool_compare_test ubsrl)
# `ubsrl eval --robots` (other robot counts than training's) and the formation errors of
# `ubsrl sim` / `ubsrl eval`, through the built binary.
ubsrl_test(tool_eval_robots_test SOURCES eval_robots_test.cc DEPS ubsrl_test_cli)
add_dependencies(tool_eval_robots_test ubsrl)
# heldout.json written and read back (heldout_eval.h).
ubsrl_test(tool_heldout_eval_test SOURCES heldout_eval_test.cc DEPS ubsrl_tool)
