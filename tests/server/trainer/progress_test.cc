#include "server/trainer/progress.h"

#include <catch2/catch.hpp>
#include <cstdio>
#include <string>
#include <vector>

namespace ubsrl::trainer {
namespace {

// Everything written to `f` so far.
std::string Contents(std::FILE* f) {
  std::fflush(f);
  std::rewind(f);
  std::string out;
  for (int c = std::fgetc(f); c != EOF; c = std::fgetc(f)) out.push_back(static_cast<char>(c));
  return out;
}

const std::vector<algo::Metric> kMetrics = {{"critic_loss", 0.25}, {"lambda1", 2.0}};

TEST_CASE("Durations read as h/m/s", "[trainer][progress]") {
  CHECK(FormatDuration(12.4) == "12s");
  CHECK(FormatDuration(185) == "3m05s");
  CHECK(FormatDuration(3720) == "1h02m");
  CHECK(FormatDuration(-1) == "?");
}

TEST_CASE("Log lines carry the counters, episodes and every metric", "[trainer][progress]") {
  std::FILE* f = std::tmpfile();
  REQUIRE(f != nullptr);
  Progress p(f, /*tty=*/false, 1000, 0, 0);
  const auto start = Progress::Clock::now();
  CHECK_FALSE(p.Due(start));
  CHECK_FALSE(p.Due(start + std::chrono::seconds(9)));  // a full line every 10 s
  CHECK(p.Due(start + std::chrono::seconds(11)));
  p.AddEpisode(10.0, 2.0, true);
  p.AddEpisode(20.0, 0.0, false);
  p.Print(start + std::chrono::seconds(10), 500, 100, kMetrics);
  const std::string line = Contents(f);
  INFO(line);
  // 500 steps in the 10 s since construction: 50 steps/s, so 500 more take 10 s.
  CHECK(line.rfind("step 500/1000 (50.0%) 50 steps/s ", 0) == 0);
  CHECK(line.find("return 15 cost 1 success 50% (last 2)") != std::string::npos);
  CHECK(line.find("critic_loss 0.25") != std::string::npos);
  CHECK(line.find("lambda1 2") != std::string::npos);
  CHECK(line.find("| ETA 10s\n") != std::string::npos);
  CHECK(line.back() == '\n');
  std::fclose(f);
}

TEST_CASE("The terminal line is rewritten in place and shows the multipliers",
          "[trainer][progress]") {
  std::FILE* f = std::tmpfile();
  REQUIRE(f != nullptr);
  Progress p(f, /*tty=*/true, 1000, 0, 0, /*columns=*/200);
  const auto start = Progress::Clock::now();
  CHECK(p.Due(start + std::chrono::milliseconds(600)));
  p.Print(start + std::chrono::seconds(1), 100, 0, kMetrics);
  p.Note("eval line");
  p.Finish();
  const std::string out = Contents(f);
  INFO(out);
  CHECK(out.rfind("\rstep 100/1000", 0) == 0);
  CHECK(out.find("no episode yet") != std::string::npos);
  CHECK(out.find("lambda1 2") != std::string::npos);
  CHECK(out.find("critic_loss") == std::string::npos);
  CHECK(out.find("\r\033[Keval line\n") != std::string::npos);
  std::fclose(f);
}

TEST_CASE("The terminal line is fitted to the terminal's width", "[trainer][progress]") {
  std::FILE* f = std::tmpfile();
  REQUIRE(f != nullptr);
  Progress p(f, /*tty=*/true, 300000, 0, 0, /*columns=*/60);
  const auto start = Progress::Clock::now();
  for (int e = 0; e < 3; ++e) p.AddEpisode(12.5, 3.0, e == 0);
  p.Print(start + std::chrono::seconds(2), 1000, 400, kMetrics);
  const std::string out = Contents(f);
  INFO(out);
  // "\r" + at most 59 characters + "\033[K": the shorter form, cut with "...".
  REQUIRE(out.rfind("\r", 0) == 0);
  const size_t end = out.find("\033[K");
  REQUIRE(end != std::string::npos);
  const std::string line = out.substr(1, end - 1);
  CHECK(line.size() == 59);
  CHECK(line.rfind("step 1000/300000 0% ETA ", 0) == 0);
  CHECK(line.substr(56) == "...");
  std::fclose(f);

  CHECK(FitToWidth("0123456789", "short", 11) == "0123456789");
  CHECK(FitToWidth("0123456789", "short", 10) == "short");
  CHECK(FitToWidth("0123456789", "a shorter one", 10) == "a shor...");
  CHECK(FitToWidth("0123456789", "a shorter one", 3) == "a ");
}

}  // namespace
}  // namespace ubsrl::trainer
