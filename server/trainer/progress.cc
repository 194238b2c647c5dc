#include "server/trainer/progress.h"

#include <sys/ioctl.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"

namespace ubsrl::trainer {
namespace {

// The Lagrange multipliers and the SAC entropy weight: what the short line shows.
bool IsMultiplier(const std::string& name) {
  return absl::StartsWith(name, "lambda") || absl::StartsWith(name, "lagrange") ||
         absl::StrContains(name, "alpha");
}

}  // namespace

int TerminalColumns(std::FILE* out) {
  winsize size{};
  if (::ioctl(fileno(out), TIOCGWINSZ, &size) == 0 && size.ws_col > 0) return size.ws_col;
  if (const char* env = std::getenv("COLUMNS"); env != nullptr && std::atoi(env) > 0) {
    return std::atoi(env);
  }
  return 80;
}

std::string FitToWidth(const std::string& line, const std::string& shorter, int columns) {
  const size_t room = static_cast<size_t>(std::max(columns - 1, 1));
  if (line.size() <= room) return line;
  if (shorter.size() <= room) return shorter;
  if (room < 4) return shorter.substr(0, room);
  return shorter.substr(0, room - 3) + "...";
}

std::string FormatDuration(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "?";
  const int64_t s = static_cast<int64_t>(std::llround(seconds));
  if (s >= 3600) return absl::StrFormat("%dh%02dm", s / 3600, (s % 3600) / 60);
  if (s >= 60) return absl::StrFormat("%dm%02ds", s / 60, s % 60);
  return absl::StrFormat("%ds", s);
}

Progress::Progress(std::FILE* out, bool tty, int64_t total_steps, int64_t start_steps,
                   int64_t start_updates, int columns)
    : out_(out),
      tty_(tty),
      columns_(columns),
      interval_(tty ? std::chrono::milliseconds(500) : std::chrono::seconds(10)),
      total_steps_(total_steps),
      last_(Clock::now()),
      next_(last_ + interval_),
      last_steps_(start_steps),
      last_updates_(start_updates) {}

void Progress::AddEpisode(double episode_return, double episode_cost, bool success) {
  recent_[episodes_ % kWindow] = {episode_return, episode_cost, success};
  ++episodes_;
}

void Progress::Print(Clock::time_point now, int64_t env_steps, int64_t updates,
                     const std::vector<algo::Metric>& metrics) {
  const double dt = std::chrono::duration<double>(now - last_).count();
  const double steps_per_s = dt > 0 ? (env_steps - last_steps_) / dt : 0.0;
  const double updates_per_s = dt > 0 ? (updates - last_updates_) / dt : 0.0;
  smoothed_steps_per_s_ =
      smoothed_steps_per_s_ > 0 ? 0.7 * smoothed_steps_per_s_ + 0.3 * steps_per_s : steps_per_s;
  const double eta =
      smoothed_steps_per_s_ > 0 ? (total_steps_ - env_steps) / smoothed_steps_per_s_ : -1.0;

  std::string episodes = "no episode yet";
  const int n = static_cast<int>(std::min<int64_t>(episodes_, kWindow));
  double recent_return = 0, recent_cost = 0, recent_success = 0;
  if (n > 0) {
    for (int k = 0; k < n; ++k) {
      recent_return += recent_[k].ret / n;
      recent_cost += recent_[k].cost / n;
      recent_success += recent_[k].success ? 1.0 / n : 0.0;
    }
    episodes = absl::StrFormat("return %.3g cost %.3g success %.0f%% (last %d)", recent_return,
                               recent_cost, 100 * recent_success, n);
  }
  std::string figures;
  for (const algo::Metric& m : metrics) {
    if (tty_ && !IsMultiplier(m.name)) continue;
    absl::StrAppend(&figures, figures.empty() ? " | " : " ", m.name, " ",
                    absl::StrFormat("%.3g", m.value));
  }
  const double percent = 100.0 * env_steps / std::max<int64_t>(total_steps_, 1);
  const std::string context = context_.empty() ? "" : " | " + context_;
  const std::string line = absl::StrFormat(
      "step %d/%d (%.1f%%) %.0f steps/s %.1f updates/s%s | %s%s | ETA %s", env_steps, total_steps_,
      percent, steps_per_s, updates_per_s, context, episodes, figures, FormatDuration(eta));
  if (tty_) {
    // The same in fewer words, what matters most first: progress, ETA, speed, then the recent
    // episodes and the multipliers.
    std::string recent = "-";
    if (n > 0) {
      recent = absl::StrFormat("ret %.3g cost %.3g succ %.0f%%", recent_return, recent_cost,
                               100 * recent_success);
    }
    const std::string shorter =
        absl::StrFormat("step %d/%d %.0f%% ETA %s %.0f/s%s | %s%s", env_steps, total_steps_,
                        percent, FormatDuration(eta), steps_per_s, context, recent, figures);
    const int columns = columns_ > 0 ? columns_ : TerminalColumns(out_);
    std::fprintf(out_, "\r%s\033[K", FitToWidth(line, shorter, columns).c_str());
  } else {
    std::fprintf(out_, "%s\n", line.c_str());
  }
  std::fflush(out_);
  printed_ = true;
  last_ = now;
  last_steps_ = env_steps;
  last_updates_ = updates;
  next_ = now + interval_;
}

void Progress::Note(const std::string& line) {
  if (tty_ && printed_) std::fputs("\r\033[K", out_);
  std::fprintf(out_, "%s\n", line.c_str());
  std::fflush(out_);
  printed_ = false;
}

void Progress::Finish() {
  if (tty_ && printed_) std::fputc('\n', out_);
  std::fflush(out_);
  printed_ = false;
}

}  // namespace ubsrl::trainer
