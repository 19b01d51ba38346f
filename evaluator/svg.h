// The evaluator's two pictures, written as plain SVG by hand:
//   learning_curve.svg  goal % with its 95% interval (and the teacher's rate and the paper's
//                       figure, when known) and the two losses (softmax, euclidean; train dashed,
//                       held-out solid) against training samples, one panel each
//   trials.svg          a few trials of one snapshot on the half field, a sample that shows every
//                       outcome that happened: the agent's, the ball's and the keeper's paths,
//                       coloured by how each trial ended (the paper's Figure 5)
#pragma once

#include <cstdint>
#include <optional>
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
  int trial = 0;  // 0, 1, 2, ... in the order played
};

// Keeps `count` of the trials it is shown to draw, a sample that shows how the policy fails as
// well as how it scores: the first trial of each outcome that occurred, then the earliest of the
// rest, in the order played. Call OnStep with the state of every step and OnEnd with the terminal
// state (RunTrials' two observers, evaluation.h). Memory: at most `count` trials per outcome.
class PathRecorder {
 public:
  explicit PathRecorder(int count) : count_(count) {}
  void OnStep(const world::WorldState& s);
  void OnEnd(const world::WorldState& s, world::TrialStatus status, int steps);
  // The sample, in the order played.
  std::vector<TrialPath>& paths();

 private:
  int count_;
  int trials_ = 0;
  std::vector<std::vector<TrialPath>> by_outcome_ = std::vector<std::vector<TrialPath>>(6);
  std::vector<TrialPath> sample_;
  TrialPath current_;
};

// What the goal panel is held against: the teacher's rate on the same trials and the paper's
// figure, each drawn as a labelled line when set.
struct CurveReferences {
  std::optional<double> teacher_goal_pct;
  std::string teacher_label = "teacher";
  std::optional<double> paper_goal_pct;
  std::string paper_label = "paper";
};

// REQUIRES nothing: no records give empty axes with a note.
std::string LearningCurveSvg(const std::vector<EvalRecord>& records,
                             const CurveReferences& references = {});

// `title` names the snapshot, e.g. "snapshot 12 (samples 480000)".
std::string TrialsSvg(const std::vector<TrialPath>& trials, std::string_view title);

}  // namespace mimic::evaluator
