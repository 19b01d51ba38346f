// The collector's improvement mode (collector.h ImproveCollectOptions): the acting network plus
// exploration plays, the teacher labels, and each recorded step carries its PlayedStep.
#include <algorithm>
#include <cmath>

#include "actor/collector.h"
#include "common/env/embedded_environment.h"
#include "common/features/profile_proto.h"
#include "common/improve/action_codec.h"

namespace mimic::actor {
namespace {

// The seed stream of exploration's draws (Rng::DeriveSeed of the trial's policy seed).
constexpr uint64_t kExploreStream = 0xE8A10E;

improve::BallHolder HolderOf(const env::TaskEnvironment& env) {
  const env::EmbeddedEnvironment* embedded = env.embedded();
  if (embedded == nullptr) return improve::BallHolder::kNobody;  // not reached: CheckOptions
  return improve::HolderOf(embedded->referee().holder_side());
}

}  // namespace

void Collector::SetActing(ActingNet acting) {
  next_acting_ = std::move(acting);
  acting_pending_ = true;
}

double Collector::epsilon() const {
  return options_.improve.epsilon.At(env_->next_trial_id());
}
double Collector::sigma() const {
  return options_.improve.sigma.At(env_->next_trial_id());
}

Status Collector::StepImproving(Batcher& batch) {
  const ImproveCollectOptions& o = options_.improve;
  if (!in_trial_) {
    MIMIC_RETURN_IF_ERROR(BeginTrial());
    if (acting_pending_) {
      acting_ = std::move(next_acting_);
      acting_pending_ = false;
      if (!options_.rollout.shot_y.empty() && acting_.net) {
        rollout_base_ = std::make_unique<policies::MimicPolicy>(extractor_.spec(), *acting_.net);
        SetRolloutBase(rollout_base_.get());
        // BeginTrial reseeded before the improver existed: this trial's draws, as every later one.
        rollout_->Reseed(Rng::DeriveSeed(env_->seeds().policy, kRolloutStream));
      }
    }
    explore_rng_.Seed(Rng::DeriveSeed(env_->seeds().policy, kExploreStream));
    reward_ = improve::Reward(o.reward);
    extractor_.Extract(env_->State(), features_);
    reward_.BeginTrial(features_.data());
  }
  const bool teacher_acts = !acting_.net || env_->trial_id() < o.teacher_trials;
  const world::WorldState& state = env_->State();
  world::Action label = teacher_->Act(state);
  if (rollout_) label = ImproveLabel(state, label);
  const int step = env_->trial_steps();
  extractor_.Extract(state, features_);
  proto::PlayedStep played;
  world::Action executed = label;
  if (teacher_acts) {
    // The teacher's action as the critic sees one: one-hot, its parameters (clamped below).
    played.set_action(static_cast<proto::ActionType>(
        std::min(static_cast<int>(label.type), world::kNumLearnedActions - 1)));
    for (int k = 0; k < world::kNumLearnedActions; ++k) {
      played.add_weights(k == static_cast<int>(label.type) ? 1.0f : 0.0f);
    }
    for (int s = 0; s < world::kNumParams; ++s) {
      const world::ParamRange r = world::kParamRanges[static_cast<size_t>(s)];
      const double p = label.params[static_cast<size_t>(s)];
      played.add_params(static_cast<float>(std::isfinite(p) ? std::clamp(p, r.lo, r.hi) : 0.0));
    }
  } else {
    const net::OutputLayout layout = acting_.net->spec().outputs();
    outputs_.resize(static_cast<size_t>(layout.size()));
    acting_.net->Outputs(features_.data(), 1, outputs_.data());
    const improve::Explored e = improve::Explore(
        outputs_.data(), layout, features_.data(), improve::CodecOptions{},
        o.epsilon.At(env_->trial_id()), o.sigma.At(env_->trial_id()), explore_rng_);
    executed = e.action;
    if (e.random_action) ++counters_.explored_actions;
    ++counters_.mimic_steps;
    played.set_action(static_cast<proto::ActionType>(static_cast<int>(e.action.type)));
    for (int k = 0; k < improve::kActionWeights; ++k) played.add_weights(e.critic_action[k]);
    for (int s = 0; s < world::kNumParams; ++s) {
      // The critic's normalized value back in raw units (the learner normalizes it again).
      const world::ParamRange r = world::kParamRanges[static_cast<size_t>(s)];
      const double raw = improve::DenormalizeParam(s, e.critic_action[improve::kActionWeights + s]);
      played.add_params(static_cast<float>(std::clamp(raw, r.lo, r.hi)));
    }
  }
  const bool record = Recordable(label);
  env_->Act(executed);
  const world::TrialStatus status = env_->Step();
  if (status != world::TrialStatus::kServerDown) {
    next_features_.resize(features_.size());
    extractor_.Extract(env_->State(), next_features_);
    const improve::RewardTerms r = reward_.Step(next_features_.data(), status, HolderOf(*env_));
    played.set_reward(static_cast<float>(r.total));
    played.set_terminal(status != world::TrialStatus::kInGame);
  }
  if (record) {
    proto::Transition* t = batch.AddTransition();
    FillLabel(label, step, t);
    if (!teacher_acts) {
      t->set_acting_version(acting_.version);
      t->set_executor(proto::EXECUTOR_MIMIC);
    }
    *t->mutable_played() = std::move(played);
  }
  return EndStep(status, batch);
}

}  // namespace mimic::actor
