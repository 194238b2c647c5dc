// WorkerThread: the task runs on another thread when threaded and on the caller's when
// not, at the same time as the caller's work, Wait() sees everything the task wrote, and
// many rounds hand over without loss.
#include "common/worker_thread.h"

#include <atomic>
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
  // Wait() orders the two (x86 hides a wrong memory order; the tsan build does not).
  std::vector<int> data(64, 0);
  int rounds_seen = 0;
  WorkerThread worker(
      [&] {
        ++rounds_seen;
        for (int& x : data) x += 1;
      },
      true);
  constexpr int kRounds = 2000;
  long mismatches = 0;
  for (int r = 1; r <= kRounds; ++r) {
    worker.Start();
    worker.Wait();
    for (int x : data) mismatches += x != r ? 1 : 0;
  }
  CHECK(mismatches == 0);
  CHECK(rounds_seen == kRounds);
}

TEST_CASE("the task runs while the caller goes on", "[worker]") {
  // The task waits for a flag the caller sets only after Start() has returned: it can see
  // it only if the two run at once (bounded at 10 s, so a broken worker fails, not hangs).
  std::atomic<bool> caller_went_on{false};
  bool task_saw_it = false;
  WorkerThread worker(
      [&] {
        const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(10);
        while (!caller_went_on.load() && std::chrono::steady_clock::now() < give_up) {
          std::this_thread::yield();
        }
        task_saw_it = caller_went_on.load();
      },
      true);
  worker.Start();
  caller_went_on.store(true);
  worker.Wait();
  CHECK(task_saw_it);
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
