#include "ftquad/env/randomization.h"

#include <algorithm>
#include <cmath>

namespace ftquad {

RandomizationSpec RandomizationSpec::from_config(const Config& cfg) {
  RandomizationSpec s;
  cfg.read("randomization", {{"enabled", s.enabled},
                             {"payload_mass", s.payload_mass},
                             {"payload_com", s.payload_com},
                             {"link_mass_scale", s.link_mass_scale},
                             {"motor_strength", s.motor_strength},
                             {"friction", s.friction},
                             {"nominal_friction", s.nominal_friction}});
  return s;
}

DomainParams DomainParams::nominal(const RandomizationSpec& spec) {
  DomainParams p;
  p.motor_strength.fill(1.0);
  p.friction = spec.nominal_friction;
  return p;
}

DomainParams DomainParams::sample(const RandomizationSpec& spec, Rng& rng) {
  if (!spec.enabled) return nominal(spec);
  auto draw = [&rng](const std::pair<double, double>& r) { return rng.uniform(r.first, r.second); };
  DomainParams p;
  p.payload_mass = draw(spec.payload_mass);
  for (auto& c : p.payload_com) c = draw(spec.payload_com);
  for (auto& s : p.motor_strength) s = draw(spec.motor_strength);
  p.friction = draw(spec.friction);
  p.link_mass_scale = draw(spec.link_mass_scale);
  return p;
}

void DomainParams::write_privileged(float* d) const {
  *d++ = static_cast<float>(payload_mass);
  for (double c : payload_com) *d++ = static_cast<float>(c);
  for (double s : motor_strength) *d++ = static_cast<float>(s);
  *d = static_cast<float>(friction);
}

ModelBaseline::ModelBaseline(const mjModel* m, const RobotIndex& robot)
    : body_mass(m->body_mass, m->body_mass + m->nbody),
      body_inertia(m->body_inertia, m->body_inertia + 3 * m->nbody),
      body_ipos(m->body_ipos, m->body_ipos + 3 * m->nbody),
      jnt_range(m->jnt_range, m->jnt_range + 2 * m->njnt),
      jnt_solref(m->jnt_solref, m->jnt_solref + mjNREF * m->njnt),
      jnt_solimp(m->jnt_solimp, m->jnt_solimp + mjNIMP * m->njnt),
      trunk_body(robot.trunk_body) {
  const int root = m->body_rootid[robot.trunk_body];
  for (int b = 1; b < m->nbody; ++b)
    if (b != robot.trunk_body && m->body_rootid[b] == root) leg_bodies.push_back(b);
}

void write_env_model(const ModelBaseline& base, const RobotIndex& robot, const FailureSpec& failure_spec,
                     const DomainParams& params, const FailureState& failures, mjModel* m) {
  std::copy(base.body_mass.begin(), base.body_mass.end(), m->body_mass);
  std::copy(base.body_inertia.begin(), base.body_inertia.end(), m->body_inertia);
  std::copy(base.body_ipos.begin(), base.body_ipos.end(), m->body_ipos);
  for (int b : base.leg_bodies) {
    m->body_mass[b] *= params.link_mass_scale;
    for (int k = 0; k < 3; ++k) m->body_inertia[3 * b + k] *= params.link_mass_scale;
  }
  const int t = base.trunk_body;
  m->body_mass[t] = std::max(base.body_mass[t] + params.payload_mass, 0.1 * base.body_mass[t]);
  m->body_ipos[3 * t] += params.payload_com[0];
  m->body_ipos[3 * t + 1] += params.payload_com[1];

  for (int g = 0; g < m->ngeom; ++g) m->geom_friction[3 * g] = params.friction;

  std::copy(base.jnt_range.begin(), base.jnt_range.end(), m->jnt_range);
  std::copy(base.jnt_solref.begin(), base.jnt_solref.end(), m->jnt_solref);
  std::copy(base.jnt_solimp.begin(), base.jnt_solimp.end(), m->jnt_solimp);
  for (int k = 0; k < failures.count; ++k) {
    const FailureEvent& e = failures.events[k];
    if (!failures.active[k] || e.kind != FailureKind::kLock) continue;
    const int id = robot.joint[e.joint];
    const double half = std::abs(e.tolerance);
    m->jnt_range[2 * id] = failures.center[k] - half;
    m->jnt_range[2 * id + 1] = failures.center[k] + half;
    std::copy(failure_spec.lock_solref.begin(), failure_spec.lock_solref.end(), m->jnt_solref + mjNREF * id);
    std::copy(failure_spec.lock_solimp.begin(), failure_spec.lock_solimp.end(), m->jnt_solimp + mjNIMP * id);
  }
}

}  // namespace ftquad
