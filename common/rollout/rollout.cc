#include "common/rollout/rollout.h"

#include <algorithm>
#include <cmath>

#include "common/improve/exploration.h"  // StandardNormal
#include "common/net/loss.h"
#include "common/soccer/field.h"

namespace mimic::rollout {

world::Action Perturb(const world::Action& a, double power_sigma, double direction_sigma,
                      Rng* rng) {
  world::Action p = a;
  for (int s = 0; s < world::kNumParams; ++s) {
    const double z =
        improve::StandardNormal(*rng);  // drawn for every slot: the stream does not depend on a
    if (!world::ParamBelongsTo(a.type, s)) continue;
    if (net::IsDirectionSlot(s)) {
      p.params[s] = net::WrapDegrees(a.params[s] + direction_sigma * z);
    } else {
      p.params[s] = std::clamp(a.params[s] + power_sigma * z, world::kParamRanges[s].lo,
                               world::kParamRanges[s].hi);
    }
  }
  return p;
}

std::vector<world::Action> ShotsAtTheGoal(const world::WorldState& state,
                                          const std::vector<double>& target_y, double power,
                                          double kickable) {
  std::vector<world::Action> shots;
  const Vec2 ball = state.ball.pos;
  if ((ball - state.self.pos).Length() >= kickable) return shots;
  for (double y : target_y) {
    const double deg = std::atan2(y - ball.y, soccer::kPitchHalfLength - ball.x) * 180.0 / M_PI;
    shots.push_back(world::Action::Kick(power, net::WrapDegrees(deg - state.self.body_deg)));
  }
  return shots;
}

std::vector<world::Action> OtherActions(world::ActionType chosen,
                                        const std::array<float, world::kNumParams>& params) {
  std::vector<world::Action> others;
  for (world::ActionType t :
       {world::ActionType::kDash, world::ActionType::kTurn, world::ActionType::kKick}) {
    if (t == chosen) continue;
    world::Action a;
    a.type = t;
    for (int s = 0; s < world::kNumParams; ++s) {
      a.params[s] = world::ParamBelongsTo(t, s) ? static_cast<double>(params[s]) : 0.0;
    }
    others.push_back(a);
  }
  return others;
}

Improver::Improver(const Options& options, world::Policy* base)
    : options_(options), base_(base), rng_(options.seed) {}

double Improver::Rollout(const env::TaskEnvironment& env, const world::Action& first,
                         uint64_t noise) {
  std::unique_ptr<env::TaskEnvironment> fork = env.Fork();
  // Every step's noise from its own seed: candidates that draw different amounts of noise
  // (a kick's, a dash's) still meet the same noise on the same later step.
  Rng step_seeds(noise);
  fork->Act(first);
  fork->ReseedNoise(step_seeds.NextU64());
  world::TrialStatus status = fork->Step();
  int t = 1;
  while (status == world::TrialStatus::kInGame) {
    fork->Act(base_->Act(fork->State()));
    fork->ReseedNoise(step_seeds.NextU64());
    status = fork->Step();
    ++t;
  }
  stats_.rollout_steps += t;
  return status == world::TrialStatus::kGoal ? std::pow(options_.gamma, t) : 0.0;
}

double Improver::Value(const env::TaskEnvironment& env, const world::Action& first, int samples,
                       uint64_t seed) {
  Rng rng(seed);
  double sum = 0.0;
  for (int m = 0; m < samples; ++m) sum += Rollout(env, first, rng.NextU64());
  return sum / samples;
}

world::Action Improver::Improve(const env::TaskEnvironment& env, const world::Action& base_action,
                                const std::vector<world::Action>& alternatives) {
  candidates_.assign(1, base_action);
  for (int c = 0; c < options_.perturbations; ++c) {
    candidates_.push_back(
        Perturb(base_action, options_.power_sigma, options_.direction_sigma, &rng_));
  }
  const int first_alternative = static_cast<int>(candidates_.size());
  candidates_.insert(candidates_.end(), alternatives.begin(), alternatives.end());
  ++stats_.decisions;
  if (candidates_.size() == 1) return base_action;  // nothing to compare: no rollouts
  ++stats_.compared;
  const int samples = std::max(options_.samples, 1);
  std::vector<uint64_t> noise(samples);
  for (uint64_t& n : noise) n = rng_.NextU64();
  std::vector<double> base_scores(samples);
  for (int m = 0; m < samples; ++m) base_scores[m] = Rollout(env, base_action, noise[m]);
  double base_value = 0.0;
  for (double v : base_scores) base_value += v / samples;
  int best = 0;
  double best_value = base_value;
  for (int c = 1; c < static_cast<int>(candidates_.size()); ++c) {
    // The paired differences to the base on the same noise: a candidate must beat the base by
    // `confidence` standard errors of their mean, so a lucky rollout does not switch.
    double mean = 0.0, square = 0.0;
    for (int m = 0; m < samples; ++m) {
      const double d = Rollout(env, candidates_[c], noise[m]) - base_scores[m];
      mean += d / samples;
      square += d * d / samples;
    }
    const double se =
        samples > 1 ? std::sqrt(std::max(square - mean * mean, 0.0) / (samples - 1)) : 0.0;
    const double value = base_value + mean;
    if (mean > 0.0 && mean > options_.confidence * se && value > best_value) {
      best_value = value;
      best = c;
    }
  }
  if (best != 0) ++stats_.changed;
  if (best >= first_alternative) ++stats_.alternative;
  stats_.base_value_sum += base_value;
  stats_.best_value_sum += best_value;
  return candidates_[best];
}

}  // namespace mimic::rollout
