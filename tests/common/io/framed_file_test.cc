#include "common/io/framed_file.h"

#include <catch2/catch.hpp>
#include <cstring>
#include <filesystem>
#include <string>

#include "tests/support/temp_dir.h"

namespace ubsrl::io {
namespace {

using ::ubsrl::testing::ReadBytes;
using ::ubsrl::testing::TempDir;
using ::ubsrl::testing::WriteBytes;

constexpr absl::string_view kMagic = "UBSRLTST";

using namespace std::string_literals;

// A payload with zero bytes, high bytes and text.
std::string Payload() { return "frame\0payload \x01\xfe\xff end"s; }

// Reading `path` is refused as damaged: DataLoss naming the file, with `reason` in the message.
void RequireDamaged(const std::string& path, const std::string& reason = "") {
  const absl::StatusOr<std::string> read = ReadFramedFile(path, kMagic);
  INFO(read.status());
  REQUIRE(read.status().code() == absl::StatusCode::kDataLoss);
  const std::string message(read.status().message());
  CHECK(message.find("'" + path + "' is damaged") != std::string::npos);
  CHECK(message.find(reason) != std::string::npos);
}

TEST_CASE("a framed file gives back exactly its payload", "[io]") {
  TempDir dir;
  const std::string path = dir.File("f.pb");
  REQUIRE(WriteFramedFile(path, kMagic, Payload()).ok());
  CHECK(std::filesystem::file_size(path) == kFrameOverheadBytes + Payload().size());
  const std::string bytes = ReadBytes(path);
  CHECK(bytes.substr(0, 8) == kMagic);
  auto read = ReadFramedFile(path, kMagic);
  REQUIRE(read.ok());
  CHECK(*read == Payload());

  REQUIRE(WriteFramedFile(path, kMagic, "").ok());  // an empty payload is a valid frame
  read = ReadFramedFile(path, kMagic);
  REQUIRE(read.ok());
  CHECK(read->empty());
  CHECK(dir.Entries() == std::vector<std::string>{"f.pb"});
}

TEST_CASE("a framed file cut at any byte is refused as damaged", "[io]") {
  TempDir dir;
  const std::string path = dir.File("f.pb");
  REQUIRE(WriteFramedFile(path, kMagic, Payload()).ok());
  const std::string good = ReadBytes(path);
  for (size_t length = 0; length < good.size(); ++length) {
    INFO("cut to " << length << " of " << good.size() << " bytes");
    WriteBytes(path, good.substr(0, length));
    RequireDamaged(path, length == 0                  ? "the file is empty"
                         : length < kFrameHeaderBytes ? "shorter than a 24-byte frame header"
                                                      : "(truncated)");
  }
}

TEST_CASE("a framed file with any single bit flipped is refused as damaged", "[io]") {
  TempDir dir;
  const std::string path = dir.File("f.pb");
  REQUIRE(WriteFramedFile(path, kMagic, Payload()).ok());
  const std::string good = ReadBytes(path);
  for (size_t bit = 0; bit < 8 * good.size(); ++bit) {
    INFO("bit " << bit % 8 << " of byte " << bit / 8);
    std::string bytes = good;
    bytes[bit / 8] = static_cast<char>(bytes[bit / 8] ^ (1 << (bit % 8)));
    WriteBytes(path, bytes);
    RequireDamaged(path);
  }
  // Each field's own reason.
  const auto flipped = [&](size_t byte, int mask = 2) {
    std::string bytes = good;
    bytes[byte] = static_cast<char>(bytes[byte] ^ mask);
    WriteBytes(path, bytes);
  };
  flipped(0);
  RequireDamaged(path, "wrong magic \"WBSRLTST\" (expected \"UBSRLTST\")");
  flipped(8);
  RequireDamaged(path, "unsupported frame version 3 (this build reads version 1)");
  flipped(13);
  RequireDamaged(path, "reserved header field is 512, not 0");
  REQUIRE(Payload().size() == 21);
  flipped(16, 1);  // the length 20: one byte short
  RequireDamaged(path, "(padded)");
  flipped(17);  // the length 533
  RequireDamaged(path, "(truncated)");
  flipped(24 + 3);
  RequireDamaged(path, "checksum mismatch");
  flipped(good.size() - 1);
  RequireDamaged(path, "checksum mismatch");
}

TEST_CASE("a padded framed file is refused as damaged", "[io]") {
  TempDir dir;
  const std::string path = dir.File("f.pb");
  REQUIRE(WriteFramedFile(path, kMagic, Payload()).ok());
  const std::string good = ReadBytes(path);
  WriteBytes(path, good + '\0');
  RequireDamaged(path, "1 byte(s) after the end of the " + std::to_string(good.size()) +
                           "-byte frame (padded)");
  WriteBytes(path, good + good);
  RequireDamaged(path, "(padded)");
}

TEST_CASE("a framed file of another kind, or an unframed protobuf, is refused", "[io]") {
  TempDir dir;
  const std::string path = dir.File("f.pb");
  REQUIRE(WriteFramedFile(path, "UBSRLXYZ", Payload()).ok());
  RequireDamaged(path, "wrong magic \"UBSRLXYZ\" (expected \"UBSRLTST\")");
  CHECK(std::string(ReadFramedFile(path, kMagic).status().message()).find("unframed") ==
        std::string::npos);

  // A checkpoint.pb of a build before framing: a bare proto::Checkpoint (field 1, the
  // config, length-delimited: 0x0A).
  std::string unframed =
      "\x0a\x1a\x0a\x06"
      "circle"
      "\x10\x01";
  unframed.resize(40, '\x01');
  WriteBytes(path, unframed);
  RequireDamaged(path, "it looks like an unframed protobuf");
  // Text is not mistaken for one ('s' is wire type 3).
  WriteBytes(path, "scenario: \"circle\"\nsteps: 1500\n");
  const absl::Status text = ReadFramedFile(path, kMagic).status();
  CHECK(text.code() == absl::StatusCode::kDataLoss);
  CHECK(std::string(text.message()).find("unframed") == std::string::npos);
}

TEST_CASE("reading a missing frame is NotFound, a directory is not a frame", "[io]") {
  TempDir dir;
  const absl::Status missing = ReadFramedFile(dir.File("none.pb"), kMagic).status();
  CHECK(missing.code() == absl::StatusCode::kNotFound);
  CHECK(std::string(missing.message()).find("none.pb") != std::string::npos);
  const absl::Status directory = ReadFramedFile(dir.path(), kMagic).status();
  CHECK(directory.code() == absl::StatusCode::kFailedPrecondition);
  CHECK(std::string(directory.message()).find("is a directory") != std::string::npos);
}

}  // namespace
}  // namespace ubsrl::io
