// The actor's channel to the learner: the one place that chooses credentials and channel
// arguments (TLS or plaintext from common/net/security.h; the token travels per call, in
// LearnerLinkOptions.authorization).
#ifndef UBSRL_ACTORS_CHANNEL_H_
#define UBSRL_ACTORS_CHANNEL_H_

#include <grpcpp/channel.h>

#include <memory>
#include <string>

#include "common/net/security.h"

namespace ubsrl::actor {

// A channel to `address` (host:port). Its own reconnect backoff is bounded like the actor's
// (100 ms to 5 s), so a Connect after the learner came back is not failed fast by a channel
// still waiting out gRPC's default 1 s..120 s backoff. Creating it does not connect.
std::shared_ptr<grpc::Channel> MakeLearnerChannel(const std::string& address,
                                                  const net::ClientSecurity& security);

}  // namespace ubsrl::actor

#endif  // UBSRL_ACTORS_CHANNEL_H_
