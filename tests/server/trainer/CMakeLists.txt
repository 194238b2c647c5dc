# Tests mirror server/trainer; the `ubsrl train` command tests live here too (they drive
# the trainer through the built binary).
ubsrl_test(trainer_best_eval_test SOURCES best_eval_test.cc DEPS ubsrl_trainer)
ubsrl_test(trainer_recovery_stats_test SOURCES recovery_stats_test.cc DEPS ubsrl_trainer)
ubsrl_test(trainer_run_config_test SOURCES run_config_test.cc DEPS ubsrl_trainer)
ubsrl_test(trainer_csv_log_test SOURCES csv_log_test.cc DEPS ubsrl_trainer)
ubsrl_test(trainer_progress_test SOURCES progress_test.cc DEPS ubsrl_trainer)
# Replaces the global operator new to count allocations, so it gets a binary of its own.
ubsrl_test(trainer_store_learner_test SOURCES store_learner_test.cc
           DEPS ubsrl_trainer ubsrl_test_alloc_counter)
ubsrl_test(trainer_local_trainer_test SOURCES local_trainer_test.cc DEPS ubsrl_trainer)
ubsrl_test(trainer_train_command_test SOURCES train_command_test.cc DEPS ubsrl_trainer)
add_dependencies(trainer_train_command_test ubsrl)
ubsrl_test(trainer_local_trainer_allocation_test SOURCES local_trainer_allocation_test.cc
           DEPS ubsrl_trainer ubsrl_test_alloc_counter)
ubsrl_test(trainer_rollout_buffer_test SOURCES rollout_buffer_test.cc DEPS ubsrl_trainer)
ubsrl_test(trainer_on_policy_trainer_test SOURCES on_policy_trainer_test.cc DEPS ubsrl_trainer)
