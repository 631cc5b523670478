#include "ftquad/rl/algorithm/networks.h"

#include <algorithm>
#include <numeric>
#include <sstream>

#include "ftquad/common/error.h"

namespace ftquad::rl {

namespace {

std::vector<int64_t> sizes(const Config& cfg, const std::string& key) {
  std::vector<int64_t> out;
  for (double v : cfg.nums(key)) {
    if (v < 1 || v != static_cast<int64_t>(v)) throw InputError("'" + key + "' must hold positive whole numbers");
    out.push_back(static_cast<int64_t>(v));
  }
  return out;
}

std::string join(const std::vector<int64_t>& v) {
  std::string s;
  for (size_t k = 0; k < v.size(); ++k) s += (k ? "," : "") + std::to_string(v[k]);
  return s;
}

// A 1-D convolution over time on [B, T, C] inputs, done as one matrix product over the
// stacked windows: LibTorch's CPU conv1d works sample by sample in its backward pass, and
// unfold's (as_strided) backward is slow too; strided slices stack and back-propagate cheaply.
class TemporalConvImpl : public torch::nn::Module {
 public:
  TemporalConvImpl(int64_t in, int64_t out, int64_t kernel, int64_t stride) : kernel_(kernel), stride_(stride) {
    linear_ = register_module("linear", torch::nn::Linear(in * kernel, out));
  }
  int64_t kernel() const { return kernel_; }
  int64_t stride() const { return stride_; }
  // [..., T, in] -> [..., (T - kernel) / stride + 1, out]
  torch::Tensor forward(const torch::Tensor& x) { return taps(x, 1, stride_); }
  // The same convolution at every step of [..., L, in] whose steps lie `dilation` apart:
  // output p reads inputs p, p + dilation, ..., p + (kernel - 1) dilation.
  torch::Tensor forward_dilated(const torch::Tensor& x, int64_t dilation) { return taps(x, dilation, 1); }
  // At every step of [B, T, in], taps `dilation` apart, zeros before the oldest step: [B, T, out].
  torch::Tensor forward_causal(const torch::Tensor& x, int64_t dilation) {
    return taps(torch::constant_pad_nd(x, {0, 0, (kernel_ - 1) * dilation, 0}), dilation, 1);
  }
  // At the newest step alone of [B, (kernel - 1) dilation + 1, in]: [B, out].
  torch::Tensor forward_newest(const torch::Tensor& window, int64_t dilation) {
    return taps(window, dilation, 1).select(1, 0);
  }

 private:
  // Output step t's tap k reads input step t * stride + k * dilation of the time dimension,
  // the one before the channels.
  torch::Tensor taps(const torch::Tensor& x, int64_t dilation, int64_t stride) {
    const int64_t dim = x.dim() - 2;
    const int64_t length = (x.size(dim) - dilation * (kernel_ - 1) - 1) / stride + 1;
    std::vector<torch::Tensor> t;
    for (int64_t k = 0; k < kernel_; ++k)
      t.push_back(x.slice(dim, k * dilation, k * dilation + (length - 1) * stride + 1, stride));
    return linear_->forward(torch::stack(t, -1).flatten(dim + 1));  // [..., T', in, kernel] -> [..., T', in * kernel]
  }

  int64_t kernel_, stride_;
  torch::nn::Linear linear_{nullptr};
};
TORCH_MODULE(TemporalConv);

// RMA's adaptor: per-step MLP embedding, strided 1-D convolutions over time, linear.
class CnnAdaptor : public Adaptor {
 public:
  explicit CnnAdaptor(const NetSpec& s) : Adaptor(s.obs_dim, s.embed, s.history) {
    int64_t length = s.history, in = s.embed;
    for (size_t k = 0; k < s.kernels.size(); ++k) {
      length = (length - s.kernels[k]) / s.strides[k] + 1;
      if (length < 1)
        throw InputError("adaptor convolutions shrink a history of " + std::to_string(s.history) + " steps to nothing");
      convs_.push_back(
          register_module("conv" + std::to_string(k), TemporalConv(in, s.channels, s.kernels[k], s.strides[k])));
      in = s.channels;
    }
    out_ = register_module("out", torch::nn::Linear(in * length, s.latent));
    length_ = length;
  }
  torch::Tensor from_embedded(const torch::Tensor& embedded) override {  // [B, H, E]
    auto x = embedded;
    for (auto& conv : convs_) x = torch::elu(conv->forward(x));
    return out_->forward(x.flatten(1));
  }
  // Each convolution runs once over the rows instead of once per window: with strides
  // s_1, s_2, ..., a window's outputs of layer l are every (s_1 ... s_l)-th output of the
  // same convolution over the whole sequence, dilated by s_1 ... s_(l-1), from its first row.
  torch::Tensor forward_windows(const torch::Tensor& rows, const torch::Tensor& starts) override {
    auto x = embed(rows);  // [L, E]
    int64_t dilation = 1;
    for (auto& conv : convs_) {
      x = torch::elu(conv->forward_dilated(x, dilation));
      dilation *= conv->stride();
    }
    const auto index = (starts.unsqueeze(1) + dilation * torch::arange(length_, torch::kLong)).flatten();
    return out_->forward(x.index_select(0, index).view({starts.size(0), -1}));
  }

 private:
  torch::nn::Linear out_{nullptr};
  std::vector<TemporalConv> convs_;
  int64_t length_;  // steps left after the last convolution
};

// Temporal convolutional network (Bai et al. 2018): residual blocks of two dilated causal
// convolutions; z_hat is read from the newest step, whose receptive field spans the history.
// Only the steps that reach the newest one are computed: with each dilation dividing the
// next, block b reads every d_b-th step ending at the newest, on which grid its dilated
// convolutions are plain ones, and its second convolution strides to the next block's grid.
// Exact, and ~3x fewer steps than the full sequences for dilations 1, 2, 4, 8.
class TcnAdaptor : public Adaptor {
 public:
  explicit TcnAdaptor(const NetSpec& s)
      : Adaptor(s.obs_dim, s.channels, s.history),
        first_dilation_(s.dilations[0]),
        dilations_(s.dilations),
        receptive_field_(s.tcn_receptive_field()) {
    const auto& d = s.dilations;
    for (size_t b = 0; b < d.size(); ++b) {
      const int64_t grid = (s.history - 1) / d[b] + 1;  // steps on block b's grid
      const int64_t stride = b + 1 < d.size() ? d[b + 1] / d[b] : grid;
      for (int k = 0; k < 2; ++k)
        convs_.push_back(register_module("conv" + std::to_string(b) + "_" + std::to_string(k),
                                         TemporalConv(s.channels, s.channels, s.tcn_kernel, k == 0 ? 1 : stride)));
      strides_.push_back(stride);
    }
    out_ = register_module("out", torch::nn::Linear(s.channels, s.latent));
  }
  torch::Tensor from_embedded(const torch::Tensor& embedded) override {
    auto x = newest_every(embedded, first_dilation_);  // [B, grid, C]
    for (size_t b = 0; b < strides_.size(); ++b) {
      auto& first = convs_[2 * b];
      auto& second = convs_[2 * b + 1];
      auto y = torch::elu(first->forward(causal_pad(x, first->kernel())));
      y = second->forward(causal_pad(y, second->kernel()).slice(1, (x.size(1) - 1) % strides_[b]));
      x = torch::elu(newest_every(x, strides_[b]) + y);
    }
    return out_->forward(x.select(1, -1));
  }
  // Per env, each block keeps its input's and its first convolution's newest
  // (kernel - 1) d_b + 1 steps, which is all its newest output reads; a step then computes
  // one step per layer. Exact while the receptive field fits in the window (what the newest
  // output reads was computed, when it was newest, from all it depends on); otherwise, and
  // for fresh envs, the dense window.
  bool reads_newest_step_only() const override { return receptive_field_ <= history_; }
  torch::Tensor forward_step(const torch::Tensor& history, const uint8_t* fresh) override {
    if (!reads_newest_step_only()) return forward(history);
    const int64_t n = history.size(0);
    if (!fresh || inputs_.empty() || inputs_[0].size(0) != n)
      return dense(history, torch::arange(n, torch::kLong), true);
    auto x = embed(history.select(1, -1));  // [N, C], the newest step
    for (size_t b = 0; b < dilations_.size(); ++b) {
      const int64_t d = dilations_[b];
      inputs_[b] = torch::cat({inputs_[b].slice(1, 1), x.unsqueeze(1)}, 1);
      const auto y = torch::elu(convs_[2 * b]->forward_newest(inputs_[b], d));
      firsts_[b] = torch::cat({firsts_[b].slice(1, 1), y.unsqueeze(1)}, 1);
      x = torch::elu(x + convs_[2 * b + 1]->forward_newest(firsts_[b], d));
    }
    auto z = out_->forward(x);
    const auto rows = flagged_rows(fresh, n);
    if (rows.numel() > 0) z.index_copy_(0, rows, dense(history.index_select(0, rows), rows, false));
    return z;
  }
  // With the receptive field inside the window, no newest step reads the causal padding, so
  // windows that overlap share their rows' work: each run of overlapping windows (an env's
  // steps between resets) becomes a slot of its rows, and each block's dilated convolutions
  // run once over the slots (valid, no padding; output p belongs to the row of its last tap),
  // from the first step that a newest one reads. Otherwise z_hat depends on where its window
  // starts: window by window.
  torch::Tensor forward_windows(const torch::Tensor& rows, const torch::Tensor& starts) override {
    if (receptive_field_ > history_) return Adaptor::forward_windows(rows, starts);
    const Slots slots = slot_windows(starts, rows.size(0));
    auto x = embed(rows.index_select(0, slots.rows.flatten()).view({slots.rows.size(0), slots.rows.size(1), -1}));
    for (size_t b = 0; b < dilations_.size(); ++b) {  // x [S, steps, C]: each block's steps end at the slot's end
      const auto y = convs_[2 * b + 1]->forward_dilated(torch::elu(convs_[2 * b]->forward_dilated(x, dilations_[b])),
                                                        dilations_[b]);
      x = torch::elu(x.slice(1, x.size(1) - y.size(1)) + y);
    }
    return out_->forward(x.flatten(0, 1).index_select(0, slots.newest));
  }

 private:
  // Runs of overlapping windows, each padded to the longest run of G windows: rows [S,
  // G - 1 + receptive field] (row indices, from the first that the run's first newest step
  // reads; past the rows' end, the last row), newest [B] (window b's newest step in the
  // slots' last G steps, slot-major).
  struct Slots {
    torch::Tensor rows, newest;
  };
  Slots slot_windows(const torch::Tensor& starts, int64_t num_rows) const {
    const auto s = starts.contiguous();
    const int64_t* start = s.data_ptr<int64_t>();
    const int64_t B = s.numel();
    std::vector<int64_t> order(B);
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(), [&](int64_t a, int64_t b) { return start[a] < start[b]; });
    std::vector<int64_t> first, slot(B);  // each slot's first window start; each window's slot
    for (int64_t k = 0; k < B; ++k) {
      const int64_t b = order[k];
      if (k == 0 || start[b] - start[order[k - 1]] >= history_) first.push_back(start[b]);
      slot[b] = static_cast<int64_t>(first.size()) - 1;
    }
    int64_t G = 1;
    for (int64_t b = 0; b < B; ++b) G = std::max(G, start[b] - first[slot[b]] + 1);
    const int64_t S = static_cast<int64_t>(first.size()), width = G - 1 + receptive_field_;
    const int64_t skip = history_ - receptive_field_;  // the window's oldest steps, which no newest step reads
    Slots out{torch::empty({S, width}, torch::kLong), torch::empty({B}, torch::kLong)};
    int64_t* r = out.rows.data_ptr<int64_t>();
    for (int64_t k = 0; k < S; ++k)
      for (int64_t p = 0; p < width; ++p) r[k * width + p] = std::min(first[k] + skip + p, num_rows - 1);
    int64_t* n = out.newest.data_ptr<int64_t>();
    for (int64_t b = 0; b < B; ++b) n[b] = slot[b] * G + start[b] - first[slot[b]];
    return out;
  }
  static torch::Tensor causal_pad(const torch::Tensor& x, int64_t kernel) {  // zeros before the oldest step
    return torch::constant_pad_nd(x, {0, 0, kernel - 1, 0});
  }
  static torch::Tensor newest_every(const torch::Tensor& x, int64_t step) {  // every step-th, ending at the newest
    return x.slice(1, (x.size(1) - 1) % step, x.size(1), step);
  }
  // The whole window of `history` [M, H, obs] step by step, for envs `rows` of forward_step's
  // kept steps (all of them anew when `all`): z_hat [M, latent].
  torch::Tensor dense(const torch::Tensor& history, const torch::Tensor& rows, bool all) {
    auto x = embed(history);  // [M, H, C]
    if (all) inputs_.assign(dilations_.size(), {}), firsts_.assign(dilations_.size(), {});
    for (size_t b = 0; b < dilations_.size(); ++b) {
      const int64_t d = dilations_[b], kept = (convs_[2 * b]->kernel() - 1) * d + 1;
      const auto y = torch::elu(convs_[2 * b]->forward_causal(x, d));
      keep(inputs_[b], x.slice(1, history_ - kept), rows, all);
      keep(firsts_[b], y.slice(1, history_ - kept), rows, all);
      x = torch::elu(x + convs_[2 * b + 1]->forward_causal(y, d));
    }
    return out_->forward(x.select(1, -1));
  }
  static void keep(torch::Tensor& kept, const torch::Tensor& steps, const torch::Tensor& rows, bool all) {
    if (all) kept = steps.contiguous();
    else kept.index_copy_(0, rows, steps);
  }

  int64_t first_dilation_;
  std::vector<int64_t> dilations_;
  int64_t receptive_field_;
  std::vector<int64_t> strides_;  // block b's second convolution, in its grid's steps
  torch::nn::Linear out_{nullptr};
  std::vector<TemporalConv> convs_;
  // forward_step's newest steps per env and block: the block's input, its first convolution's
  // output, each [N, (kernel - 1) d_b + 1, C].
  std::vector<torch::Tensor> inputs_, firsts_;
};

}  // namespace

NetSpec NetSpec::from_config(const Config& cfg, const EnvSpec& env) {
  NetSpec s;
  s.obs_dim = ::ftquad::obs_dim(env.task.commands, env.obs);
  s.privileged_dim = ::ftquad::privileged_dim(env.terrain.num_points(), env.task.commands);
  s.history = env.task.history;
  std::string adaptor;
  cfg.read("networks", {{"latent", s.latent},
                        {"init_std", s.init_std},
                        {"normalize", s.normalize},
                        {"adaptor.kind", adaptor},
                        {"adaptor.embed", s.embed},
                        {"adaptor.channels", s.channels},
                        {"adaptor.tcn.kernel", s.tcn_kernel}});
  if (s.latent < 1) throw InputError("'networks.latent' must be at least 1");
  s.encoder = sizes(cfg, "networks.encoder");
  s.policy = sizes(cfg, "networks.policy");
  s.critic = sizes(cfg, "networks.critic");
  if (s.init_std <= 0) throw InputError("'networks.init_std' must be positive");
  s.adaptor = parse_adaptor(adaptor);
  s.kernels = sizes(cfg, "networks.adaptor.cnn.kernels");
  s.strides = sizes(cfg, "networks.adaptor.cnn.strides");
  if (s.kernels.size() != s.strides.size())
    throw InputError("'networks.adaptor.cnn.kernels' and '.strides' must have the same length");
  s.dilations = sizes(cfg, "networks.adaptor.tcn.dilations");
  if (s.embed < 1 || s.channels < 1 || s.tcn_kernel < 1)
    throw InputError("adaptor embed, channels and kernel must be at least 1");
  if (s.adaptor == AdaptorKind::kTcn) {
    if (s.dilations.empty()) throw InputError("'networks.adaptor.tcn.dilations' needs at least one block");
    for (size_t b = 1; b < s.dilations.size(); ++b)
      if (s.dilations[b] % s.dilations[b - 1] != 0)
        throw InputError("'networks.adaptor.tcn.dilations' must each divide the next (e.g. [1, 2, 4, 8])");
  }
  return s;
}

int64_t NetSpec::tcn_receptive_field() const {
  int64_t field = 1;
  for (int64_t d : dilations) field += 2 * (tcn_kernel - 1) * d;
  return field;
}

std::string NetSpec::describe() const {
  std::ostringstream o;
  o << "obs=" << obs_dim << " privileged=" << privileged_dim << " actions=" << action_dim << " history=" << history
    << " latent=" << latent << " encoder=" << join(encoder) << " policy=" << join(policy) << " critic=" << join(critic)
    << " adaptor=" << adaptor_name(adaptor);
  if (adaptor == AdaptorKind::kCnn)
    o << " embed=" << embed << " channels=" << channels << " kernels=" << join(kernels) << " strides=" << join(strides);
  else o << " channels=" << channels << " kernel=" << tcn_kernel << " dilations=" << join(dilations);
  return o.str();
}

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

Adaptor::Adaptor(int64_t obs_dim, int64_t width, int64_t history) : history_(history) {
  embed_ = register_module("embed", torch::nn::Linear(obs_dim, width));
}

// The windows are gathered from the rows before the embedding: gathering embedded rows
// instead would share the embedding's work, but the gather's backward (index_add) made the
// TCN's update slower on CPU (bench learn: 9.2k against 19.8k samples/s window by window).
torch::Tensor Adaptor::forward_windows(const torch::Tensor& rows, const torch::Tensor& starts) {
  const auto index = (starts.unsqueeze(1) + torch::arange(history_, torch::kLong)).flatten();
  return forward(rows.index_select(0, index).view({starts.size(0), history_, rows.size(1)}));
}

torch::Tensor flagged_rows(const uint8_t* flags, int64_t n) {
  std::vector<int64_t> rows;
  for (int64_t i = 0; i < n; ++i)
    if (flags[i]) rows.push_back(i);
  return torch::tensor(rows, torch::kLong);
}

std::shared_ptr<Adaptor> make_adaptor(const NetSpec& spec) {
  if (spec.adaptor == AdaptorKind::kTcn) return std::make_shared<TcnAdaptor>(spec);
  return std::make_shared<CnnAdaptor>(spec);
}

torch::nn::Sequential mlp(int64_t in, const std::vector<int64_t>& hidden, int64_t out) {
  torch::nn::Sequential net;
  for (int64_t h : hidden) {
    net->push_back(torch::nn::Linear(in, h));
    net->push_back(torch::nn::ELU());
    in = h;
  }
  net->push_back(torch::nn::Linear(in, out));
  return net;
}

AgentImpl::AgentImpl(const NetSpec& spec) : spec_(spec) {
  obs_norm = register_module("obs_norm", Normalizer(spec.obs_dim, spec.normalize));
  priv_norm = register_module("priv_norm", Normalizer(spec.privileged_dim, spec.normalize));
  mu = register_module("mu", mlp(spec.privileged_dim, spec.encoder, spec.latent));
  phi = register_module("phi", make_adaptor(spec));
  pi = register_module("pi", mlp(spec.obs_dim + spec.latent, spec.policy, spec.action_dim));
  critic = register_module("critic", mlp(spec.obs_dim + spec.privileged_dim, spec.critic, 1));
  log_std = register_parameter("log_std", torch::full({spec.action_dim}, std::log(spec.init_std)));
}

torch::Tensor AgentImpl::blend(const torch::Tensor& z, const torch::Tensor& z_hat, double alpha) {
  if (alpha == 0) return z;
  if (alpha == 1) return z_hat;
  return alpha * z_hat + (1 - alpha) * z;
}

torch::Tensor AgentImpl::act(const torch::Tensor& obs, const torch::Tensor& history, const torch::Tensor& priv,
                             bool student) {
  const auto latent = student ? z_hat(obs_norm->forward(history)) : z(priv_norm->forward(priv));
  return action_mean(obs_norm->forward(obs), latent);
}

const std::vector<std::string>& AgentImpl::all_parts() {
  static const std::vector<std::string> parts = {"obs_norm", "priv_norm", "mu", "phi", "pi", "critic", "log_std"};
  return parts;
}

torch::nn::Module& AgentImpl::part(const std::string& name) {
  if (name == "obs_norm") return *obs_norm;
  if (name == "priv_norm") return *priv_norm;
  if (name == "mu") return *mu;
  if (name == "phi") return *phi;
  if (name == "pi") return *pi;
  if (name == "critic") return *critic;
  throw InputError("no network part named '" + name + "'");
}

void AgentImpl::save_parts(torch::serialize::OutputArchive& archive, const std::vector<std::string>& parts) {
  for (const auto& name : parts) {
    if (name == "log_std") {
      archive.write("log_std", log_std);
      continue;
    }
    torch::serialize::OutputArchive sub;
    part(name).save(sub);
    archive.write(name, sub);
  }
}

namespace {

// A damaged file can hold NaN weights that load without complaint and act as NaN actions.
void require_finite(const std::string& name, const std::vector<torch::Tensor>& tensors) {
  for (const auto& t : tensors)
    if (!torch::isfinite(t).all().item<bool>()) throw InputError("network part '" + name + "' holds non-finite values");
}

}  // namespace

void AgentImpl::load_parts(torch::serialize::InputArchive& archive, const std::vector<std::string>& parts) {
  torch::NoGradGuard no_grad;
  for (const auto& name : parts) {
    try {
      if (name == "log_std") {
        torch::Tensor t;
        archive.read("log_std", t);
        if (!t.sizes().equals(log_std.sizes())) throw InputError("log_std has the wrong size");
        log_std.copy_(t);
        require_finite(name, {log_std});
        continue;
      }
      torch::serialize::InputArchive sub;
      archive.read(name, sub);
      torch::nn::Module& module = part(name);
      module.load(sub);
      require_finite(name, module.parameters());
      require_finite(name, module.buffers());
    } catch (const c10::Error& e) {
      throw InputError("network part '" + name +
                       "' is missing or does not match this architecture: " + e.what_without_backtrace());
    }
  }
}

}  // namespace ftquad::rl
