# Tests mirror server/learner: the pure parts (validation, the actor registry's sequence rule
# and records, the rate limiter), one Catch2 binary per file. The Connect stream itself is
# tested end to end against a real learner, not here.
ubsrl_test(learner_batch_validation_test SOURCES batch_validation_test.cc DEPS ubsrl_learner)
ubsrl_test(learner_actor_registry_test SOURCES actor_registry_test.cc DEPS ubsrl_learner)
ubsrl_test(learner_rate_limiter_test SOURCES rate_limiter_test.cc DEPS ubsrl_learner)
# Issue 12's and 13's acceptance tests: real ubsrl-learner, ubsrl-actor and ubsrl processes on loopback
# (tests/support/learner_harness.h), the test speaking the wire API through the generated stub.
# Every wait in them is bounded (and each stops the processes it started, by pid), so they
# need no ctest timeout of their own.
foreach(name e2e bad_input faults auth ops)
  ubsrl_test(learner_${name}_test SOURCES learner_${name}_test.cc
             DEPS ubsrl_learner ubsrl_proto_v1 ubsrl_test_cli gRPC::grpc++)
  add_dependencies(learner_${name}_test ubsrl-learner ubsrl-actor ubsrl)
endforeach()
