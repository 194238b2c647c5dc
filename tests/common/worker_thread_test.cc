// WorkerThread: the task runs on another thread when threaded and on the caller's when
// not, Wait() sees everything the task wrote, and many rounds hand over without loss.
#include "common/worker_thread.h"

#include <catch2/catch.hpp>
#include <chrono>
#include <thread>
#include <vector>

namespace ubsrl {
namespace {

TEST_CASE("the task runs on the worker thread, inline when not threaded", "[worker]") {
  for (bool threaded : {true, false}) {
    INFO("threaded " << threaded);
    std::thread::id ran_on;
    WorkerThread worker([&] { ran_on = std::this_thread::get_id(); }, threaded);
    CHECK(worker.threaded() == threaded);
    worker.Start();
    worker.Wait();
    CHECK((ran_on != std::this_thread::get_id()) == threaded);
  }
}

TEST_CASE("Wait() returns after the task and sees its writes, round after round", "[worker]") {
  // Plain (non-atomic) data written by the task and read after Wait(): correct only if
  // Wait() orders the two; 20,000 rounds also exercise every interleaving of the handoff.
  std::vector<int> data(64, 0);
  int rounds_seen = 0;
  WorkerThread worker(
      [&] {
        ++rounds_seen;
        for (int& x : data) x += 1;
      },
      true);
  constexpr int kRounds = 20000;
  long mismatches = 0;
  for (int r = 1; r <= kRounds; ++r) {
    worker.Start();
    worker.Wait();
    for (int x : data) mismatches += x != r ? 1 : 0;
  }
  CHECK(mismatches == 0);
  CHECK(rounds_seen == kRounds);
}

TEST_CASE("the caller's work overlaps the task's", "[worker]") {
  // Both sides sleep 50 ms: a round takes ~50 ms when they overlap, ~100 ms when not.
  WorkerThread worker([] { std::this_thread::sleep_for(std::chrono::milliseconds(50)); }, true);
  const auto start = std::chrono::steady_clock::now();
  worker.Start();
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  worker.Wait();
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  CHECK(seconds < 0.090);
  CHECK(seconds >= 0.050);
}

TEST_CASE("destroying a worker waits for a running task", "[worker]") {
  bool done = false;
  {
    WorkerThread worker(
        [&] {
          std::this_thread::sleep_for(std::chrono::milliseconds(20));
          done = true;
        },
        true);
    worker.Start();
  }
  CHECK(done);
  WorkerThread never_started([] {}, true);  // stops cleanly without a round
}

}  // namespace
}  // namespace ubsrl
