#include "tools/improve/gradient_check.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>

#include "common/core/rng.h"
#include "common/env/embedded_environment.h"
#include "common/improve/action_codec.h"
#include "common/net/inference.h"
#include "common/policies/factory.h"

namespace mimic::improve_demo {

void ProbeGradient(const char* when, improve::PaDdpg& ddpg, const improve::Replay& replay,
                   const ProbeOptions& o, const Evaluate& evaluate) {
  const net::Network& actor = ddpg.actor();
  const size_t count = actor.layout().total_floats();
  Rng rng(Rng::DeriveSeed(o.seed, 40));
  improve::ReplayBatch batch;
  std::vector<double> q_dir(count, 0.0), bc_dir(count, 0.0);
  std::vector<float> g0(count, 0.0f), g1(count, 0.0f);
  for (int k = 0; k < o.batches; ++k) {
    replay.Peek(o.batch, rng, &batch);
    improve::UpdateStats stats;
    ddpg.ActorGradient(batch, 0.0, g0.data(), &stats);
    ddpg.ActorGradient(batch, 1.0, g1.data(), &stats);
    for (size_t i = 0; i < count; ++i) {
      q_dir[i] += g0[i];
      bc_dir[i] += double{g1[i]} - g0[i];
    }
  }
  double theta = 0.0, qn = 0.0, bn = 0.0, dot = 0.0;
  for (size_t i = 0; i < count; ++i) {
    theta += double{actor.parameters()[i]} * actor.parameters()[i];
    qn += q_dir[i] * q_dir[i];
    bn += bc_dir[i] * bc_dir[i];
    dot += q_dir[i] * bc_dir[i];
  }
  theta = std::sqrt(theta), qn = std::sqrt(qn), bn = std::sqrt(bn);
  const Rate base = evaluate(actor);
  std::printf(
      "event=probe when=%s batches=%d trials=%d theta_norm=%.4f q_grad_norm=%.6g bc_grad_norm=%.6g "
      "cosine_q_bc=%.4f base_goal_rate=%.4f\n",
      when, o.batches, o.trials, theta, qn / o.batches, bn / o.batches,
      qn > 0 && bn > 0 ? dot / (qn * bn) : 0.0, base.goal_rate);
  for (int which = 0; which < 2; ++which) {
    const std::vector<double>& d = which == 0 ? q_dir : bc_dir;
    const double norm = which == 0 ? qn : bn;
    if (!(norm > 0.0)) continue;
    const size_t l2_steps = o.l2_steps.size();
    for (size_t k = 0; k < l2_steps + o.sign_steps.size(); ++k) {
      const bool by_sign = k >= l2_steps;
      const double eta = by_sign ? o.sign_steps[k - l2_steps] : o.l2_steps[k];
      Rate rates[2];
      for (int sign = 0; sign < 2; ++sign) {
        net::Network moved = actor;
        const double step = (sign == 0 ? -1.0 : 1.0) * (by_sign ? eta : eta * theta / norm);
        for (size_t i = 0; i < count; ++i) {
          const double di = by_sign ? (d[i] > 0.0) - (d[i] < 0.0) : d[i];
          moved.parameters()[i] = static_cast<float>(moved.parameters()[i] + step * di);
        }
        rates[sign] = evaluate(moved);
      }
      std::printf(
          "event=probe_step when=%s direction=%s step=%s eta=%.5g downhill_goal_rate=%.4f "
          "uphill_goal_rate=%.4f base_goal_rate=%.4f downhill_steps_per_goal=%.2f\n",
          when, which == 0 ? "q" : "bc", by_sign ? "sign" : "l2", eta, rates[0].goal_rate,
          rates[1].goal_rate, base.goal_rate, rates[0].steps_per_goal);
    }
  }
  std::fflush(stdout);
}

namespace {

// One greedy trial of the actor, replayed from its reset; at step t (t >= 0) the slot's
// normalised parameter moved by `offset` (clamped to [-1, 1] for a power, wrapped for a
// direction).
struct Played {
  int steps = 0;
  double return_from_t = 0.0;
  std::vector<double> rewards;
  double base_x = 0.0;    // the actor's normalised value at t
  double moved_to = 0.0;  // the normalised value played at t
  std::vector<float> state_t;
  std::vector<float> outputs_t;
  world::ActionType action_t = world::ActionType::kDash;
  world::Action teacher_t;  // the teacher's label of s_t (it labels every state, as in DAgger)
};

Played Play(env::TaskEnvironment& env, uint64_t trial, net::InferenceNet& net,
            features::FeatureExtractor& extractor, const CheckOptions& o, int t, int slot,
            double offset) {
  Played p;
  env.set_next_trial_id(trial);
  if (!env.Reset().ok()) return p;
  improve::Reward reward(o.reward);
  auto teacher = policies::MakeTeacher(o.teacher, env.seeds().policy);
  std::vector<float> f(extractor.size());
  std::vector<float> outputs(net.spec().outputs().size());
  std::vector<double> rewards;
  extractor.Extract(env.State(), f.data());
  reward.BeginTrial(f.data());
  world::TrialStatus status = world::TrialStatus::kInGame;
  while (status == world::TrialStatus::kInGame) {
    const int step = static_cast<int>(rewards.size());
    net::Decision d = net.Act(f.data());
    if (teacher.ok()) {
      const world::Action label = (*teacher)->Act(env.State());
      if (step == t) p.teacher_t = label;
    }
    if (step == t) {
      p.state_t = f;
      net.Outputs(f.data(), 1, outputs.data());
      p.outputs_t = outputs;
      p.action_t = d.action;
      p.base_x = improve::NormalizeParam(slot, d.params[slot]);
      double x = p.base_x + offset;
      const bool power = world::kParamRanges[slot].hi <= 100.0;
      if (power) x = std::clamp(x, -1.0, 1.0);
      p.moved_to = x;
      if (!power && x > 1.0) x -= 2.0;  // a direction wraps
      if (!power && x < -1.0) x += 2.0;
      d.params[slot] = static_cast<float>(improve::DenormalizeParam(slot, static_cast<float>(x)));
    }
    world::Action a;
    a.type = d.action;
    for (int s = 0; s < net::kNumParams; ++s) {
      a.params[s] = world::ParamBelongsTo(d.action, s) ? double{d.params[s]} : 0.0;
    }
    env.Act(a);
    status = env.Step();
    extractor.Extract(env.State(), f.data());
    rewards.push_back(
        reward.Step(f.data(), status, improve::HolderOf(env.embedded()->referee().holder_side()))
            .total);
  }
  p.steps = static_cast<int>(rewards.size());
  p.rewards = rewards;
  double r = 0.0;
  for (int u = p.steps - 1; u >= std::max(t, 0); --u) r = rewards[u] + o.gamma * r;
  p.return_from_t = r;
  return p;
}

}  // namespace

void CheckCriticGradient(const char* when, const improve::PaDdpg& ddpg, env::TaskOptions task,
                         const features::FeatureSpec& spec, const CheckOptions& o) {
  if (o.states <= 0) return;
  task.stream = kCheckStream;
  Result<std::unique_ptr<env::TaskEnvironment>> env = env::TaskEnvironment::Create(task);
  if (!env.ok()) return;
  net::InferenceNet net = net::InferenceNet::FromNetwork(ddpg.actor(), {}, 1);
  features::FeatureExtractor extractor(spec);
  Rng rng(Rng::DeriveSeed(task.seed, 50));
  const improve::Critic& critic = ddpg.critic();
  const int s = critic.spec().state_size;
  // Per slot: pairs, nonzero finite differences, sign agreements, and sums for the correlation.
  struct Tally {
    int pairs = 0, nonzero = 0, agree = 0;
    int teacher_pairs = 0, teacher_agree = 0;  // the control: toward the teacher's value
    double sx = 0, sy = 0, sxx = 0, syy = 0, sxy = 0;
  };
  Tally slots[net::kNumParams], all;
  int mismatches = 0;
  for (int i = 0; i < o.states; ++i) {
    const Played base = Play(**env, i, net, extractor, o, -1, 0, 0.0);
    if (base.steps < 1) continue;
    const int t = static_cast<int>(rng.UniformInt(static_cast<uint64_t>(base.steps)));
    const Played at = Play(**env, i, net, extractor, o, t, 0, 0.0);
    mismatches += at.rewards != base.rewards;  // the replay is not the trial it replays
    // The critic's gradient at (s_t, enc(mu(s_t))).
    std::vector<float> input(at.state_t);
    input.resize(static_cast<size_t>(critic.spec().input_size()));
    improve::EncodeOutputs(at.outputs_t.data(), net.spec().outputs(), at.state_t.data(),
                           ddpg.options().codec, input.data() + s);
    improve::CriticPass pass;
    float q = 0.0f, dq = 1.0f;
    critic.Forward(input.data(), 1, &q, &pass);
    std::vector<float> d_input(input.size());
    critic.Backward(pass, &dq, nullptr, d_input.data());
    for (int slot = 0; slot < net::kNumParams; ++slot) {
      if (!world::ParamBelongsTo(at.action_t, slot)) continue;
      const Played up = Play(**env, i, net, extractor, o, t, slot, o.delta);
      const Played down = Play(**env, i, net, extractor, o, t, slot, -o.delta);
      const double width = up.moved_to - down.moved_to;
      if (!(width > 0.0)) continue;
      const double fd = (up.return_from_t - down.return_from_t) / width;
      const double g = d_input[static_cast<size_t>(s + improve::kActionWeights + slot)];
      // The control: does moving toward the teacher's value raise the return? (the teacher's
      // action of the same type only; a direction's difference wrapped)
      double toward = 0.0;
      if (at.teacher_t.type == at.action_t) {
        toward = improve::NormalizeParam(slot, at.teacher_t.params[slot]) - up.base_x;
        if (world::kParamRanges[slot].hi > 100.0) toward = std::remainder(toward, 2.0);
      }
      for (Tally* k : {&slots[slot], &all}) {
        ++k->pairs;
        if (fd == 0.0) continue;
        ++k->nonzero;
        k->agree += (fd > 0.0) == (g > 0.0);
        if (toward != 0.0) {
          ++k->teacher_pairs;
          k->teacher_agree += (fd > 0.0) == (toward > 0.0);
        }
        k->sx += g, k->sy += fd, k->sxx += g * g, k->syy += fd * fd, k->sxy += g * fd;
      }
    }
  }
  auto print = [&](const char* slot, const Tally& k) {
    const double n = k.nonzero;
    const double cov = k.sxy - k.sx * k.sy / std::max(n, 1.0);
    const double vx = k.sxx - k.sx * k.sx / std::max(n, 1.0);
    const double vy = k.syy - k.sy * k.sy / std::max(n, 1.0);
    std::printf(
        "event=critic_check when=%s slot=%s states=%d delta=%.3f pairs=%d nonzero=%d "
        "sign_agreement=%.4f correlation=%.4f teacher_pairs=%d teacher_agreement=%.4f "
        "replay_mismatches=%d\n",
        when, slot, o.states, o.delta, k.pairs, k.nonzero, n > 0 ? k.agree / n : 0.0,
        vx > 0 && vy > 0 ? cov / std::sqrt(vx * vy) : 0.0, k.teacher_pairs,
        k.teacher_pairs > 0 ? double(k.teacher_agree) / k.teacher_pairs : 0.0, mismatches);
  };
  static const char* kNames[net::kNumParams] = {"dash_power",     "dash_direction",
                                                "turn_direction", "tackle_direction",
                                                "kick_power",     "kick_direction"};
  for (int slot = 0; slot < net::kNumParams; ++slot) {
    if (slots[slot].pairs > 0) print(kNames[slot], slots[slot]);
  }
  print("all", all);
  std::fflush(stdout);
}

}  // namespace mimic::improve_demo
