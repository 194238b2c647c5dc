ubsrl_library(ubsrl_tool
  SOURCES compare_command.cc compare_plan.cc compare_table.cc config_flags.cc curve_plot.cc plot_axis.cc
          episode_report.cc eval_command.cc eval_curve.cc heldout_eval.cc scenario_info.cc
          scenarios_command.cc plot_command.cc sim_command.cc status_command.cc status_table.cc train_command.cc
  DEPS ubsrl_cli ubsrl_log ubsrl_net ubsrl_sim ubsrl_proto ubsrl_proto_v1 ubsrl_proto_health ubsrl_algo ubsrl_trainer absl::strings
       absl::str_format)
ubsrl_binary(ubsrl SOURCES main.cc DEPS ubsrl_tool)
