#include "server/learner/service_io.h"

#include <signal.h>

#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/signal_set.hpp>
#include <boost/asio/strand.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <chrono>
#include <thread>
#include <utility>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "common/stop_signal.h"

namespace ubsrl::learner {
namespace {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
using tcp = asio::ip::tcp;

constexpr auto kRequestTimeout = std::chrono::seconds(10);
constexpr size_t kMaxRequestBytes = 8 * 1024;

// One connection: read one request, answer it, close.
class MetricsSession : public std::enable_shared_from_this<MetricsSession> {
 public:
  MetricsSession(tcp::socket socket, const std::function<std::string()>* render)
      : stream_(std::move(socket)), render_(render) {
    parser_.body_limit(0);
    parser_.header_limit(kMaxRequestBytes);
  }

  void Start() {
    stream_.expires_after(kRequestTimeout);
    http::async_read(stream_, buffer_, parser_,
                     [self = shared_from_this()](beast::error_code ec, size_t) {
                       if (!ec) self->Answer(self->parser_.get());
                     });
  }

 private:
  void Answer(const http::request<http::empty_body>& request) {
    response_.version(request.version());
    response_.keep_alive(false);
    response_.set(http::field::server, "ubsrl-learner");
    if (request.method() != http::verb::get && request.method() != http::verb::head) {
      response_.result(http::status::method_not_allowed);
      response_.set(http::field::allow, "GET, HEAD");
      response_.body() = "only GET /metrics\n";
    } else if (request.target() != "/metrics") {
      response_.result(http::status::not_found);
      response_.body() = "not found: the metrics are at /metrics\n";
    } else {
      response_.result(http::status::ok);
      response_.body() = (*render_)();
    }
    response_.set(http::field::content_type, response_.result() == http::status::ok
                                                 ? "text/plain; version=0.0.4; charset=utf-8"
                                                 : "text/plain; charset=utf-8");
    response_.prepare_payload();
    if (request.method() == http::verb::head) response_.body().clear();
    http::async_write(stream_, response_, [self = shared_from_this()](beast::error_code, size_t) {
      beast::error_code ignored;
      self->stream_.socket().shutdown(tcp::socket::shutdown_send, ignored);
    });
  }

  beast::tcp_stream stream_;
  beast::flat_buffer buffer_;
  http::request_parser<http::empty_body> parser_;
  http::response<http::string_body> response_;
  const std::function<std::string()>* render_;
};

}  // namespace

struct ServiceIo::State {
  asio::io_context io;
  asio::signal_set signals{io, SIGINT, SIGTERM};
  std::function<void(const std::string&)> log;
  std::function<std::string()> render;
  std::unique_ptr<tcp::acceptor> acceptor;
  std::thread thread;

  void WaitSignal() {
    signals.async_wait([this](const beast::error_code& ec, int signal) {
      if (ec) return;  // cancelled: the destructor
      RequestStop();
      log(absl::StrCat(signal == SIGINT ? "SIGINT" : "SIGTERM",
                       ": stopping (the actors are told, then the checkpoint is written)"));
      WaitSignal();
    });
  }

  void Accept() {
    acceptor->async_accept(asio::make_strand(io), [this](beast::error_code ec, tcp::socket s) {
      if (ec == asio::error::operation_aborted) return;
      if (!ec) std::make_shared<MetricsSession>(std::move(s), &render)->Start();
      Accept();
    });
  }
};

ServiceIo::ServiceIo(std::function<void(const std::string&)> log)
    : state_(std::make_unique<State>()) {
  state_->log = std::move(log);
  state_->WaitSignal();
  state_->thread = std::thread([s = state_.get()] { s->io.run(); });
}

ServiceIo::~ServiceIo() {
  // From here on the process is exiting: a late signal must not kill it before exit(0).
  ::signal(SIGINT, SIG_IGN);
  ::signal(SIGTERM, SIG_IGN);
  asio::post(state_->io, [s = state_.get()] {
    beast::error_code ignored;
    s->signals.cancel(ignored);
    if (s->acceptor != nullptr) s->acceptor->close(ignored);
    s->io.stop();
  });
  state_->thread.join();
}

absl::StatusOr<int> ServiceIo::ServeMetrics(const std::string& address,
                                            std::function<std::string()> render) {
  const size_t colon = address.rfind(':');
  int port = -1;
  if (colon == std::string::npos || !absl::SimpleAtoi(address.substr(colon + 1), &port) ||
      port < 0 || port > 65535) {
    return absl::InvalidArgumentError(
        absl::StrCat("--metrics-address: '", address, "' is not host:port"));
  }
  std::string host = address.substr(0, colon);
  if (host.size() >= 2 && host.front() == '[' && host.back() == ']') {
    host = host.substr(1, host.size() - 2);
  }
  if (host == "localhost") host = "127.0.0.1";
  beast::error_code ec;
  const asio::ip::address ip = asio::ip::make_address(host, ec);
  if (ec) {
    return absl::InvalidArgumentError(
        absl::StrCat("--metrics-address: '", host, "' is not an IP address (", ec.message(), ")"));
  }
  auto acceptor = std::make_unique<tcp::acceptor>(state_->io);
  const tcp::endpoint endpoint(ip, static_cast<uint16_t>(port));
  acceptor->open(endpoint.protocol(), ec);
  if (!ec) acceptor->set_option(asio::socket_base::reuse_address(true), ec);
  if (!ec) acceptor->bind(endpoint, ec);
  if (!ec) acceptor->listen(asio::socket_base::max_listen_connections, ec);
  if (ec) {
    return absl::UnavailableError(
        absl::StrCat("--metrics-address: cannot listen on ", address, ": ", ec.message()));
  }
  const int bound = acceptor->local_endpoint().port();
  // Hand the acceptor to the Asio thread, which owns it from now on.
  asio::post(state_->io,
             [s = state_.get(), a = acceptor.release(), r = std::move(render)]() mutable {
               s->render = std::move(r);
               s->acceptor.reset(a);
               s->Accept();
             });
  return bound;
}

}  // namespace ubsrl::learner
