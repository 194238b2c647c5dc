#include <catch2/catch.hpp>
#include <cstring>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "common/io/crc32.h"
#include "common/rng.h"
#include "server/replay/prioritized_replay.h"
#include "tests/support/temp_dir.h"

namespace ubsrl::replay {
namespace {

namespace fs = std::filesystem;
using ::ubsrl::testing::ReadBytes;
using ::ubsrl::testing::TempDir;
using ::ubsrl::testing::WriteBytes;

ReplayConfig Config(size_t capacity) {
  ReplayConfig config;
  config.capacity = capacity;
  config.batch_size = 4;
  config.alpha = 0.6;
  return config;
}

std::unique_ptr<PrioritizedReplay> Make(const ReplayConfig& config, size_t width) {
  auto replay = PrioritizedReplay::Create(config, width);
  REQUIRE(replay.ok());
  return *std::move(replay);
}

// 11 rows into 8 slots (the ring wraps), varied priorities and contents.
std::unique_ptr<PrioritizedReplay> Filled() {
  auto replay = Make(Config(8), 3);
  Rng rng(4);
  for (int i = 0; i < 11; ++i) {
    std::vector<float> row = {static_cast<float>(i), static_cast<float>(rng.Normal()), -1.0f};
    if (i % 3 == 0) {
      REQUIRE(replay->Insert(row).ok());
    } else {
      REQUIRE(replay->Insert(row, static_cast<float>(rng.Uniform(0.0, 3.0))).ok());
    }
  }
  REQUIRE(replay->UpdatePriorities(std::vector<ItemId>{5, 9}, std::vector<float>{7.0f, 0.0f}).ok());
  return replay;
}

// Sets the CRC in the trailer of the replay checkpoint `bytes` to the one of its contents.
void FixCrc(std::string* bytes) {
  const uint32_t crc = io::ExtendCrc32(0, bytes->data(), bytes->size() - 8);
  std::memcpy(bytes->data() + bytes->size() - 4, &crc, sizeof(crc));
}

// Loading `path` into a store that held a row is refused with DataLoss ("damaged") and
// leaves the store empty.
void RequireDamaged(PrioritizedReplay& replay, const std::string& path) {
  REQUIRE(replay.Insert(std::vector<float>{1, 2, 3}).ok());
  const absl::Status status = replay.Load(path);
  INFO(status);
  CHECK(status.code() == absl::StatusCode::kDataLoss);
  CHECK(std::string(status.message()).find("'" + path + "' is damaged") != std::string::npos);
  CHECK(replay.size() == 0);
  CHECK(replay.total_inserts() == 0);
}

TEST_CASE("replay Save then Load restores rows, ids, priorities and counters", "[checkpoint]") {
  TempDir dir;
  const std::string path = dir.File("safe.replay");
  auto saved = Filled();
  REQUIRE(saved->Save(path).ok());
  CHECK(dir.Entries() == std::vector<std::string>{"safe.replay"});  // no temp file left
  CHECK(fs::file_size(path) == 64 + 8 * (8 + 8 + 3 * 4) + 8);

  auto loaded = Make(Config(8), 3);
  REQUIRE(loaded->Insert(std::vector<float>{9, 9, 9}).ok());  // replaced by Load
  const absl::Status status = loaded->Load(path);
  REQUIRE(status.ok());
  CHECK(loaded->size() == saved->size());
  CHECK(loaded->total_inserts() == 11);
  CHECK(loaded->TotalPriority() == saved->TotalPriority());
  CHECK(loaded->MaxPriority() == saved->MaxPriority());
  for (ItemId id = 0; id < 11; ++id) {
    INFO("id " << id);
    REQUIRE(loaded->Contains(id) == saved->Contains(id));
    if (!saved->Contains(id)) continue;
    CHECK(loaded->Priority(id) == saved->Priority(id));
    const auto a = saved->Row(id);
    const auto b = loaded->Row(id);
    CHECK(std::vector<float>(a.begin(), a.end()) == std::vector<float>(b.begin(), b.end()));
  }

  // Both stores go on identically: same next id and slot, same samples under one seed.
  const std::vector<float> row = {1, 2, 3};
  CHECK(*saved->Insert(row) == 11);
  CHECK(*loaded->Insert(row) == 11);
  SampleBatch a(4, 3), b(4, 3);
  Rng rng_a(8), rng_b(8);
  REQUIRE(saved->Sample(0.5, rng_a, a.output()).ok());
  REQUIRE(loaded->Sample(0.5, rng_b, b.output()).ok());
  for (size_t k = 0; k < 4; ++k) {
    CHECK(a.ids()[k] == b.ids()[k]);
    CHECK(a.weights()[k] == b.weights()[k]);
  }
}

TEST_CASE("an empty replay store round-trips through a checkpoint", "[checkpoint]") {
  TempDir dir;
  const std::string path = dir.File("empty.replay");
  REQUIRE(Make(Config(8), 3)->Save(path).ok());
  auto loaded = Make(Config(8), 3);
  REQUIRE(loaded->Load(path).ok());
  CHECK(loaded->size() == 0);
  CHECK(*loaded->Insert(std::vector<float>{1, 2, 3}) == 0);
}

TEST_CASE("replay Load rejects foreign, corrupted and mismatched files clearly", "[checkpoint]") {
  TempDir dir;
  const std::string path = dir.File("safe.replay");
  REQUIRE(Filled()->Save(path).ok());
  const std::string good = ReadBytes(path);

  struct Case {
    std::string name;
    std::string bytes;
    absl::StatusCode code;
    std::string message;
  };
  std::vector<Case> cases;
  std::string bytes = good;
  bytes[0] = 'X';  // the trailer still says this is a replay checkpoint
  cases.push_back({"bad magic", bytes, absl::StatusCode::kDataLoss, "damaged: bad magic"});
  bytes.assign(good.size(), 'X');
  cases.push_back(
      {"foreign file", bytes, absl::StatusCode::kInvalidArgument, "not a ubsrl replay checkpoint"});
  bytes = good;
  bytes[8] = 2;
  cases.push_back(
      {"version, bad CRC", bytes, absl::StatusCode::kDataLoss,
       "checksum mismatch (the header says: " + path + ": replay checkpoint version 2"});
  FixCrc(&bytes);
  cases.push_back({"version", bytes, absl::StatusCode::kInvalidArgument, "version 2"});
  bytes = good;
  bytes[16] ^= 4;  // capacity 12: believed only with an intact CRC
  cases.push_back({"capacity, bad CRC", bytes, absl::StatusCode::kDataLoss, "checksum mismatch"});
  FixCrc(&bytes);
  cases.push_back({"capacity", bytes, absl::StatusCode::kFailedPrecondition,
                   "checkpoint capacity 12, store capacity 8"});
  bytes = good;
  bytes[64 + 8 * 16 + 5] ^= 0x10;  // a row byte
  cases.push_back({"flipped row bit", bytes, absl::StatusCode::kDataLoss, "checksum"});
  bytes = good;
  bytes.back() ^= 1;  // the CRC itself
  cases.push_back({"flipped crc bit", bytes, absl::StatusCode::kDataLoss, "checksum"});
  bytes = good;
  bytes.resize(good.size() - 20);
  cases.push_back({"truncated", bytes, absl::StatusCode::kDataLoss, "truncated"});
  bytes.resize(10);
  cases.push_back({"shorter than a header", bytes, absl::StatusCode::kDataLoss, "too short"});

  for (const Case& c : cases) {
    WriteBytes(path, c.bytes);
    auto replay = Make(Config(8), 3);
    REQUIRE(replay->Insert(std::vector<float>{1, 2, 3}).ok());
    const absl::Status status = replay->Load(path);
    INFO(c.name << ": " << status);
    CHECK(status.code() == c.code);
    CHECK(std::string(status.message()).find(c.message) != std::string::npos);
    CHECK(replay->size() == 0);  // a failed load leaves the store empty
    CHECK(replay->total_inserts() == 0);
  }

  WriteBytes(path, good);
  const auto mismatch = [&](const ReplayConfig& config, size_t width) {
    auto replay = Make(config, width);
    return replay->Load(path);
  };
  const absl::Status width = mismatch(Config(8), 4);
  CHECK(width.code() == absl::StatusCode::kFailedPrecondition);
  CHECK(std::string(width.message()).find("row_width 3, store row_width 4") != std::string::npos);
  const absl::Status capacity = mismatch(Config(16), 3);
  CHECK(capacity.code() == absl::StatusCode::kFailedPrecondition);
  CHECK(std::string(capacity.message()).find("capacity 8, store capacity 16") != std::string::npos);
  ReplayConfig other_alpha = Config(8);
  other_alpha.alpha = 0.7;
  CHECK(mismatch(other_alpha, 3).code() == absl::StatusCode::kFailedPrecondition);
  CHECK(mismatch(Config(8), 3).ok());

  const absl::Status missing = Make(Config(8), 3)->Load(dir.File("nope.replay"));
  CHECK(missing.code() == absl::StatusCode::kNotFound);
  CHECK(std::string(missing.message()).find("nope.replay") != std::string::npos);
}

// Cuts: every length 0 .. size - 1 of the 296-byte file (the header, ids, priorities, rows and
// trailer each cut at every byte). Flips: every bit of the file, one at a time.
TEST_CASE("replay Load refuses a checkpoint cut anywhere or with any bit flipped", "[checkpoint]") {
  TempDir dir;
  const std::string path = dir.File("safe.replay");
  REQUIRE(Filled()->Save(path).ok());
  const std::string good = ReadBytes(path);
  REQUIRE(good.size() == 296);
  auto replay = Make(Config(8), 3);
  for (size_t length = 0; length < good.size(); ++length) {
    INFO("cut to " << length << " bytes");
    WriteBytes(path, good.substr(0, length));
    RequireDamaged(*replay, path);
  }
  for (size_t bit = 0; bit < 8 * good.size(); ++bit) {
    INFO("bit " << bit % 8 << " of byte " << bit / 8);
    std::string bytes = good;
    bytes[bit / 8] = static_cast<char>(bytes[bit / 8] ^ (1 << (bit % 8)));
    WriteBytes(path, bytes);
    RequireDamaged(*replay, path);
  }
  WriteBytes(path, good + '\0');
  RequireDamaged(*replay, path);
  WriteBytes(path, good);
  REQUIRE(replay->Load(path).ok());
  CHECK(replay->total_inserts() == 11);
}

TEST_CASE("replay Save reports an unwritable path", "[checkpoint]") {
  const absl::Status status = Filled()->Save("/nonexistent_ubsrl_dir/x.replay");
  CHECK_FALSE(status.ok());
  CHECK(std::string(status.message()).find("/nonexistent_ubsrl_dir/x.replay.tmp") !=
        std::string::npos);
}

}  // namespace
}  // namespace ubsrl::replay
