// The collection loop of mimic-actor: an environment, a teacher and the feature extractor turn
// each cycle the teacher plays into one Transition (state features, action, six parameters), and
// each finished trial into a TrialEnd.
//
// Trials are numbered 0, 1, 2, ... per actor id and seeded as env/task.h says, with the actor id
// as the stream: a restarted actor that goes on from the learner's next_trial_id plays exactly
// the trials a never-stopped one would have (embedded; against a server the connection lives
// across trials, see env/task_environment.h). The teacher is made afresh for every trial from
// the trial's policy seed (once, from the first trial's, against a server).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "actor/batcher.h"
#include "common/core/rng.h"
#include "common/core/status.h"
#include "common/env/task_environment.h"
#include "common/features/feature_extractor.h"
#include "common/improve/exploration.h"
#include "common/improve/reward.h"
#include "common/net/inference.h"
#include "common/policies/mimic_policy.h"
#include "common/rollout/rollout.h"
#include "common/world/policy.h"
#include "proto/mimic.pb.h"

namespace mimic::actor {

// Improvement mode (docs/IMPROVEMENT.md, "The daemons' improvement mode"): the newest snapshot
// of the improving policy acts, with improve::Exploration around its decisions, the teacher
// labels every state, and each recorded step carries a PlayedStep (proto/mimic.proto): the played
// action, parameters and critic weights, the reward and whether the trial ended with it.
// Exploration's schedules run over the trial id (so a restarted actor goes on where it was);
// its draws come from a generator seeded per trial from the trial's policy seed. Trials below
// teacher_trials, and every trial before the first snapshot arrives, are played by the teacher
// (executor teacher, one-hot weights, acting_version 0).
struct ImproveCollectOptions {
  bool on = false;
  improve::RewardKind reward = improve::RewardKind::kShaped;
  improve::LinearSchedule epsilon{0.05, 0.01, 2000};  // by trial id
  improve::LinearSchedule sigma{0.02, 0.005, 2000};
  uint64_t teacher_trials = 0;
};

// Labels improved by rollouts (common/rollout, docs/IMPROVEMENT.md "Policy improvement by
// rollouts"), in DAgger (the round's mimic plays the rollouts) and improvement mode (the acting
// network, without exploration): once such a network is in, at every kickable state the
// teacher's label is compared with full-power shots at these points of the goal line, each played
// out in forks of the embedded simulator, and a shot that beats the teacher's action by
// `confidence` standard errors over `samples` futures is the label. Empty shot_y: the teacher's
// labels.
struct RolloutLabelOptions {
  std::vector<double> shot_y;
  int samples = 8;
  double confidence = 1.0;
};

struct CollectorOptions {
  env::Task task = env::Task::kEmptyGoal;
  std::string teacher = "stochastic";  // "deterministic" | "stochastic" | "helios"
  features::FeatureProfile profile = features::FeatureProfile::kPaper;
  uint64_t seed = 1;
  uint64_t actor_id = 1;
  std::string server;  // "host:port" of mimic-server or rcssserver; empty: the embedded simulator
  // The teacher (and the keeper) observe from see and sense_body through a world model, as HFO's
  // agents do by default, instead of fullstate (env::TaskOptions::no_fullstate).
  bool no_fullstate = false;
  ImproveCollectOptions improve;
  RolloutLabelOptions rollout;
};

// The options' teacher name, actor id and server address are well formed (nothing is connected).
Status CheckOptions(const CollectorOptions& options);

// DAgger: a mimic that plays beside the teacher. Each step the teacher's action is executed with
// probability beta (per step, or once per trial with per_trial), the mimic's otherwise; the label
// recorded is the teacher's either way. The draws come from a generator seeded per trial from the
// trial's policy seed, so a trial with a given snapshot and beta plays the same every time.
struct MimicMix {
  std::unique_ptr<policies::MimicPolicy> policy;
  uint64_t version = 0;  // the snapshot's
  uint32_t round = 0;    // the snapshot's DAgger round
  double beta = 1.0;     // in [0, 1]
  bool per_trial = false;
};

struct CollectorCounters {
  uint64_t trials = 0;       // finished trials
  uint64_t transitions = 0;  // tuples written
  uint64_t cycles = 0;       // cycles played
  // Cycles not recorded: the teacher chose no learned action, a parameter was not a number, or
  // a feature fell outside [-1, 1] (HFO's guard; the learner would refuse the whole batch).
  uint64_t skipped = 0;
  // Parameters pulled back into their legal range (world::kParamRanges) before recording.
  uint64_t clamped = 0;
  uint64_t mimic_steps = 0;  // cycles whose executed action was the mimic's
  uint64_t explored_actions = 0;  // improvement: steps whose discrete action epsilon replaced
  uint64_t rollout_labels = 0;    // labels a shot replaced (RolloutLabelOptions)
};

// Improvement: the network that acts (a snapshot's) and its version.
struct ActingNet {
  std::shared_ptr<net::InferenceNet> net;
  uint64_t version = 0;
};

// The seed stream of the rollouts' draws (Rng::DeriveSeed of the trial's policy seed).
inline constexpr uint64_t kRolloutStream = 0x4011007;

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

  // Plays with this mimic from the next trial on (DAgger); a mix without a policy plays the
  // teacher alone again.
  void SetMimic(MimicMix mix);
  const MimicMix& mimic() const { return mix_; }
  // Improvement: acts with this network from the next trial on.
  void SetActing(ActingNet acting);
  // The version acting in the trial in progress (0: the teacher), and the exploration it uses.
  uint64_t acting_version() const { return acting_.version; }
  double epsilon() const;
  double sigma() const;

  // Renumbers the trials from here on. REQUIRES !in_trial().
  void set_next_trial_id(uint64_t trial_id);
  uint64_t next_trial_id() const { return env_->next_trial_id(); }
  bool in_trial() const { return in_trial_; }
  int feature_size() const { return extractor_.size(); }
  const CollectorCounters& counters() const { return counters_; }

 private:
  Collector(const CollectorOptions& options, features::FeatureExtractor extractor);
  Status BeginTrial();
  // Improvement's Step (improving.cc).
  Status StepImproving(Batcher& batch);
  // The teacher's label and the trial's bookkeeping into t (not the played step).
  void FillLabel(const world::Action& label, int step, proto::Transition* t);
  // Whether the label and the features are recordable (counts a skipped cycle otherwise).
  bool Recordable(const world::Action& label);
  // A finished trial's TrialEnd (or kUnavailable when the server went down).
  Status EndStep(world::TrialStatus status, Batcher& batch);

  CollectorOptions options_;
  features::FeatureExtractor extractor_;
  proto::Teacher teacher_kind_;
  std::unique_ptr<world::Policy> teacher_;
  std::unique_ptr<env::TaskEnvironment> env_;
  std::vector<float> features_;
  bool in_trial_ = false;
  CollectorCounters counters_;
  MimicMix mix_, next_mix_;
  bool mix_pending_ = false;
  Rng mix_rng_;
  bool teacher_plays_trial_ = true;  // per_trial's draw for the trial in progress
  // Improvement.
  ActingNet acting_, next_acting_;
  bool acting_pending_ = false;
  improve::Reward reward_{improve::RewardKind::kShaped};
  // RolloutLabelOptions: the network the rollouts play (improvement: a copy of the acting one;
  // DAgger: the mix's), the improver, and the label it makes of the teacher's.
  std::unique_ptr<policies::MimicPolicy> rollout_base_;
  std::unique_ptr<rollout::Improver> rollout_;
  void SetRolloutBase(world::Policy* base);
  world::Action ImproveLabel(const world::WorldState& state, const world::Action& label);
  Rng explore_rng_;
  std::vector<float> outputs_, next_features_;
};

}  // namespace mimic::actor
