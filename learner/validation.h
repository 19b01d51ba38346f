// What the learner accepts from actors, beyond the envelope the codec already checked (schema
// versions, a body): a Hello that matches this learner's task and features, and batches whose
// every transition the trainer can learn from. A refusal names a short reason (the `reason=` of
// the event=refused log line and the counter it is counted under) and a detail for the Ack.
//
// Thread safety: pure functions.
#pragma once

#include <optional>
#include <string>

#include "proto/mimic.pb.h"

namespace mimic::learner {

struct Refusal {
  std::string reason;  // e.g. "feature_range"; no spaces
  std::string detail;  // e.g. "transitions[3].features[12] = 1.5 is outside [-1, 1]"
};

struct Expectations {
  int feature_size = 58;
  proto::FeatureProfile profile = proto::FEATURE_PROFILE_PAPER;
  proto::Task task = proto::TASK_EMPTY_GOAL;
  uint64_t sequence_window = 1024;  // a Hello's max_queue may not exceed it
};

// The longest role and host a Hello may carry (a host name is at most 253 bytes): both are kept
// for the session.
inline constexpr size_t kMaxHelloRoleBytes = 255;
inline constexpr size_t kMaxHelloHostBytes = 255;

// A Hello's feature size, profile and task, where set (0 / unspecified is not checked), must be
// this learner's (reasons feature_size, profile, task); its role and host short enough
// (hello_field: they are kept for the session and logged); its actor id not the evaluations' seed
// stream (actor_id); its max_queue, where set, within the sequence window (sequence_window).
std::optional<Refusal> CheckHello(const proto::Hello& hello, const Expectations& expect);

// Improvement mode's bounds on a PlayedStep (proto/mimic.proto): |reward| at most this (the
// shaped reward of a step is a few units; 1000 leaves room for other shapings, not for garbage),
// and the four weights summing to 1 within kWeightSumSlack (a float softmax's rounding).
inline constexpr float kMaxAbsReward = 1000.0f;
inline constexpr float kWeightSumSlack = 1e-3f;

// A transition's PlayedStep, where set: played action in [0, 4) (played_action), exactly 6
// played params, finite, within world::kParamRanges (played_param), exactly 4 weights, each
// finite in [0, 1], summing to 1, the played action's the largest (played_weights), a finite
// reward within kMaxAbsReward (reward). `at` prefixes the detail ("transitions[3]").
std::optional<Refusal> CheckPlayed(const proto::PlayedStep& played, const std::string& at);

// Every transition: exactly feature_size finite features in [-1, 1], the profile (where set),
// an action in [0, 4), exactly 6 finite parameters within world::kParamRanges, a known executor
// (a mimic step with its acting_version), the batch's actor id, and its PlayedStep where set
// (CheckPlayed). The batch: sequence >= 1.
std::optional<Refusal> CheckBatch(const proto::TransitionBatch& batch, const Expectations& expect);

}  // namespace mimic::learner
