# Tests of common/policy. The allocation test has its own binary: it replaces operator new.
ubsrl_test(policy_test SOURCES policy_test.cc DEPS ubsrl_policy ubsrl_algo)
ubsrl_test(policy_allocation_test SOURCES policy_allocation_test.cc
           DEPS ubsrl_policy ubsrl_algo ubsrl_test_alloc_counter)
