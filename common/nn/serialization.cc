#include "common/nn/serialization.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <initializer_list>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "common/status.h"

namespace ubsrl::nn {
namespace {

using RowMajorMatrix = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// Largest dimension MlpFromProto accepts, so a malformed shape cannot ask for a huge
// network before its value count is checked.
constexpr int64_t kMaxDimension = int64_t{1} << 24;

std::string WeightName(int l) { return absl::StrCat("layers.", l, ".weight"); }
std::string BiasName(int l) { return absl::StrCat("layers.", l, ".bias"); }

template <typename Range>
std::string ShapeString(const Range& shape) {
  return absl::StrCat("[", absl::StrJoin(shape, ", "), "]");
}

// OK when `t` is named `name`, has exactly `shape` and holds that many finite values.
absl::Status CheckTensor(const proto::Tensor& t, std::string_view name,
                         std::initializer_list<int64_t> shape) {
  if (t.name() != name) {
    return absl::InvalidArgumentError(
        absl::StrFormat("expected tensor '%s', got tensor '%s'", name, t.name()));
  }
  if (!std::equal(t.shape().begin(), t.shape().end(), shape.begin(), shape.end())) {
    return absl::InvalidArgumentError(absl::StrFormat("tensor '%s': expected shape %s, got %s",
                                                      name, ShapeString(shape),
                                                      ShapeString(t.shape())));
  }
  int64_t count = 1;
  for (int64_t d : shape) count *= d;
  if (t.values_size() != count) {
    return absl::InvalidArgumentError(
        absl::StrFormat("tensor '%s' of shape %s: expected %d values, got %d", name,
                        ShapeString(shape), count, t.values_size()));
  }
  for (int i = 0; i < t.values_size(); ++i) {
    if (!std::isfinite(t.values(i))) {
      return absl::InvalidArgumentError(
          absl::StrFormat("tensor '%s': value %d is not finite", name, i));
    }
  }
  return absl::OkStatus();
}

absl::Status CheckActivation(std::string_view field, const std::string& saved,
                             Activation expected) {
  if (saved.empty() || saved == ActivationName(expected)) return absl::OkStatus();
  return absl::InvalidArgumentError(
      absl::StrFormat("%s: expected '%s', got '%s'", field, ActivationName(expected), saved));
}

absl::StatusOr<Activation> RequireActivation(std::string_view field, const std::string& saved) {
  const std::optional<Activation> a = ParseActivation(saved);
  if (!a.has_value()) {
    return absl::InvalidArgumentError(
        absl::StrFormat("%s: unknown activation '%s' (identity, relu, tanh)", field, saved));
  }
  return *a;
}

void VectorToTensor(std::string_view name, const Vector& v, proto::Tensor* t) {
  t->set_name(std::string(name));
  t->add_shape(v.size());
  t->mutable_values()->Resize(static_cast<int>(v.size()), 0.0f);
  VectorMap(t->mutable_values()->mutable_data(), v.size()) = v;
}

}  // namespace

void ParametersToProto(const Mlp& net, proto::NetworkParameters* out) {
  out->Clear();
  for (int l = 0; l < net.num_layers(); ++l) {
    const ConstMatrixMap w = net.weight(l);
    proto::Tensor* tw = out->add_tensors();
    tw->set_name(WeightName(l));
    tw->add_shape(w.rows());
    tw->add_shape(w.cols());
    tw->mutable_values()->Resize(static_cast<int>(w.size()), 0.0f);
    Eigen::Map<RowMajorMatrix>(tw->mutable_values()->mutable_data(), w.rows(), w.cols()) = w;

    const ConstVectorMap b = net.bias(l);
    proto::Tensor* tb = out->add_tensors();
    tb->set_name(BiasName(l));
    tb->add_shape(b.size());
    tb->mutable_values()->Add(b.data(), b.data() + b.size());
  }
  out->set_hidden_activation(std::string(ActivationName(net.hidden_activation())));
  out->set_output_activation(std::string(ActivationName(net.output_activation())));
}

absl::Status LoadParameters(const proto::NetworkParameters& in, Mlp* net) {
  UBSRL_RETURN_IF_ERROR(
      CheckActivation("hidden_activation", in.hidden_activation(), net->hidden_activation()));
  UBSRL_RETURN_IF_ERROR(
      CheckActivation("output_activation", in.output_activation(), net->output_activation()));
  if (in.tensors_size() != 2 * net->num_layers()) {
    return absl::InvalidArgumentError(
        absl::StrFormat("expected %d tensors (weight and bias of %d layers), got %d",
                        2 * net->num_layers(), net->num_layers(), in.tensors_size()));
  }
  for (int l = 0; l < net->num_layers(); ++l) {
    const int64_t rows = net->layer(l).out();
    const int64_t cols = net->layer(l).in();
    UBSRL_RETURN_IF_ERROR(CheckTensor(in.tensors(2 * l), WeightName(l), {rows, cols}));
    UBSRL_RETURN_IF_ERROR(CheckTensor(in.tensors(2 * l + 1), BiasName(l), {rows}));
  }
  for (int l = 0; l < net->num_layers(); ++l) {
    MatrixMap w = net->weight(l);
    w = Eigen::Map<const RowMajorMatrix>(in.tensors(2 * l).values().data(), w.rows(), w.cols());
    net->bias(l) = ConstVectorMap(in.tensors(2 * l + 1).values().data(), w.rows());
  }
  return absl::OkStatus();
}

absl::StatusOr<Mlp> MlpFromProto(const proto::NetworkParameters& in, int max_batch) {
  UBSRL_ASSIGN_OR_RETURN(const Activation hidden,
                         RequireActivation("hidden_activation", in.hidden_activation()));
  UBSRL_ASSIGN_OR_RETURN(const Activation output,
                         RequireActivation("output_activation", in.output_activation()));
  if (in.tensors_size() < 2 || in.tensors_size() % 2 != 0) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "expected a weight and a bias tensor per layer, got %d tensors", in.tensors_size()));
  }
  std::vector<int> sizes;
  for (int l = 0; 2 * l < in.tensors_size(); ++l) {
    const proto::Tensor& w = in.tensors(2 * l);
    const bool valid = w.shape_size() == 2 && w.shape(0) >= 1 && w.shape(1) >= 1 &&
                       w.shape(0) <= kMaxDimension && w.shape(1) <= kMaxDimension;
    if (!valid || w.values_size() != w.shape(0) * w.shape(1)) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "tensor '%s': expected a weight of shape [out, in] with out * in values, got shape "
          "%s with %d values",
          w.name(), ShapeString(w.shape()), w.values_size()));
    }
    if (l == 0) sizes.push_back(static_cast<int>(w.shape(1)));
    sizes.push_back(static_cast<int>(w.shape(0)));
  }
  Mlp net(std::move(sizes), hidden, output, max_batch);
  UBSRL_RETURN_IF_ERROR(LoadParameters(in, &net));
  return net;
}

void AdamStateToProto(const Adam& adam, proto::AdamState* out) {
  out->Clear();
  out->set_step(adam.step_count());
  VectorToTensor("first_moment", adam.first_moment(), out->mutable_first_moment());
  VectorToTensor("second_moment", adam.second_moment(), out->mutable_second_moment());
}

absl::Status LoadAdamState(const proto::AdamState& in, Adam* adam) {
  if (in.step() < 0) {
    return absl::InvalidArgumentError(
        absl::StrFormat("adam step: expected >= 0, got %d", in.step()));
  }
  const int64_t n = adam->parameters().size();
  UBSRL_RETURN_IF_ERROR(CheckTensor(in.first_moment(), "first_moment", {n}));
  UBSRL_RETURN_IF_ERROR(CheckTensor(in.second_moment(), "second_moment", {n}));
  const ConstVectorMap v(in.second_moment().values().data(), n);
  for (Index i = 0; i < n; ++i) {
    if (v[i] < 0.0f) {
      return absl::InvalidArgumentError(
          absl::StrFormat("tensor 'second_moment': value %d is negative", i));
    }
  }
  adam->SetState(in.step(), ConstVectorMap(in.first_moment().values().data(), n), v);
  return absl::OkStatus();
}

}  // namespace ubsrl::nn
