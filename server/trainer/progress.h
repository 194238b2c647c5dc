// Training progress on stderr. On a terminal: one status line rewritten in place ("\r")
// about every 0.5 s, fitted to the terminal's width (FitToWidth: a shorter form, then cut, so
// it never wraps and leaves no stale wrapped lines); otherwise (a log file, journald): a full line
// about every 10 s. Shows env steps, steps/s and updates/s since the last line, the mean return,
// cost and success rate of the recent training episodes, the algorithm's multipliers (all its
// metrics on full lines) and the ETA at a moving average of the speed (weight 0.3 on the latest
// interval, so the fast random warm-up does not linger in it). Not thread-safe. Due() is O(1) and
// allocation-free; printing allocates (twice a second).
#ifndef UBSRL_SERVER_TRAINER_PROGRESS_H_
#define UBSRL_SERVER_TRAINER_PROGRESS_H_

#include <array>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "common/algo/algorithm.h"

namespace ubsrl::trainer {

class Progress {
 public:
  using Clock = std::chrono::steady_clock;

  // `tty` picks the format; `total_steps` is the run's goal, `start_steps`/`start_updates`
  // the counters this process starts from (non-zero after a resume). `columns` is the
  // terminal width for the tty line; 0 asks the terminal at each line (TerminalColumns).
  Progress(std::FILE* out, bool tty, int64_t total_steps, int64_t start_steps,
           int64_t start_updates, int columns = 0);

  // A finished training episode for the recent window (the last kWindow episodes).
  void AddEpisode(double episode_return, double episode_cost, bool success);

  // Whether a line is due now.
  bool Due(Clock::time_point now) const { return now >= next_; }
  // Prints the line for the current counters and `metrics`, and schedules the next one.
  void Print(Clock::time_point now, int64_t env_steps, int64_t updates,
             const std::vector<algo::Metric>& metrics);
  // Words shown after the step count on every later line (the learner service's actors and
  // parameter version); empty: none.
  void set_context(std::string context) { context_ = std::move(context); }
  // A full line of its own (an evaluation result), not overwritten by the status line.
  void Note(const std::string& line);
  // Ends the status line on a terminal (so later output starts on a fresh line).
  void Finish();

 private:
  static constexpr int kWindow = 20;
  struct Episode {
    double ret = 0.0, cost = 0.0;
    bool success = false;
  };

  std::FILE* out_;
  bool tty_;
  int columns_;
  Clock::duration interval_;
  int64_t total_steps_;
  Clock::time_point last_, next_;
  int64_t last_steps_, last_updates_;
  double smoothed_steps_per_s_ = 0.0;
  std::array<Episode, kWindow> recent_;
  int64_t episodes_ = 0;
  bool printed_ = false;
  std::string context_;
};

// The width of the terminal `out` writes to (TIOCGWINSZ), else $COLUMNS, else 80.
int TerminalColumns(std::FILE* out);

// `line` when it is shorter than `columns`, else `shorter` (the same status in fewer
// words, its most important part first), cut to columns - 1 characters ending in "..." when
// it is still too long: what a "\r"-rewritten line may hold without the terminal wrapping it.
std::string FitToWidth(const std::string& line, const std::string& shorter, int columns);

// "1h02m", "3m05s", "12s"; "?" for a negative or non-finite duration.
std::string FormatDuration(double seconds);

}  // namespace ubsrl::trainer

#endif  // UBSRL_SERVER_TRAINER_PROGRESS_H_
