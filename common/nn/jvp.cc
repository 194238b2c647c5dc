#include "common/nn/jvp.h"

#include "common/check.h"

namespace ubsrl::nn {

ConstMatrixMap ParameterJvp::Compute(Mlp& net, const ConstMatrixRef& x,
                                     const Eigen::Ref<const Vector>& v) {
  UBSRL_CHECK(v.size() == net.parameter_count(), "ParameterJvp: direction size");
  net.Forward(x);
  const Index batch = x.cols();
  const float* base = net.parameters().data();
  tangents_.resize(net.num_layers());
  for (int l = 0; l < net.num_layers(); ++l) {
    const Index out = net.layer(l).out(), in = net.layer(l).in();
    const Index offset = net.weight(l).data() - base;
    const ConstMatrixMap dw(v.data() + offset, out, in);
    const ConstVectorMap db(v.data() + offset + out * in, out);
    Matrix& t = tangents_[l];
    if (t.rows() != out || t.cols() < batch) t.resize(out, batch);
    MatrixMap dz(t.data(), out, batch);
    if (l == 0) {
      dz.noalias() = dw * x;
    } else {
      const Matrix& prev = tangents_[l - 1];
      dz.noalias() = dw * net.layer(l - 1).output();
      dz.noalias() += net.weight(l) * ConstMatrixMap(prev.data(), in, batch);
    }
    dz.colwise() += db;
    const Dense& layer = net.layer(l);
    BackpropActivation(layer.activation(), layer.output(), dz);
  }
  return ConstMatrixMap(tangents_.back().data(), net.output_size(), batch);
}

}  // namespace ubsrl::nn
