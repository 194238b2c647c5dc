#include "common/nn/serialization.h"

#include <catch2/catch.hpp>
#include <limits>
#include <string>

#include "common/nn/init.h"

namespace ubsrl::nn {
namespace {

Mlp MakeNet(uint64_t seed) {
  Mlp net({5, 4, 3}, Activation::kRelu, Activation::kTanh);
  Rng rng(seed);
  InitUniformFanIn(&rng, &net);
  return net;
}

bool Contains(const absl::Status& status, const std::string& text) {
  return std::string(status.message()).find(text) != std::string::npos;
}

TEST_CASE("Mlp parameters round-trip through NetworkParameters", "[nn][serialization]") {
  const Mlp net = MakeNet(1);
  proto::NetworkParameters msg;
  ParametersToProto(net, &msg);
  REQUIRE(msg.tensors_size() == 4);
  CHECK(msg.tensors(0).name() == "layers.0.weight");
  CHECK(msg.tensors(1).name() == "layers.0.bias");
  CHECK(msg.tensors(3).name() == "layers.1.bias");
  CHECK(msg.hidden_activation() == "relu");
  CHECK(msg.output_activation() == "tanh");
  // Weight [out, in], row-major: value r * in + c is W(r, c).
  const proto::Tensor& w0 = msg.tensors(0);
  REQUIRE(w0.shape_size() == 2);
  CHECK(w0.shape(0) == 4);
  CHECK(w0.shape(1) == 5);
  CHECK(w0.values(1 * 5 + 2) == net.weight(0)(1, 2));

  Mlp loaded({5, 4, 3}, Activation::kRelu, Activation::kTanh);
  REQUIRE(LoadParameters(msg, &loaded).ok());
  CHECK(loaded.parameters() == net.parameters());

  // Through the wire format and back, into a network built from the message alone.
  proto::NetworkParameters parsed;
  REQUIRE(parsed.ParseFromString(msg.SerializeAsString()));
  absl::StatusOr<Mlp> rebuilt = MlpFromProto(parsed, 8);
  REQUIRE(rebuilt.ok());
  CHECK(rebuilt->SameArchitecture(net));
  CHECK(rebuilt->capacity() == 8);
  CHECK(rebuilt->parameters() == net.parameters());
}

TEST_CASE("A shape mismatch names the tensor and both shapes and changes nothing",
          "[nn][serialization]") {
  proto::NetworkParameters msg;
  ParametersToProto(MakeNet(1), &msg);
  Mlp target = MakeNet(2);
  const Vector before = target.parameters();

  SECTION("shape mismatch") {
    Mlp wider({5, 6, 3}, Activation::kRelu, Activation::kTanh);
    const absl::Status status = LoadParameters(msg, &wider);
    CHECK(absl::IsInvalidArgument(status));
    INFO(status.message());
    CHECK(Contains(status, "tensor 'layers.0.weight': expected shape [6, 5], got [4, 5]"));
    CHECK(wider.parameters().isZero());  // as built: nothing was loaded
  }
  SECTION("bias shape mismatch after valid tensors leaves the target unchanged") {
    msg.mutable_tensors(3)->set_shape(0, 2);
    const absl::Status status = LoadParameters(msg, &target);
    INFO(status.message());
    CHECK(Contains(status, "tensor 'layers.1.bias': expected shape [3], got [2]"));
  }
  SECTION("wrong value count") {
    msg.mutable_tensors(1)->mutable_values()->RemoveLast();
    const absl::Status status = LoadParameters(msg, &target);
    INFO(status.message());
    CHECK(Contains(status, "tensor 'layers.0.bias' of shape [4]: expected 4 values, got 3"));
  }
  SECTION("wrong tensor count or name") {
    msg.mutable_tensors()->RemoveLast();
    CHECK(Contains(LoadParameters(msg, &target), "expected 4 tensors"));
    ParametersToProto(MakeNet(1), &msg);
    msg.mutable_tensors(2)->set_name("layers.1.w");
    CHECK(Contains(LoadParameters(msg, &target),
                   "expected tensor 'layers.1.weight', got tensor 'layers.1.w'"));
  }
  SECTION("non-finite value") {
    msg.mutable_tensors(2)->set_values(3, std::numeric_limits<float>::infinity());
    CHECK(Contains(LoadParameters(msg, &target), "tensor 'layers.1.weight': value 3"));
  }
  SECTION("activation mismatch") {
    msg.set_output_activation("identity");
    CHECK(Contains(LoadParameters(msg, &target),
                   "output_activation: expected 'tanh', got 'identity'"));
  }
  CHECK(target.parameters() == before);
}

TEST_CASE("MlpFromProto rejects malformed messages", "[nn][serialization]") {
  proto::NetworkParameters msg;
  ParametersToProto(MakeNet(1), &msg);
  SECTION("unknown activation") {
    msg.set_hidden_activation("gelu");
    CHECK(Contains(MlpFromProto(msg).status(), "hidden_activation: unknown activation 'gelu'"));
  }
  SECTION("odd tensor count") {
    msg.mutable_tensors()->RemoveLast();
    CHECK(Contains(MlpFromProto(msg).status(), "got 3 tensors"));
  }
  SECTION("a weight that does not chain to the previous layer") {
    proto::Tensor* w1 = msg.mutable_tensors(2);
    w1->set_shape(1, 2);  // [3, 2] with 6 values
    w1->mutable_values()->Truncate(6);
    CHECK(Contains(MlpFromProto(msg).status(),
                   "tensor 'layers.1.weight': expected shape [3, 4], got [3, 2]"));
  }
  SECTION("a shape that does not match its values") {
    msg.mutable_tensors(0)->set_shape(0, 1 << 20);
    CHECK(Contains(MlpFromProto(msg).status(), "tensor 'layers.0.weight': expected a weight"));
  }
}

TEST_CASE("Adam state round-trips and rejects a parameter-count mismatch", "[nn][serialization]") {
  Mlp net = MakeNet(3);
  Adam adam(ParameterSet{&net}, {.learning_rate = 1e-2f});
  net.gradients().setConstant(0.5f);
  adam.Step();
  adam.Step();
  proto::AdamState msg;
  AdamStateToProto(adam, &msg);
  CHECK(msg.step() == 2);
  CHECK(msg.first_moment().name() == "first_moment");
  CHECK(msg.second_moment().shape(0) == net.parameter_count());

  Mlp other = MakeNet(3);
  Adam restored(ParameterSet{&other}, {.learning_rate = 1e-2f});
  REQUIRE(LoadAdamState(msg, &restored).ok());
  CHECK(restored.step_count() == 2);
  CHECK(restored.first_moment() == adam.first_moment());
  CHECK(restored.second_moment() == adam.second_moment());

  Mlp small({2, 2}, Activation::kRelu, Activation::kIdentity);
  Adam wrong(ParameterSet{&small});
  const absl::Status status = LoadAdamState(msg, &wrong);
  CHECK(absl::IsInvalidArgument(status));
  CHECK(Contains(status, "tensor 'first_moment': expected shape [6], got [39]"));
  CHECK(wrong.step_count() == 0);

  msg.mutable_second_moment()->set_values(0, -1.0f);
  CHECK(Contains(LoadAdamState(msg, &restored), "tensor 'second_moment': value 0 is negative"));
  CHECK(restored.second_moment() == adam.second_moment());  // refused whole: unchanged
}

}  // namespace
}  // namespace ubsrl::nn
