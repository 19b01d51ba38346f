// The evaluator's two pictures, written as plain SVG by hand:
//   learning_curve.svg  goal % and the two losses (softmax, euclidean; train dashed, held-out
//                       solid) against training samples, one panel each
//   trials.svg          a few trials of one snapshot on the half field: the agent's, the ball's
//                       and the keeper's paths and how each trial ended (the paper's Figure 5)
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "common/core/geometry.h"
#include "common/world/action.h"
#include "common/world/world_state.h"
#include "evaluator/report.h"

namespace mimic::evaluator {

// One trial as drawn: positions per step in the global frame (the offense attacks +x).
struct TrialPath {
  std::vector<Vec2> agent;
  std::vector<Vec2> ball;
  std::vector<Vec2> keeper;  // empty without a keeper
  world::TrialStatus status = world::TrialStatus::kInGame;
  int steps = 0;
};

// Collects the paths of the first `count` trials it is shown: call OnStep with the state of
// every step and OnEnd with the terminal state (RunTrials' two observers, evaluation.h).
class PathRecorder {
 public:
  explicit PathRecorder(int count) : count_(count) {}
  void OnStep(const world::WorldState& s);
  void OnEnd(const world::WorldState& s, world::TrialStatus status, int steps);
  std::vector<TrialPath>& paths() { return paths_; }

 private:
  bool recording() const { return static_cast<int>(paths_.size()) < count_; }
  int count_;
  std::vector<TrialPath> paths_;
  TrialPath current_;
};

// REQUIRES nothing: no records give empty axes with a note.
std::string LearningCurveSvg(const std::vector<EvalRecord>& records);

// `title` names the snapshot, e.g. "snapshot 12 (samples 480000)".
std::string TrialsSvg(const std::vector<TrialPath>& trials, std::string_view title);

}  // namespace mimic::evaluator
