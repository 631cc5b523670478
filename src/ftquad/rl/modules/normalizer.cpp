#include "ftquad/rl/modules/normalizer.h"

namespace ftquad::rl {

NormalizerImpl::NormalizerImpl(int64_t dim, bool enabled) : enabled_(enabled) {
  mean = register_buffer("mean", torch::zeros({dim}));
  var = register_buffer("var", torch::ones({dim}));
  count = register_buffer("count", torch::zeros({}, torch::kFloat64));
}

torch::Tensor NormalizerImpl::forward(const torch::Tensor& x) const {
  if (!enabled_) return x;
  return (x - mean) / (var.sqrt() + 0.01);
}

void NormalizerImpl::update(const torch::Tensor& batch_mean, const torch::Tensor& batch_var, double batch_count) {
  if (!enabled_) return;
  torch::NoGradGuard no_grad;
  // Chan et al.'s parallel update of mean and variance with a whole batch (biased variance).
  const double n = count.item<double>(), b = batch_count, total = n + b;
  const auto delta = batch_mean - mean;
  mean.add_(delta * (b / total));
  var.copy_((var * n + batch_var * b + delta.square() * (n * b / total)) / total);
  count.fill_(total);
}

}  // namespace ftquad::rl
