// The collection loop of mimic-actor: an environment, a teacher and the feature extractor turn
// each cycle the teacher plays into one Transition (state features, action, six parameters), and
// each finished trial into a TrialEnd.
//
// Trials are numbered 0, 1, 2, ... per actor id and each trial draws every random choice
// (placement, simulator noise, teacher, keeper) from seeds derived from (seed, actor id, trial id)
// alone, so trial k plays the same whatever came before it: a restarted actor that goes on from
// the learner's next_trial_id plays exactly the trials a never-stopped one would have. That holds
// for the embedded simulator (a fresh one per trial). Against a server (--server) the connection
// lives across trials: placements and policies are seeded once from the first trial id, and the
// server's own noise is the server's.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "actor/batcher.h"
#include "common/core/status.h"
#include "common/env/environment.h"
#include "common/features/feature_extractor.h"
#include "common/world/policy.h"
#include "proto/mimic.pb.h"

namespace mimic::actor {

struct CollectorOptions {
  env::Task task = env::Task::kEmptyGoal;
  std::string teacher = "stochastic";  // "deterministic" | "stochastic"
  features::FeatureProfile profile = features::FeatureProfile::kPaper;
  uint64_t seed = 1;
  uint64_t actor_id = 1;
  std::string server;  // "host:port" of mimic-server or rcssserver; empty: the embedded simulator
};

// The seeds of one trial, all derived from (seed, actor id, trial id).
struct TrialSeeds {
  uint64_t placement = 0;
  uint64_t simulator = 0;
  uint64_t teacher = 0;
  uint64_t keeper = 0;
};
TrialSeeds SeedsFor(uint64_t seed, uint64_t actor_id, uint64_t trial_id);

// Conversions to the wire enums.
proto::Task ToProto(env::Task task);
proto::FeatureProfile ToProto(features::FeatureProfile profile);
proto::TrialStatus ToProto(world::TrialStatus status);
// TEACHER_UNSPECIFIED for an unknown name.
proto::Teacher TeacherFromName(std::string_view name);

// The features the actor writes for these options (the paper's T = 0, O = 0 or 1).
features::FeatureSpec FeatureSpecFor(const CollectorOptions& options);
// Hello fields that describe what an actor with these options plays (teacher, task, profile,
// feature size).
void Describe(const CollectorOptions& options, proto::Hello* hello);
// The options' teacher name and server address are well formed (nothing is connected).
Status CheckOptions(const CollectorOptions& options);

struct CollectorCounters {
  uint64_t trials = 0;       // finished trials
  uint64_t transitions = 0;  // tuples written
  uint64_t cycles = 0;       // cycles played
  // Cycles not recorded: the teacher chose no learned action, a parameter was not a number, or
  // a feature fell outside [-1, 1] (HFO's guard; the learner would refuse the whole batch).
  uint64_t skipped = 0;
  // Parameters pulled back into their legal range (world::kParamRanges) before recording.
  uint64_t clamped = 0;
};

// Thread safety: one thread at a time.
class Collector {
 public:
  // Checks the options (teacher name, server address; connects to a server). first_trial_id is
  // the number of the first trial to play (the learner's next_trial_id).
  static Result<std::unique_ptr<Collector>> Create(const CollectorOptions& options,
                                                   uint64_t first_trial_id);
  ~Collector();

  // Plays one cycle, starting trial next_trial_id() first when none is in progress. Adds the
  // cycle's transition to `batch` and, when the trial ended with it, the trial's TrialEnd.
  // kUnavailable when the server is gone.
  Status Step(Batcher& batch);

  // Renumbers the trials from here on. REQUIRES !in_trial().
  void set_next_trial_id(uint64_t trial_id);
  uint64_t next_trial_id() const { return next_trial_id_; }
  bool in_trial() const { return in_trial_; }
  int feature_size() const { return extractor_.size(); }
  const CollectorCounters& counters() const { return counters_; }

 private:
  Collector(const CollectorOptions& options, features::FeatureExtractor extractor,
            uint64_t first_trial_id);
  Status BeginTrial();

  CollectorOptions options_;
  features::FeatureExtractor extractor_;
  proto::Teacher teacher_kind_;
  std::unique_ptr<world::Policy> teacher_;
  std::unique_ptr<world::Policy> keeper_;
  std::unique_ptr<env::Environment> env_;
  std::vector<float> features_;
  uint64_t next_trial_id_;
  uint64_t trial_id_ = 0;  // the trial in progress
  bool in_trial_ = false;
  CollectorCounters counters_;
};

}  // namespace mimic::actor
