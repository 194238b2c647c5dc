// SnapshotCell: Load() returns the newest snapshot and version() its version, a replaced
// snapshot lives exactly as long as a reader holds it, versions must rise, and under stress
// (one publisher, 100k versions, 3 readers) readers see rising versions that match the
// payload, and every snapshot is destroyed exactly once.
#include "common/concurrency/snapshot_cell.h"

#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <catch2/catch.hpp>
#include <csignal>
#include <cstdint>
#include <functional>
#include <memory>
#include <thread>
#include <vector>

namespace ubsrl::concurrency {
namespace {

TEST_CASE("SnapshotCell is empty at version 0 before the first Publish", "[snapshot]") {
  SnapshotCell<int> cell;
  CHECK(cell.Load() == nullptr);
  CHECK(cell.version() == 0);
}

TEST_CASE("SnapshotCell Load returns the newest snapshot, version() its version", "[snapshot]") {
  SnapshotCell<int> cell;
  cell.Publish(std::make_shared<const int>(10), 1);
  CHECK(cell.version() == 1);
  std::shared_ptr<const int> held = cell.Load();
  REQUIRE(held != nullptr);
  CHECK(*held == 10);
  cell.Publish(std::make_shared<const int>(20), 5);  // versions may skip
  CHECK(cell.version() == 5);
  CHECK(*cell.Load() == 20);
  CHECK(*held == 10);  // a held snapshot stays valid after it is replaced
}

TEST_CASE("SnapshotCell frees a replaced snapshot once no reader holds it", "[snapshot]") {
  SnapshotCell<int> cell;
  auto first = std::make_shared<const int>(1);
  std::weak_ptr<const int> first_alive = first;
  cell.Publish(std::move(first), 1);
  cell.Publish(std::make_shared<const int>(2), 2);
  CHECK(first_alive.expired());  // nobody held it: gone with the Publish that replaced it

  std::weak_ptr<const int> second_alive = cell.Load();
  std::shared_ptr<const int> reader = cell.Load();
  cell.Publish(std::make_shared<const int>(3), 3);
  CHECK_FALSE(second_alive.expired());  // the reader still holds it
  reader.reset();
  CHECK(second_alive.expired());

  std::weak_ptr<const int> last_alive;
  {
    SnapshotCell<int> scoped;
    scoped.Publish(std::make_shared<const int>(4), 1);
    last_alive = scoped.Load();
    CHECK_FALSE(last_alive.expired());
  }
  CHECK(last_alive.expired());  // the cell's destructor releases the last one
}

// True when `body`, run in a child process, dies of SIGABRT (a failed UBSRL_CHECK).
bool AbortsInChild(const std::function<void()>& body) {
  const pid_t pid = fork();
  if (pid == 0) {
    std::signal(SIGABRT, SIG_DFL);  // die plainly, without Catch2's fatal-signal handler
    body();
    _exit(0);
  }
  int status = 0;
  if (pid < 0 || waitpid(pid, &status, 0) != pid) return false;
  return WIFSIGNALED(status) && WTERMSIG(status) == SIGABRT;
}

TEST_CASE("SnapshotCell CHECKs that versions rise strictly and snapshots are not null",
          "[snapshot]") {
  CHECK(AbortsInChild([] {
    SnapshotCell<int> cell;
    cell.Publish(std::make_shared<const int>(1), 3);
    cell.Publish(std::make_shared<const int>(2), 3);
  }));
  CHECK(AbortsInChild([] {
    SnapshotCell<int> cell;
    cell.Publish(std::make_shared<const int>(1), 0);  // 0 is "nothing published"
  }));
  CHECK(AbortsInChild([] {
    SnapshotCell<int> cell;
    cell.Publish(nullptr, 1);
  }));
  CHECK_FALSE(AbortsInChild([] {
    SnapshotCell<int> cell;
    cell.Publish(std::make_shared<const int>(1), 1);
    cell.Publish(std::make_shared<const int>(2), 2);
  }));
}

// A snapshot that carries its version and counts its own destruction.
struct Payload {
  Payload(uint64_t v, std::vector<std::atomic<int>>* destroyed_by_version)
      : version(v), check(~v), destroyed(destroyed_by_version) {}
  ~Payload() { (*destroyed)[version].fetch_add(1, std::memory_order_relaxed); }
  Payload(const Payload&) = delete;
  Payload& operator=(const Payload&) = delete;

  uint64_t version;
  uint64_t check;  // ~version: a torn or freed payload shows as a mismatch
  std::vector<std::atomic<int>>* destroyed;
};

TEST_CASE("SnapshotCell stress: 3 readers see rising versions, each snapshot dies once",
          "[snapshot][stress]") {
  constexpr uint64_t kVersions = 100'000;
  constexpr int kReaders = 3;
  std::vector<std::atomic<int>> destroyed(kVersions + 1);
  auto cell = std::make_unique<SnapshotCell<Payload>>();
  std::atomic<bool> done{false};
  std::vector<uint64_t> failures(kReaders, 0);
  std::vector<uint64_t> loads(kReaders, 0);
  std::vector<uint64_t> last_seen(kReaders, 0);
  std::vector<std::thread> readers;
  for (int r = 0; r < kReaders; ++r) {
    readers.emplace_back([&, r] {
      uint64_t last = 0;
      for (;;) {
        const bool finished = done.load(std::memory_order_acquire);
        const uint64_t announced = cell->version();
        const std::shared_ptr<const Payload> snapshot = cell->Load();
        ++loads[r];
        if (snapshot == nullptr) {
          failures[r] += announced != 0 || last != 0;
        } else {
          // Never older than version() announced before the Load, nor than the last one.
          failures[r] += snapshot->check != ~snapshot->version || snapshot->version < announced ||
                         snapshot->version < last;
          last = snapshot->version;
        }
        if (finished) break;
      }
      last_seen[r] = last;
    });
  }
  for (uint64_t v = 1; v <= kVersions; ++v) {
    cell->Publish(std::make_shared<const Payload>(v, &destroyed), v);
  }
  done.store(true, std::memory_order_release);
  for (std::thread& t : readers) t.join();

  for (int r = 0; r < kReaders; ++r) {
    INFO("reader " << r << " loads " << loads[r]);
    CHECK(failures[r] == 0);
    CHECK(last_seen[r] == kVersions);  // its Load after `done` got the newest
  }
  CHECK(cell->version() == kVersions);
  uint64_t wrong_count = 0;
  for (uint64_t v = 1; v < kVersions; ++v) wrong_count += destroyed[v].load() != 1;
  CHECK(wrong_count == 0);                  // every replaced snapshot: exactly once
  CHECK(destroyed[kVersions].load() == 0);  // the newest lives while the cell does
  cell.reset();
  CHECK(destroyed[kVersions].load() == 1);
  CHECK(destroyed[0].load() == 0);
}

}  // namespace
}  // namespace ubsrl::concurrency
