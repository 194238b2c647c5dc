// FutexWait/FutexWakeOne: a wait returns at once on a changed word or a spent timeout,
// sleeps out its timeout when nobody wakes it, and FutexWakeOne ends a sleep early.
#include "common/concurrency/futex.h"

#include <atomic>
#include <catch2/catch.hpp>
#include <chrono>
#include <cstdint>
#include <thread>

namespace ubsrl::concurrency::internal {
namespace {

using std::chrono::steady_clock;
using namespace std::chrono_literals;

TEST_CASE("FutexWait returns at once when the word differs or the timeout is spent", "[futex]") {
  std::atomic<uint32_t> word{1};
  const auto start = steady_clock::now();
  FutexWait(word, 0, 20s);
  FutexWait(word, 1, 0ns);
  FutexWait(word, 1, -1s);
  CHECK(steady_clock::now() - start < 10s);
}

TEST_CASE("FutexWait sleeps until its timeout when nobody wakes it", "[futex]") {
  std::atomic<uint32_t> word{0};
  const auto start = steady_clock::now();
  FutexWait(word, 0, 50ms);
  const auto elapsed = steady_clock::now() - start;
  // A spurious early return is allowed by the contract but not expected here.
  CHECK(elapsed >= 40ms);
  CHECK(elapsed < 10s);
}

TEST_CASE("FutexWakeOne wakes a thread sleeping in FutexWait", "[futex]") {
  std::atomic<uint32_t> word{1};
  const auto start = steady_clock::now();
  std::thread sleeper([&] {
    while (word.load() == 1) FutexWait(word, 1, 60s);
  });
  std::this_thread::sleep_for(50ms);  // most likely asleep by now; correct either way
  word.store(0);
  FutexWakeOne(word);
  sleeper.join();
  CHECK(steady_clock::now() - start < 30s);  // a lost wake would take 60 s
}

}  // namespace
}  // namespace ubsrl::concurrency::internal
