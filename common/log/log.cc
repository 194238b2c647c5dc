#include "common/log/log.h"

#include <grpc/support/log.h>
#include <spdlog/sinks/stdout_sinks.h>
#include <spdlog/spdlog.h>

#include <cstdlib>
#include <memory>

namespace ubsrl::log {
namespace {

spdlog::level::level_enum ToSpd(Level level) {
  switch (level) {
    case Level::kDebug:
      return spdlog::level::debug;
    case Level::kInfo:
      return spdlog::level::info;
    case Level::kWarning:
      return spdlog::level::warn;
    case Level::kError:
      return spdlog::level::err;
  }
  return spdlog::level::info;
}

std::shared_ptr<spdlog::logger> MakeLogger(const std::string& name) {
  // stderr, unbuffered, no colours (journald and docker store the bytes as written).
  auto logger =
      std::make_shared<spdlog::logger>(name, std::make_shared<spdlog::sinks::stderr_sink_mt>());
  logger->set_pattern("%Y-%m-%dT%H:%M:%S.%eZ %n %l: %v", spdlog::pattern_time_type::utc);
  logger->flush_on(spdlog::level::trace);
  return logger;
}

std::shared_ptr<spdlog::logger>& Logger() {
  static std::shared_ptr<spdlog::logger> logger = [] {
    auto l = MakeLogger("ubsrl");
    l->set_level(spdlog::level::info);
    return l;
  }();
  return logger;
}

// gRPC's gpr_log lines, into ours, at their own severity.
void FromGrpc(gpr_log_func_args* args) {
  const Level level = args->severity == GPR_LOG_SEVERITY_ERROR  ? Level::kError
                      : args->severity == GPR_LOG_SEVERITY_INFO ? Level::kInfo
                                                                : Level::kDebug;
  Write(level, std::string("grpc: ") + args->message);
}

}  // namespace

bool ParseLevel(std::string_view text, Level* level) {
  if (text == "debug") {
    *level = Level::kDebug;
  } else if (text == "info") {
    *level = Level::kInfo;
  } else if (text == "warning") {
    *level = Level::kWarning;
  } else if (text == "error") {
    *level = Level::kError;
  } else {
    return false;
  }
  return true;
}

void Init(const std::string& name) {
  std::shared_ptr<spdlog::logger> logger = MakeLogger(name);
  Level level = Level::kInfo;
  const char* env = std::getenv("UBSRL_LOG_LEVEL");
  const bool bad_env = env != nullptr && !ParseLevel(env, &level);
  logger->set_level(ToSpd(level));
  Logger() = logger;
  if (bad_env) {
    Write(Level::kWarning, std::string("UBSRL_LOG_LEVEL='") + env +
                               "' is not debug, info, warning or error; using info");
  }
  gpr_set_log_function(FromGrpc);
  // gRPC's own filter: errors only, unless we log debug.
  gpr_set_log_verbosity(level == Level::kDebug ? GPR_LOG_SEVERITY_DEBUG : GPR_LOG_SEVERITY_ERROR);
}

void SetLevel(Level level) {
  Logger()->set_level(ToSpd(level));
  gpr_set_log_verbosity(level == Level::kDebug ? GPR_LOG_SEVERITY_DEBUG : GPR_LOG_SEVERITY_ERROR);
}

void Write(Level level, const std::string& message) { Logger()->log(ToSpd(level), message); }

}  // namespace ubsrl::log
