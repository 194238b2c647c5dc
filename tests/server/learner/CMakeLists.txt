# Tests mirror server/learner: the pure parts (validation, the actor registry's sequence rule
# and records, the rate limiter), one Catch2 binary per file. The Connect stream itself is
# tested end to end against a real learner, not here.
ubsrl_test(learner_batch_validation_test SOURCES batch_validation_test.cc DEPS ubsrl_learner)
ubsrl_test(learner_actor_registry_test SOURCES actor_registry_test.cc DEPS ubsrl_learner)
ubsrl_test(learner_rate_limiter_test SOURCES rate_limiter_test.cc DEPS ubsrl_learner)
