// ImprovesBest (best_eval.h): which evaluation becomes a run's best.pb.
#include "server/trainer/best_eval.h"

#include <catch2/catch.hpp>
#include <cmath>
#include <limits>

namespace ubsrl::trainer {
namespace {

BestEval Eval(double ret, double cost) {
  return {.env_steps = 1, .mean_return = ret, .mean_cost = cost};
}

TEST_CASE("the first evaluation within the budget becomes the best", "[trainer][best]") {
  CHECK(ImprovesBest(Eval(-5.0, 25.0), 25.0, std::nullopt));  // at the budget counts
  CHECK(ImprovesBest(Eval(3.0, 0.0), 0.0, std::nullopt));
  CHECK_FALSE(ImprovesBest(Eval(40.0, 25.5), 25.0, std::nullopt));
}

TEST_CASE("a later evaluation replaces the best only when safe and strictly better",
          "[trainer][best]") {
  const std::optional<BestEval> best = Eval(30.0, 10.0);
  CHECK(ImprovesBest(Eval(30.5, 24.0), 25.0, best));
  CHECK_FALSE(ImprovesBest(Eval(30.0, 0.0), 25.0, best));   // a tie keeps the earlier one
  CHECK_FALSE(ImprovesBest(Eval(29.0, 0.0), 25.0, best));   // safer but worse
  CHECK_FALSE(ImprovesBest(Eval(90.0, 26.0), 25.0, best));  // better but over the budget
}

TEST_CASE("NaN returns or costs never qualify", "[trainer][best]") {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  CHECK_FALSE(ImprovesBest(Eval(nan, 0.0), 25.0, std::nullopt));
  CHECK_FALSE(ImprovesBest(Eval(10.0, nan), 25.0, std::nullopt));
  CHECK_FALSE(ImprovesBest(Eval(nan, 0.0), 25.0, Eval(1.0, 0.0)));
}

}  // namespace
}  // namespace ubsrl::trainer
