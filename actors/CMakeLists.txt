# The actor process: env batch, batching, the unacked buffer, the learner stream. Links
# common/ and sim/ only (never server/).
ubsrl_library(ubsrl_actor
  SOURCES
    actor.cc
    backoff.cc
    batcher.cc
    channel.cc
    env_batch.cc
    handshake.cc
    inbox.cc
    learner_link.cc
    unacked_buffer.cc
  DEPS ubsrl_policy ubsrl_transition ubsrl_update_schedule ubsrl_sim ubsrl_cli ubsrl_net ubsrl_log ubsrl_common ubsrl_proto_v1
       gRPC::grpc++ absl::status absl::statusor absl::str_format absl::strings
       absl::synchronization absl::time Threads::Threads)
ubsrl_binary(ubsrl-actor SOURCES main.cc DEPS ubsrl_actor)
