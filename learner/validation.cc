#include "learner/validation.h"

#include <cmath>
#include <string>

#include "common/env/task.h"
#include "common/world/action.h"

namespace mimic::learner {
namespace {

// Features are computed in double and stored as float; allow the rounding, nothing more.
constexpr float kFeatureSlack = 1e-5f;
// Parameters are raw units (power, degrees); the same slack for float rounding at the bounds.
constexpr double kParamSlack = 1e-3;

std::string Num(double v) { return std::to_string(v); }

}  // namespace

std::optional<Refusal> CheckHello(const proto::Hello& hello, const Expectations& expect) {
  // The task first: an actor of another task also differs in feature size, and the task is what
  // its operator has to change.
  if (hello.task() != proto::TASK_UNSPECIFIED && hello.task() != expect.task) {
    return Refusal{"task", "hello.task is " + proto::Task_Name(hello.task()) +
                               "; this learner learns " + proto::Task_Name(expect.task)};
  }
  if (hello.feature_size() != 0 && static_cast<int>(hello.feature_size()) != expect.feature_size) {
    return Refusal{"feature_size", "hello.feature_size is " + std::to_string(hello.feature_size()) +
                                       "; this learner takes " +
                                       std::to_string(expect.feature_size)};
  }
  if (hello.profile() != proto::FEATURE_PROFILE_UNSPECIFIED && hello.profile() != expect.profile) {
    return Refusal{"profile", "hello.profile is " + proto::FeatureProfile_Name(hello.profile()) +
                                  "; this learner takes " +
                                  proto::FeatureProfile_Name(expect.profile)};
  }
  if (hello.role().size() > kMaxHelloRoleBytes || hello.host().size() > kMaxHelloHostBytes) {
    return Refusal{"hello_field", "hello.role has " + std::to_string(hello.role().size()) +
                                      " bytes and hello.host " +
                                      std::to_string(hello.host().size()) + "; at most " +
                                      std::to_string(kMaxHelloRoleBytes) + " and " +
                                      std::to_string(kMaxHelloHostBytes)};
  }
  if (hello.actor_id() == env::kEvaluationStream) {
    return Refusal{"actor_id", "actor id " + std::to_string(hello.actor_id()) +
                                   " is the evaluations' seed stream; take another"};
  }
  if (hello.max_queue() > expect.sequence_window) {
    return Refusal{"sequence_window",
                   "the actor holds up to " + std::to_string(hello.max_queue()) +
                       " unacknowledged batches (--queue), more than this learner's sequence "
                       "window of " +
                       std::to_string(expect.sequence_window) +
                       " (--sequence-window): lower the one or raise the other"};
  }
  return std::nullopt;
}

std::optional<Refusal> CheckPlayed(const proto::PlayedStep& played, const std::string& at) {
  const std::string where = at + ".played";
  const int action = static_cast<int>(played.action());
  if (action < 0 || action >= world::kNumLearnedActions) {
    return Refusal{"played_action",
                   where + ".action is " + std::to_string(action) + "; learned actions are 0..3"};
  }
  if (played.params_size() != world::kNumParams) {
    return Refusal{"played_param",
                   where + " has " + std::to_string(played.params_size()) + " params; 6 required"};
  }
  for (int p = 0; p < world::kNumParams; ++p) {
    const double v = played.params(p);
    const world::ParamRange range = world::kParamRanges[p];
    if (!std::isfinite(v) || v < range.lo - kParamSlack || v > range.hi + kParamSlack) {
      return Refusal{"played_param", where + ".params[" + std::to_string(p) + "] = " + Num(v) +
                                         " is not within [" + Num(range.lo) + ", " + Num(range.hi) +
                                         "]"};
    }
  }
  if (played.weights_size() != 4) {
    return Refusal{"played_weights", where + " has " + std::to_string(played.weights_size()) +
                                         " weights; 4 required"};
  }
  double sum = 0.0;
  for (int k = 0; k < 4; ++k) {
    const float w = played.weights(k);
    if (!std::isfinite(w) || w < 0.0f || w > 1.0f) {
      return Refusal{"played_weights", where + ".weights[" + std::to_string(k) + "] = " + Num(w) +
                                           " is not within [0, 1]"};
    }
    sum += w;
  }
  if (std::abs(sum - 1.0) > kWeightSumSlack) {
    return Refusal{"played_weights", where + ".weights sum to " + Num(sum) + "; 1 required"};
  }
  for (int k = 0; k < 4; ++k) {
    if (played.weights(k) > played.weights(action)) {
      return Refusal{"played_weights", where + ".weights[" + std::to_string(k) +
                                           "] exceeds the played action's (" +
                                           std::to_string(action) + ")"};
    }
  }
  if (!std::isfinite(played.reward()) || std::abs(played.reward()) > kMaxAbsReward) {
    return Refusal{"reward", where + ".reward is " + Num(played.reward()) + "; finite, within " +
                                 Num(kMaxAbsReward) + " either way"};
  }
  return std::nullopt;
}

std::optional<Refusal> CheckBatch(const proto::TransitionBatch& batch, const Expectations& expect) {
  if (batch.sequence() == 0) return Refusal{"sequence", "batch.sequence is 0; sequences start at 1"};
  for (int i = 0; i < batch.transitions_size(); ++i) {
    const proto::Transition& t = batch.transitions(i);
    const std::string at = "transitions[" + std::to_string(i) + "]";
    if (t.features_size() != expect.feature_size) {
      return Refusal{"feature_count", at + " has " + std::to_string(t.features_size()) +
                                          " features; this learner takes " +
                                          std::to_string(expect.feature_size)};
    }
    for (int f = 0; f < t.features_size(); ++f) {
      const float v = t.features(f);
      if (!std::isfinite(v)) {
        return Refusal{"non_finite_feature",
                       at + ".features[" + std::to_string(f) + "] is " + Num(v)};
      }
      if (v < -1.0f - kFeatureSlack || v > 1.0f + kFeatureSlack) {
        return Refusal{"feature_range", at + ".features[" + std::to_string(f) + "] = " + Num(v) +
                                            " is outside [-1, 1]"};
      }
    }
    if (t.profile() != proto::FEATURE_PROFILE_UNSPECIFIED && t.profile() != expect.profile) {
      return Refusal{"profile", at + ".profile is " + std::to_string(t.profile())};
    }
    const int action = static_cast<int>(t.action());
    if (action < 0 || action >= world::kNumLearnedActions) {
      return Refusal{"action_range", at + ".action is " + std::to_string(action) +
                                         "; learned actions are 0..3"};
    }
    if (t.params_size() != world::kNumParams) {
      return Refusal{"param_count",
                     at + " has " + std::to_string(t.params_size()) + " params; 6 required"};
    }
    for (int p = 0; p < world::kNumParams; ++p) {
      const double v = t.params(p);
      const world::ParamRange range = world::kParamRanges[p];
      if (!std::isfinite(v)) {
        return Refusal{"non_finite_param", at + ".params[" + std::to_string(p) + "] is " + Num(v)};
      }
      if (v < range.lo - kParamSlack || v > range.hi + kParamSlack) {
        return Refusal{"param_range", at + ".params[" + std::to_string(p) + "] = " + Num(v) +
                                          " is outside [" + Num(range.lo) + ", " + Num(range.hi) +
                                          "]"};
      }
    }
    // DAgger's fields: a known executor, and a mimic step names the snapshot that played it.
    if (!proto::Executor_IsValid(t.executor())) {
      return Refusal{"executor", at + ".executor is " + std::to_string(t.executor()) +
                                     "; 0 (teacher) or 1 (mimic)"};
    }
    if (t.executor() == proto::EXECUTOR_MIMIC && t.acting_version() == 0) {
      return Refusal{"acting_version",
                     at + " was executed by the mimic but names no snapshot (acting_version 0)"};
    }
    if (t.has_played()) {
      if (auto r = CheckPlayed(t.played(), at)) return r;
    }
    if (t.actor_id() != batch.actor_id()) {
      return Refusal{"actor_mismatch", at + ".actor_id is " + std::to_string(t.actor_id()) +
                                           "; the batch's is " + std::to_string(batch.actor_id())};
    }
  }
  return std::nullopt;
}

}  // namespace mimic::learner
