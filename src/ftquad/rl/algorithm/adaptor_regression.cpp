#include "ftquad/rl/algorithm/adaptor_regression.h"

namespace ftquad::rl {

AdaptorRegression::AdaptorRegression(Agent agent, const RegressionSpec& spec, const DataParallel& dp)
    : agent_(agent),
      spec_(spec),
      optimizer_(agent->adaptor_parameters(), torch::optim::AdamOptions(spec.learning_rate)),
      dp_(&dp) {}

void AdaptorRegression::init_storage(int64_t envs) {
  const NetSpec& net = agent_->spec();
  history_ = std::make_unique<HistoryRows>(spec_.steps_per_env, envs, net.history, net.obs_dim);
  z_target_ = torch::zeros({spec_.steps_per_env, envs, net.latent});
  step_ = 0;
}

torch::Tensor AdaptorRegression::act(const StepInputs& in) {
  torch::NoGradGuard no_grad;
  const auto hn = agent_->obs_norm(in.history);
  history_->record(step_, hn, in.restarted);
  z_target_[step_].copy_(agent_->z(agent_->priv_norm(in.priv)));
  return agent_->action_mean(agent_->obs_norm(in.obs), spec_.teacher_drives ? z_target_[step_] : agent_->z_hat(hn));
}

UpdateStats AdaptorRegression::update() {
  const auto targets = z_target_.flatten(0, 1);
  double last = 0;
  for (int epoch = 0; epoch < spec_.epochs; ++epoch) {
    double sum = 0;
    const auto batches = draw_minibatches(z_target_.size(0), z_target_.size(1), spec_.minibatches, spec_.minibatch_by);
    for (const auto& idx : batches) {
      const auto windows = history_->windows(idx);
      const auto loss =
          adaptation_loss(targets.index_select(0, idx), agent_->phi->forward_windows(windows.rows, windows.starts));
      optimizer_.zero_grad();
      loss.backward();
      std::vector<double> mean_loss{loss.item<double>()};
      dp_->average_gradients(agent_->adaptor_parameters(), mean_loss);
      optimizer_.step();
      sum += mean_loss[0];
    }
    last = sum / static_cast<double>(batches.size());
  }
  UpdateStats st;
  st.adaptation_loss = last;
  st.learning_rate = spec_.learning_rate;
  return st;
}

}  // namespace ftquad::rl
