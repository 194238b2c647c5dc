#include "common/io/atomic_file.h"

#include <sys/stat.h>

#include <catch2/catch.hpp>
#include <filesystem>
#include <string>
#include <vector>

#include "tests/support/temp_dir.h"

namespace ubsrl::io {
namespace {

using ::ubsrl::testing::ReadBytes;
using ::ubsrl::testing::TempDir;
using ::ubsrl::testing::WriteBytes;

bool Has(const absl::Status& status, const std::string& words) {
  return std::string(status.message()).find(words) != std::string::npos;
}

TEST_CASE("WriteFileAtomically replaces the contents and leaves no temp file", "[io]") {
  TempDir dir;
  const std::string path = dir.File("state.pb");
  REQUIRE(WriteFileAtomically(path, "first").ok());
  CHECK(ReadBytes(path) == "first");
  const std::string binary("new\0contents\n", 13);
  REQUIRE(WriteFileAtomically(path, binary).ok());
  CHECK(ReadBytes(path) == binary);
  REQUIRE(WriteFileAtomically(path, "").ok());
  CHECK(ReadBytes(path).empty());
  CHECK(dir.Entries() == std::vector<std::string>{"state.pb"});
}

TEST_CASE("AtomicFileWriter streams many appends into one file", "[io]") {
  TempDir dir;
  const std::string path = dir.File("big.bin");
  auto writer = AtomicFileWriter::Open(path);
  REQUIRE(writer.ok());
  std::string expected;
  for (int piece = 0; piece < 300; ++piece) {
    const std::string bytes(1000 + piece, static_cast<char>('a' + piece % 26));
    REQUIRE(writer->Append(bytes).ok());
    expected += bytes;
  }
  CHECK_FALSE(std::filesystem::exists(path));  // nothing at `path` before Commit
  REQUIRE(writer->Commit().ok());
  CHECK(writer->temp_path().empty());
  CHECK(ReadBytes(path) == expected);
  CHECK(dir.Entries() == std::vector<std::string>{"big.bin"});

  const absl::Status again = writer->Append("late");
  CHECK(again.code() == absl::StatusCode::kFailedPrecondition);
  CHECK(writer->Commit().code() == absl::StatusCode::kFailedPrecondition);
  CHECK(ReadBytes(path) == expected);
}

TEST_CASE("an uncommitted writer leaves the old file untouched and no temp file", "[io]") {
  TempDir dir;
  const std::string path = dir.File("checkpoint.pb");
  REQUIRE(WriteFileAtomically(path, "old").ok());
  std::string temp;
  {
    auto writer = AtomicFileWriter::Open(path);
    REQUIRE(writer.ok());
    REQUIRE(writer->Append("new, never committed").ok());
    temp = writer->temp_path();
    CHECK(temp.rfind(path + ".tmp.", 0) == 0);
    CHECK(std::filesystem::exists(temp));
    CHECK(ReadBytes(path) == "old");
  }
  CHECK_FALSE(std::filesystem::exists(temp));
  CHECK(ReadBytes(path) == "old");
  CHECK(dir.Entries() == std::vector<std::string>{"checkpoint.pb"});
}

TEST_CASE("two writers of one path never share a temp file, the last commit wins", "[io]") {
  TempDir dir;
  const std::string path = dir.File("best.pb");
  auto a = AtomicFileWriter::Open(path);
  auto b = AtomicFileWriter::Open(path);
  REQUIRE(a.ok());
  REQUIRE(b.ok());
  CHECK(a->temp_path() != b->temp_path());
  REQUIRE(a->Append("from a").ok());
  REQUIRE(b->Append("from b").ok());
  REQUIRE(a->Commit().ok());
  CHECK(ReadBytes(path) == "from a");
  REQUIRE(b->Commit().ok());
  CHECK(ReadBytes(path) == "from b");
  CHECK(dir.Entries() == std::vector<std::string>{"best.pb"});
}

TEST_CASE("a moved writer keeps its temp file, the moved-from one owns nothing", "[io]") {
  TempDir dir;
  const std::string path = dir.File("moved.bin");
  auto opened = AtomicFileWriter::Open(path);
  REQUIRE(opened.ok());
  AtomicFileWriter writer = *std::move(opened);
  REQUIRE(writer.Append("moved").ok());
  {
    AtomicFileWriter other = std::move(writer);
    REQUIRE(other.Append(" twice").ok());
    writer = std::move(other);
  }
  REQUIRE(writer.Commit().ok());
  CHECK(ReadBytes(path) == "moved twice");
  CHECK(dir.Entries() == std::vector<std::string>{"moved.bin"});
}

TEST_CASE("failed writes name the file, keep the old contents and leave no temp file", "[io]") {
  TempDir dir;

  // The directory is missing: nothing is created.
  const std::string missing = dir.File("no_such_dir/checkpoint.pb");
  const absl::Status no_dir = WriteFileAtomically(missing, "x");
  CHECK(no_dir.code() == absl::StatusCode::kNotFound);
  CHECK(Has(no_dir, missing + ".tmp."));
  CHECK(dir.Entries().empty());

  // The path is a directory: refused before anything is written.
  const std::string subdir = dir.File("a_dir");
  std::filesystem::create_directory(subdir);
  const absl::Status is_dir = WriteFileAtomically(subdir, "x");
  CHECK(is_dir.code() == absl::StatusCode::kFailedPrecondition);
  CHECK(Has(is_dir, "'" + subdir + "' is a directory"));
  CHECK(dir.Entries() == std::vector<std::string>{"a_dir"});

  // The rename fails (a non-empty directory took the path after Open): the temp is removed.
  const std::string late = dir.File("late");
  auto writer = AtomicFileWriter::Open(late);
  REQUIRE(writer.ok());
  REQUIRE(writer->Append("contents").ok());
  std::filesystem::create_directory(late);
  WriteBytes(late + "/inside", "keep me");
  const absl::Status renamed = writer->Commit();
  CHECK_FALSE(renamed.ok());
  CHECK(Has(renamed, "rename"));
  CHECK(Has(renamed, late));
  CHECK(writer->temp_path().empty());
  CHECK(dir.Entries() == std::vector<std::string>{"a_dir", "late"});
  CHECK(ReadBytes(late + "/inside") == "keep me");
}

TEST_CASE("ReadFile reads whole files and refuses missing files and non-files", "[io]") {
  TempDir dir;
  const std::string path = dir.File("data.bin");
  const std::string bytes("\0\1\2 binary \xff", 13);
  WriteBytes(path, bytes);
  auto read = ReadFile(path);
  REQUIRE(read.ok());
  CHECK(*read == bytes);

  WriteBytes(path, "");
  read = ReadFile(path);
  REQUIRE(read.ok());
  CHECK(read->empty());

  const std::string missing = dir.File("missing.pb");
  read = ReadFile(missing);
  CHECK(read.status().code() == absl::StatusCode::kNotFound);
  CHECK(Has(read.status(), missing));

  read = ReadFile(dir.path());
  CHECK(read.status().code() == absl::StatusCode::kFailedPrecondition);
  CHECK(Has(read.status(), "'" + dir.path() + "' is a directory, not a file"));

  const std::string fifo = dir.File("fifo");
  REQUIRE(::mkfifo(fifo.c_str(), 0600) == 0);
  read = ReadFile(fifo);  // refused at once, not blocked waiting for a writer
  CHECK(read.status().code() == absl::StatusCode::kFailedPrecondition);
  CHECK(Has(read.status(), "'" + fifo + "' is not a regular file"));
}

}  // namespace
}  // namespace ubsrl::io
