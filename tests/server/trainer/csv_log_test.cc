#include "server/trainer/csv_log.h"

#include <unistd.h>

#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>

namespace ubsrl::trainer {
namespace {

std::string Slurp(const std::string& path) {
  std::ifstream f(path);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

struct TempFile {
  TempFile()
      : path((std::filesystem::temp_directory_path() /
              ("ubsrl_csv_log_" + std::to_string(::getpid()) + ".csv"))
                 .string()) {
    std::filesystem::remove(path);
  }
  ~TempFile() { std::filesystem::remove(path); }
  std::string path;
};

TEST_CASE("A new log writes its header and whole rows", "[trainer][csv]") {
  TempFile f;
  {
    auto log = CsvLog::Open(f.path, {"step", "x", "what"}, /*resume=*/false, 0);
    REQUIRE(log.ok());
    REQUIRE((*log)->Int(10).Num(0.5).Str("risk").End().ok());
    REQUIRE((*log)->Int(20).Num(std::numeric_limits<double>::quiet_NaN()).Str("ok").End().ok());
    // Rows are flushed as they end.
    CHECK(Slurp(f.path) == "step,x,what\n10,0.5,risk\n20,nan,ok\n");
  }
  // A new run over an old file starts it again.
  auto again = CsvLog::Open(f.path, {"step", "y"}, false, 0);
  REQUIRE(again.ok());
  CHECK(Slurp(f.path) == "step,y\n");
}

TEST_CASE("A resumed log drops the rows after the checkpoint", "[trainer][csv]") {
  TempFile f;
  std::ofstream(f.path) << "step,v\n100,1\n200,2\n300,3\n";
  {
    auto log = CsvLog::Open(f.path, {"step", "v"}, /*resume=*/true, 200);
    REQUIRE(log.ok());
    CHECK((*log)->resumed_last_step() == 200);
    REQUIRE((*log)->Int(250).Int(9).End().ok());
  }
  CHECK(Slurp(f.path) == "step,v\n100,1\n200,2\n250,9\n");

  auto other = CsvLog::Open(f.path, {"step", "w"}, true, 1000);
  REQUIRE(absl::IsFailedPrecondition(other.status()));
  CHECK(std::string(other.status().message()).find("step,w") != std::string::npos);
}

TEST_CASE("A resumed log without a file starts one", "[trainer][csv]") {
  TempFile f;
  auto log = CsvLog::Open(f.path, {"step"}, true, 50);
  REQUIRE(log.ok());
  CHECK((*log)->resumed_last_step() == -1);
  CHECK(Slurp(f.path) == "step\n");
}

}  // namespace
}  // namespace ubsrl::trainer
