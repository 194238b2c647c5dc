// The learner process's Boost.Asio thread (docs/operations.md): SIGINT and SIGTERM through a
// signal_set, and the optional Prometheus metrics endpoint over HTTP (Boost.Beast).
//
// Signals: every SIGINT or SIGTERM requests the stop (common/stop_signal.h RequestStop) and is
// logged; none ends the process, so the learner always gets to tell its actors, write its
// checkpoint and exit 0 (a second signal, e.g. the SIGTERM `ubsrl train` forwards after a
// terminal's SIGINT to the group, is the same request). After destruction the two signals are
// ignored: the process is exiting with its checkpoint written. A hung learner is for SIGKILL
// (systemd's TimeoutStopSec, docker's stop timeout).
//
// Metrics: GET /metrics answers `render()` as text/plain; version=0.0.4 (HEAD too); any other
// path 404, any other method 405. One request per connection, each bounded by a 10 s timeout,
// requests over 8 KiB refused: a slow or hostile client cannot hold the thread.
// Thread-safety: construct, ServeMetrics and destroy from one thread; `render` and the log
// function run on the Asio thread.
#ifndef UBSRL_SERVER_LEARNER_SERVICE_IO_H_
#define UBSRL_SERVER_LEARNER_SERVICE_IO_H_

#include <functional>
#include <memory>
#include <string>

#include "absl/status/statusor.h"

namespace ubsrl::learner {

class ServiceIo {
 public:
  // Starts the thread and the signal watch; `log` gets one line per signal.
  explicit ServiceIo(std::function<void(const std::string&)> log);
  ~ServiceIo();
  ServiceIo(const ServiceIo&) = delete;
  ServiceIo& operator=(const ServiceIo&) = delete;

  // Listens on `address` ("host:port"; port 0 picks a free one) for the metrics endpoint and
  // returns the port. InvalidArgument for an address that does not parse, Unavailable when it
  // cannot be bound.
  absl::StatusOr<int> ServeMetrics(const std::string& address, std::function<std::string()> render);

 private:
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace ubsrl::learner

#endif  // UBSRL_SERVER_LEARNER_SERVICE_IO_H_
