# The field's gap closers (docs/learning.md "Gap closers"), each the presets' [JT] CNN with
# one key set: `ftquad reproduce`'s closer stages and scripts/gap_closers.sh both read this
# list, so the two train the same runs. Name (the run's suffix): key=value.
# Regularized online adaptation: mu pulled toward sg(z_hat), the weight 0 -> 0.1 at B/2.
regularized: train.jt.regularization.weight=0.1
# phi's gradient clipped apart from pi's and the critic's, to the same norm.
phi_clip: ppo.phi_max_grad_norm=1.0
# DAgger inside [JT]: phi regressed on z over a student-driven rollout every 20 iterations.
dagger: train.jt.dagger_every=20
# The hand-over's guard: an update stops at a minibatch whose KL passes 5x the desired 0.01.
kl_guard: ppo.kl_stop=0.05
