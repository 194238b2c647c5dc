ubsrl_test(replay_sum_tree_test SOURCES sum_tree_test.cc DEPS ubsrl_replay)
ubsrl_test(replay_config_test SOURCES replay_config_test.cc DEPS ubsrl_replay)
ubsrl_test(replay_beta_schedule_test SOURCES beta_schedule_test.cc DEPS ubsrl_replay)
ubsrl_test(replay_prioritized_replay_test SOURCES prioritized_replay_test.cc DEPS ubsrl_replay)
ubsrl_test(replay_checkpoint_test SOURCES replay_checkpoint_test.cc DEPS ubsrl_replay)
# Links the allocation counter (it replaces operator new), so it gets a binary of its own.
ubsrl_test(replay_allocation_test SOURCES prioritized_replay_allocation_test.cc
           DEPS ubsrl_replay ubsrl_test_alloc_counter)
