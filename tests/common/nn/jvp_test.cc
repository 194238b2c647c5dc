// ParameterJvp (jvp.h): J v of an Mlp along a parameter direction, against central
// differences of the double-precision reference network along the same direction, for each
// activation; its linearity; and that it runs on the calling thread alone.
#include "common/nn/jvp.h"

#include <catch2/catch.hpp>
#include <filesystem>
#include <iterator>

#include "common/nn/init.h"
#include "common/rng.h"
#include "tests/common/nn/gradient_check.h"

namespace ubsrl::nn {
namespace {

void CheckJvp(Activation hidden, Activation output) {
  Mlp net({4, 7, 5, 3}, hidden, output, 6);
  Rng rng(11);
  InitUniformFanIn(&rng, &net);
  Matrix x(4, 6);
  for (Index k = 0; k < x.size(); ++k) x.data()[k] = static_cast<float>(rng.Uniform(-1, 1));
  Vector v(net.parameter_count());
  for (Index k = 0; k < v.size(); ++k) v(k) = static_cast<float>(rng.Uniform(-1, 1));

  ParameterJvp jvp;
  const Matrix got = jvp.Compute(net, x, v);
  REQUIRE(got.rows() == 3);
  REQUIRE(got.cols() == 6);

  const testing::ReferenceMlp ref(net);
  const Eigen::VectorXd p = net.parameters().cast<double>(), dv = v.cast<double>();
  const Eigen::MatrixXd xd = x.cast<double>();
  const double h = testing::kStep;
  const Eigen::MatrixXd numerical =
      (ref.Forward(p + h * dv, xd) - ref.Forward(p - h * dv, xd)) / (2 * h);
  for (Index k = 0; k < got.size(); ++k) {
    INFO("entry " << k);
    CHECK(std::abs(got.data()[k] - numerical.data()[k]) <=
          1e-5 + 1e-4 * std::abs(numerical.data()[k]));
  }
  // The forward pass it ran is the network's own: output() is net(x).
  CHECK((net.output() - ref.Forward(p, xd).cast<float>()).cwiseAbs().maxCoeff() < 1e-5);
}

TEST_CASE("ParameterJvp matches central differences of the reference network") {
  SECTION("tanh hidden, identity output") { CheckJvp(Activation::kTanh, Activation::kIdentity); }
  SECTION("relu hidden, tanh output") { CheckJvp(Activation::kRelu, Activation::kTanh); }
}

TEST_CASE("ParameterJvp is linear in the direction") {
  Mlp net({3, 8, 2}, Activation::kTanh, Activation::kIdentity, 4);
  Rng rng(5);
  InitUniformFanIn(&rng, &net);
  Matrix x = Matrix::Random(3, 4);
  Vector v = Vector::Random(net.parameter_count()), w = Vector::Random(net.parameter_count());
  ParameterJvp jvp;
  const Matrix jv = jvp.Compute(net, x, v);
  const Matrix jw = jvp.Compute(net, x, w);
  const Matrix jsum = jvp.Compute(net, x, 2.0f * v - 3.0f * w);
  CHECK((jsum - (2.0f * jv - 3.0f * jw)).cwiseAbs().maxCoeff() < 1e-4);
}

// Threads of this process (Linux: one entry per thread in /proc/self/task).
long ThreadCount() {
  const std::filesystem::directory_iterator tasks("/proc/self/task");
  return std::distance(begin(tasks), end(tasks));
}

// CPO's Fisher-vector products go through Compute(); a run trains on its thread alone so that
// `ubsrl compare --jobs N` can put N runs on N cores. Compiled with -fopenmp, Eigen would run
// these products (sizes well above its threshold) on an OpenMP team of one thread per core,
// whose threads stay alive after the product: this process would gain threads.
TEST_CASE("ParameterJvp runs on the calling thread, with no OpenMP team") {
  Mlp net({64, 512, 512, 8}, Activation::kTanh, Activation::kIdentity, 1024);
  Rng rng(3);
  InitUniformFanIn(&rng, &net);
  const Matrix x = Matrix::Random(64, 1024);
  const Vector v = Vector::Random(net.parameter_count());
  const long before = ThreadCount();
  ParameterJvp jvp;
  const Matrix out = jvp.Compute(net, x, v);
  CHECK(out.allFinite());
  CHECK(ThreadCount() == before);
}

}  // namespace
}  // namespace ubsrl::nn
