#include "actors/channel.h"

#include <grpcpp/create_channel.h>
#include <grpcpp/security/credentials.h>
#include <grpcpp/support/channel_arguments.h>

#include <limits>

namespace ubsrl::actor {

std::shared_ptr<grpc::Channel> MakeLearnerChannel(const std::string& address,
                                                  const net::ClientSecurity& security) {
  grpc::ChannelArguments args;
  args.SetInt(GRPC_ARG_INITIAL_RECONNECT_BACKOFF_MS, 100);
  // In gRPC 1.51 this "minimum backoff" is also the least time a connection attempt gets
  // (subchannel's min_connect_timeout): at 100 ms a loaded machine cut handshakes short
  // ("tcp handshaker shutdown") while the learner was listening. A refused connection still
  // fails at once.
  args.SetInt(GRPC_ARG_MIN_RECONNECT_BACKOFF_MS, 10000);
  args.SetInt(GRPC_ARG_MAX_RECONNECT_BACKOFF_MS, 5000);
  // Snapshots of large networks exceed gRPC's 4 MB default; the learner bounds what it sends.
  args.SetMaxReceiveMessageSize(std::numeric_limits<int>::max());
  security.Apply(&args);
  return grpc::CreateCustomChannel(address, security.credentials, args);
}

}  // namespace ubsrl::actor
