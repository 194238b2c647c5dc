# The learner service (DESIGN §3): gRPC ingestion with validation, the actor registry, the rate
# limiter, the learner thread that owns both stores and the algorithm, status.
ubsrl_library(ubsrl_learner
  SOURCES actor_registry.cc batch_validation.cc learner.cc learner_service.cc rate_limiter.cc
  DEPS ubsrl_trainer ubsrl_proto_v1 ubsrl_concurrency ubsrl_cli ubsrl_algo ubsrl_common
       gRPC::grpc++ absl::synchronization absl::status absl::str_format absl::strings)
ubsrl_binary(ubsrl-learner SOURCES learner_main.cc
             DEPS ubsrl_learner ubsrl_tool gRPC::grpc++_reflection)
