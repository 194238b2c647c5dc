ubsrl_library(ubsrl_trainer
  SOURCES
    checkpoint_policy.cc
    csv_log.cc
    evaluator.cc
    learning_loop.cc
    local_trainer.cc
    memory_budget.cc
    progress.cc
    recovery_stats.cc
    rollout_buffer.cc
    run_config.cc
    run_dir.cc
    store_learner.cc
  DEPS ubsrl_algo ubsrl_policy ubsrl_replay ubsrl_sim ubsrl_proto ubsrl_io ubsrl_common absl::status
       absl::statusor absl::str_format absl::strings)
