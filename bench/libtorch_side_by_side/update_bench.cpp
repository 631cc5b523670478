// LibTorch side by side: one PPO update of ftquad's teacher and of its CNN student, at the
// preset's sizes, timed with whichever LibTorch this file is compiled against (Debian's 1.13
// or the one inside a PyPI torch wheel). Standalone: no ftquad source is compiled in; the
// networks and the update are written again here from their description (README.md).
//
//   update_bench --threads 2 --updates 12 --warmup 2 [--which both|teacher|student]
//
// Prints one JSON object per line: a header with the LibTorch version and build, then one
// line per network kind with the samples/s of each timed update and their median.
#include <ATen/Context.h>
#include <ATen/Parallel.h>
#include <torch/torch.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

namespace {

// ---------------------------------------------------------------------------------------
// Sizes (configs/defaults.yaml, configs/train/failure_{teacher,jt_cnn}.yaml).
struct Sizes {
  int64_t obs = 42, priv = 163, actions = 12, latent = 8, history = 50;
  std::vector<int64_t> encoder{128, 64}, policy{128, 64}, critic{128, 64};
  int64_t embed = 16, channels = 16;
  std::vector<int64_t> kernels{8, 5, 5}, strides{4, 1, 1};
  int64_t envs = 128, steps = 24;
  int epochs = 5, minibatches = 4;
  double lr = 1e-3, clip = 0.2, value_coef = 1.0, entropy_coef = 0.0025, max_grad_norm = 1.0;
  double desired_kl = 0.01, lr_min = 1e-5, lr_max = 1e-2;
  double alpha = 1.0, beta = 0.1;  // the student's weights: bench learn's phase (alpha 1, beta after the ramp)
};

torch::nn::Sequential elu_mlp(int64_t in, const std::vector<int64_t>& hidden, int64_t out) {
  torch::nn::Sequential seq;
  for (int64_t width : hidden) {
    seq->push_back(torch::nn::Linear(in, width));
    seq->push_back(torch::nn::ELU());
    in = width;
  }
  seq->push_back(torch::nn::Linear(in, out));
  return seq;
}

// A 1-D convolution over the time axis as one linear map of the kernel's taps: the taps are
// strided slices of the input, stacked on a new last axis and flattened with the channels.
struct SliceConvImpl : torch::nn::Module {
  SliceConvImpl(int64_t in, int64_t out, int64_t kernel, int64_t stride) : kernel(kernel), stride(stride) {
    proj = register_module("proj", torch::nn::Linear(in * kernel, out));
  }
  // x along `dim` holds time; taps of output t are inputs t * step + k * gap, k < kernel.
  torch::Tensor apply(const torch::Tensor& x, int64_t dim, int64_t gap, int64_t step) {
    const int64_t n = (x.size(dim) - gap * (kernel - 1) - 1) / step + 1;
    std::vector<torch::Tensor> taps;
    taps.reserve(kernel);
    for (int64_t k = 0; k < kernel; ++k) taps.push_back(x.slice(dim, k * gap, k * gap + (n - 1) * step + 1, step));
    return proj->forward(torch::stack(taps, -1).flatten(dim + 1));
  }
  int64_t kernel, stride;
  torch::nn::Linear proj{nullptr};
};
TORCH_MODULE(SliceConv);

// RMA's adaptor phi: per-step embedding, strided convolutions over the 50 steps, linear.
struct CnnPhiImpl : torch::nn::Module {
  explicit CnnPhiImpl(const Sizes& s) : history(s.history) {
    embed = register_module("embed", torch::nn::Linear(s.obs, s.embed));
    int64_t in = s.embed;
    steps_left = s.history;
    for (size_t k = 0; k < s.kernels.size(); ++k) {
      convs.push_back(
          register_module("conv" + std::to_string(k), SliceConv(in, s.channels, s.kernels[k], s.strides[k])));
      steps_left = (steps_left - s.kernels[k]) / s.strides[k] + 1;
      in = s.channels;
    }
    head = register_module("head", torch::nn::Linear(in * steps_left, s.latent));
  }
  // Windows as a tensor [B, H, obs].
  torch::Tensor forward(const torch::Tensor& windows) {
    auto x = torch::elu(embed->forward(windows));
    for (auto& c : convs) x = torch::elu(c->apply(x, 1, 1, c->stride));
    return head->forward(x.flatten(1));
  }
  // Windows as rows [L, obs] (each env's observations once, in order) and the row each window
  // starts at, starts [B]: every layer runs once over the rows. A strided layer's outputs
  // inside a window are every stride-th output over the rows, so each later layer runs over
  // the rows dilated by the product of the strides before it; the head reads the windows'
  // last-layer outputs at their start rows, spaced by the product of all strides.
  torch::Tensor forward_rows(const torch::Tensor& rows, const torch::Tensor& starts) {
    auto x = torch::elu(embed->forward(rows));
    int64_t gap = 1;
    for (auto& c : convs) {
      x = torch::elu(c->apply(x, 0, gap, 1));
      gap *= c->stride;
    }
    const auto at = (starts.unsqueeze(1) + gap * torch::arange(steps_left, torch::kLong)).flatten();
    return head->forward(x.index_select(0, at).reshape({starts.size(0), -1}));
  }
  int64_t history, steps_left = 0;
  torch::nn::Linear embed{nullptr}, head{nullptr};
  std::vector<SliceConv> convs;
};
TORCH_MODULE(CnnPhi);

struct AgentImpl : torch::nn::Module {
  explicit AgentImpl(const Sizes& s) {
    mu = register_module("mu", elu_mlp(s.priv, s.encoder, s.latent));
    phi = register_module("phi", CnnPhi(s));
    pi = register_module("pi", elu_mlp(s.obs + s.latent, s.policy, s.actions));
    critic = register_module("critic", elu_mlp(s.obs + s.priv, s.critic, 1));
    log_std = register_parameter("log_std", torch::zeros({s.actions}));
  }
  torch::nn::Sequential mu{nullptr}, pi{nullptr}, critic{nullptr};
  CnnPhi phi{nullptr};
  torch::Tensor log_std;
};
TORCH_MODULE(Agent);

// ---------------------------------------------------------------------------------------
// A synthetic rollout of envs x steps samples, stored as the update reads it.
struct Rollout {
  torch::Tensor obs, priv, actions, mean, log_prob, values, returns, advantages;  // flat [T * N, ...]
  torch::Tensor rows;                                                             // [N, H + T - 1, obs]
  torch::Tensor std;                                                              // [A]
};

Rollout make_rollout(const Sizes& s) {
  const int64_t n = s.steps * s.envs;
  Rollout r;
  r.obs = torch::randn({n, s.obs});
  r.priv = torch::randn({n, s.priv});
  r.mean = 0.3 * torch::randn({n, s.actions});
  r.std = torch::ones({s.actions});
  r.actions = r.mean + r.std * torch::randn({n, s.actions});
  r.log_prob = (-0.5 * (r.actions - r.mean).square() - 0.5 * std::log(2 * M_PI)).sum(-1);
  r.values = torch::randn({n});
  r.returns = r.values + 0.5 * torch::randn({n});
  r.advantages = r.returns - r.values;
  // No env restarts inside the rollout: each env's rows are its H + T - 1 observations.
  r.rows = torch::randn({s.envs, s.history + s.steps - 1, s.obs});
  return r;
}

torch::Tensor log_density(const torch::Tensor& x, const torch::Tensor& mean, const torch::Tensor& log_std) {
  return (-0.5 * ((x - mean) / log_std.exp()).square() - log_std - 0.5 * std::log(2 * M_PI)).sum(-1);
}

void set_lr(torch::optim::Adam& opt, double lr) {
  for (auto& g : opt.param_groups()) static_cast<torch::optim::AdamOptions&>(g.options()).lr(lr);
}

// One PPO update (epochs x minibatches, minibatches of whole envs); returns samples processed.
// student: phi over each sample's 50-step window, pi on alpha z_hat + (1 - alpha) z, loss
// + beta ||z - z_hat||^2 with z a fixed target.
int64_t update(Agent& agent, torch::optim::Adam& opt, double& lr, const Rollout& r, const Sizes& s, bool student,
               double& checksum) {
  const auto adv = (r.advantages - r.advantages.mean()) / (r.advantages.std() + 1e-8);
  const int64_t per = s.envs / s.minibatches;
  const int64_t row_count = s.history + s.steps - 1;
  int64_t samples = 0;
  for (int e = 0; e < s.epochs; ++e) {
    const auto perm = torch::randperm(s.envs, torch::kLong);
    for (int m = 0; m < s.minibatches; ++m) {
      const auto envs = perm.narrow(0, m * per, per);  // [E]
      const auto idx = (torch::arange(s.steps, torch::kLong).unsqueeze(1) * s.envs + envs.unsqueeze(0)).flatten();
      const auto o = r.obs.index_select(0, idx), p = r.priv.index_select(0, idx);
      const auto z = agent->mu->forward(p);
      torch::Tensor latent = z, adapt;
      if (student) {
        // Sample t * E + j: env envs[j] at step t, whose window starts at its row t.
        const auto rows = r.rows.index_select(0, envs).reshape({-1, s.obs});
        const auto starts = (torch::arange(s.steps, torch::kLong).unsqueeze(1) +
                             row_count * torch::arange(per, torch::kLong).unsqueeze(0))
                                .flatten();
        const auto z_hat = agent->phi->forward_rows(rows, starts);
        adapt = (z.detach() - z_hat).square().sum(-1).mean();
        if (s.alpha == 1) latent = z_hat;
        else if (s.alpha > 0) latent = s.alpha * z_hat + (1 - s.alpha) * z;
      }
      const auto mean = agent->pi->forward(torch::cat({o, latent}, -1));
      const auto log_std = agent->log_std;
      const auto log_prob = log_density(r.actions.index_select(0, idx), mean, log_std);
      const auto entropy = (log_std + 0.5 * std::log(2 * M_PI * M_E)).sum();
      const auto value = agent->critic->forward(torch::cat({o, p}, -1)).squeeze(-1);
      double kl;
      {
        torch::NoGradGuard no_grad;
        const auto std_new = log_std.exp();
        kl = ((std_new / r.std).log() +
              (r.std.square() + (r.mean.index_select(0, idx) - mean).square()) / (2 * std_new.square()) - 0.5)
                 .sum(-1)
                 .mean()
                 .item<double>();
      }
      const auto a = adv.index_select(0, idx);
      const auto ratio = (log_prob - r.log_prob.index_select(0, idx)).exp();
      const auto surrogate = -torch::min(ratio * a, ratio.clamp(1 - s.clip, 1 + s.clip) * a).mean();
      const auto ret = r.returns.index_select(0, idx), v_old = r.values.index_select(0, idx);
      const auto v_clipped = v_old + (value - v_old).clamp(-s.clip, s.clip);
      const auto value_loss = torch::max((value - ret).square(), (v_clipped - ret).square()).mean();
      auto loss = surrogate + s.value_coef * value_loss - s.entropy_coef * entropy;
      if (student && s.beta > 0) loss = loss + s.beta * adapt;

      opt.zero_grad();
      loss.backward();
      const double sur = surrogate.item<double>(), vl = value_loss.item<double>();
      const double ad = student ? adapt.item<double>() : 0.0;
      if (kl > 2 * s.desired_kl) lr = std::max(s.lr_min, lr / 1.5);
      else if (kl < 0.5 * s.desired_kl && kl > 0) lr = std::min(s.lr_max, lr * 1.5);
      set_lr(opt, lr);
      torch::nn::utils::clip_grad_norm_(agent->parameters(), s.max_grad_norm);
      opt.step();
      checksum += sur + vl + ad + entropy.item<double>();
      samples += idx.size(0);
    }
  }
  return samples;
}

// The student's phi on rows must equal phi on the explicit windows: a check of forward_rows.
double rows_vs_windows(Agent& agent, const Rollout& r, const Sizes& s) {
  torch::NoGradGuard no_grad;
  const int64_t E = 3, row_count = s.history + s.steps - 1;
  const auto envs = torch::arange(E, torch::kLong);
  const auto rows = r.rows.index_select(0, envs).reshape({-1, s.obs});
  const auto starts =
      (torch::arange(s.steps, torch::kLong).unsqueeze(1) + row_count * torch::arange(E, torch::kLong).unsqueeze(0))
          .flatten();
  const auto a = agent->phi->forward_rows(rows, starts);
  const auto win = (starts.unsqueeze(1) + torch::arange(s.history, torch::kLong)).flatten();
  const auto b = agent->phi->forward(rows.index_select(0, win).reshape({-1, s.history, s.obs}));
  return (a - b).abs().max().item<double>();
}

// CPU seconds of all the process's threads (OpenMP's and OpenBLAS's included).
double process_cpu_s() {
  timespec t;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return t.tv_sec + 1e-9 * t.tv_nsec;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

std::string json_escape(const std::string& text) {
  std::string out;
  for (char c : text) {
    if (c == '"' || c == '\\') out += '\\', out += c;
    else if (c == '\n') out += "\\n";
    else if (static_cast<unsigned char>(c) >= 0x20) out += c;
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  int threads = 2, updates = 12, warmup = 2;
  std::string which = "both", label = "";
  Sizes s;
  for (int k = 1; k < argc; ++k) {
    const std::string a = argv[k];
    auto next = [&]() -> std::string {
      if (k + 1 >= argc) {
        std::cerr << a << " needs a value\n";
        std::exit(2);
      }
      return argv[++k];
    };
    if (a == "--threads") threads = std::stoi(next());
    else if (a == "--updates") updates = std::stoi(next());
    else if (a == "--warmup") warmup = std::stoi(next());
    else if (a == "--which") which = next();
    else if (a == "--label") label = next();
    else if (a == "--envs") s.envs = std::stoll(next());
    else if (a == "--alpha") s.alpha = std::stod(next());
    else if (a == "--beta") s.beta = std::stod(next());
    else {
      std::cerr << "unknown argument " << a << "\n";
      return 2;
    }
  }
  torch::set_num_threads(threads);
  torch::manual_seed(1);
  std::string config = at::show_config();
  std::cout << "{\"kind\":\"header\",\"label\":\"" << label << "\",\"torch_version\":\"" << TORCH_VERSION
            << "\",\"cxx11_abi\":" << _GLIBCXX_USE_CXX11_ABI << ",\"cplusplus\":" << __cplusplus
            << ",\"threads\":" << threads << ",\"get_num_threads\":" << torch::get_num_threads()
            << ",\"parallel_info\":\"" << json_escape(at::get_parallel_info()) << "\",\"config\":\""
            << json_escape(config) << "\"}" << std::endl;

  for (const std::string kind : {"teacher", "student"}) {
    if (which != "both" && which != kind) continue;
    const bool student = kind == "student";
    torch::manual_seed(1);
    Agent agent(s);
    torch::optim::Adam opt(agent->parameters(), torch::optim::AdamOptions(s.lr));
    double lr = s.lr, checksum = 0;
    const Rollout r = make_rollout(s);
    const double check = student ? rows_vs_windows(agent, r, s) : 0.0;
    std::vector<double> rates, cpu_rates;
    int64_t samples = 0;
    for (int u = 0; u < warmup + updates; ++u) {
      const auto t0 = std::chrono::steady_clock::now();
      const double c0 = process_cpu_s();
      samples = update(agent, opt, lr, r, s, student, checksum);
      const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const double dc = process_cpu_s() - c0;
      if (u >= warmup) rates.push_back(samples / dt), cpu_rates.push_back(samples / dc);
    }
    std::ostringstream o;
    o << "{\"kind\":\"" << kind << "\",\"label\":\"" << label << "\",\"torch_version\":\"" << TORCH_VERSION
      << "\",\"threads\":" << threads << ",\"samples_per_update\":" << samples
      << ",\"minibatch\":" << s.steps * (s.envs / s.minibatches) << ",\"median_samples_per_s\":" << median(rates)
      << ",\"median_samples_per_cpu_s\":" << median(cpu_rates) << ",\"rows_vs_windows_max_abs\":" << check
      << ",\"checksum\":" << checksum << ",\"samples_per_s\":[";
    for (size_t k = 0; k < rates.size(); ++k) o << (k ? "," : "") << rates[k];
    o << "]}";
    std::cout << o.str() << std::endl;
  }
  return 0;
}
