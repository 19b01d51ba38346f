// The in-process demo's shared pieces (tools/improve/improve_demo.cc runs PA-DDPG with them,
// mp_dqn_arm.cc MP-DQN): the options, scores, the teacher's and a network's evaluation on the
// held-out trials, the BC mimic, the collector that plays trials into the replay, a fresh actor.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "common/core/rng.h"
#include "common/env/task.h"
#include "common/env/task_environment.h"
#include "common/features/feature_extractor.h"
#include "common/improve/exploration.h"
#include "common/improve/replay.h"
#include "common/improve/reward.h"
#include "common/net/inference.h"
#include "common/net/network.h"

namespace mimic::improve_demo {

using Clock = std::chrono::steady_clock;

inline double Seconds(Clock::time_point since) {
  return std::chrono::duration<double>(Clock::now() - since).count();
}

struct DemoOptions {
  std::string teacher = "stochastic";
  std::string algo = "pa-ddpg";  // pa-ddpg | mp-dqn
  std::string task = "empty-goal";
  env::Task task_kind = env::Task::kEmptyGoal;
  bool from_scratch = false;
  bool pretrain_teacher = true;  // half the pretraining trials played by the teacher
  uint64_t seed = 1;
  int bc_trials = 100;
  int bc_epochs = 5;
  std::vector<int> hidden = {256, 128, 64};
  // The mimic's network (net/spec.h): its kind and kick bins; the flags are parsed into the kinds.
  std::string network = "unified";
  net::NetworkKind network_kind = net::NetworkKind::kUnified;
  int kick_direction_bins = 0;
  int kick_power_bins = 0;
  std::string kick_direction_frame = "body";
  net::KickDirectionFrame frame = net::KickDirectionFrame::kBody;
  std::vector<int> critic_hidden = {256, 128, 64};
  int eval_trials = 200;
  int pretrain_trials = 50;
  int pretrain_updates = 2000;
  int64_t updates = 20000;
  int batch = 32;
  double samples_per_insert = 8.0;
  int publish_every = 100;
  int eval_every = 5000;
  size_t replay_capacity = improve::Replay::kDefaultCapacity;
  std::string reward = "shaped";
  improve::RewardKind reward_kind = improve::RewardKind::kShaped;  // parsed from `reward`
  double epsilon = 0.05, epsilon_end = 0.01;
  double sigma = 0.02, sigma_end = 0.005;
  uint64_t explore_steps = 200'000;
  float actor_lr = 1e-5f;
  float critic_lr = 1e-3f;
  float gamma = 0.99f;
  float tau = 0.001f;
  float mc_mix = 0.0f;
  double bc_weight = 1.0;
  float q_weight = 1.0f;
  // MP-DQN's counterpart of the BC term: DQfD's margin toward the teacher's action (mp_dqn.h),
  // its weight from q_margin to 0 over bc_decay_updates, at full weight in the pretraining.
  double q_margin = 0.0;
  float margin = 0.8f;
  uint64_t bc_decay_updates = 20000;
  bool invert_gradients = true;
  // Stability (pa_ddpg.h, adam.h); the defaults change nothing.
  float beta1 = 0.9f;
  float clip_norm = 0.0f;
  bool twin_critics = false;
  float target_noise = 0.0f;
  float target_noise_clip = 0.5f;
  int actor_every = 1;
  uint64_t actor_start = 0;
  bool normalize_q = false;
  std::string q_through = "both";
  bool q_filter = false;  // both | params | weights
  // Critic-chosen kick bins (pa_ddpg.h); 0: off. bin_q_stats: counted even at weight 0.
  float bin_q_weight = 0.0f;
  float bin_q_margin = 0.0f;
  int bin_q_top_k = 0;
  bool bin_q_stats = false;
  // The gradient probe (0 batches: none).
  int probe_batches = 0;
  int probe_trials = 500;
  std::vector<double> probe_steps = {0.001, 0.003};
  std::vector<double> probe_sign_steps = {1e-4, 3e-4};
  int check_states = 0;  // the critic's gradient against finite-difference returns
  double check_delta = 0.05;
};

struct Score {
  int trials = 0;
  int goals = 0;
  int captured = 0;
  int out_of_bounds = 0;
  int out_of_time = 0;
  int64_t goal_steps = 0;
  double steps_per_goal() const { return goals > 0 ? double(goal_steps) / goals : 0.0; }
};

void Count(world::TrialStatus status, int steps, Score* s);
void PrintScore(const char* who, const Score& s, double seconds);

// The task's trials of a stream (an actor's id; the evaluations' by default).
env::TaskOptions TaskOf(const DemoOptions& o, uint64_t stream = env::kEvaluationStream);
features::FeatureSpec Spec(const DemoOptions& o);

// The held-out trials (the evaluation stream) played by `decide`, greedily; the first `trials`
// of them (0: --eval-trials).
using Decider = std::function<net::Decision(const float* features)>;
Score EvaluateDecisions(const Decider& decide, const DemoOptions& o, int trials = 0);
// The same with a network's own decisions (net::InferenceNet::Act).
Score EvaluateNetwork(const net::Network& network, const DemoOptions& o, int trials = 0);
Score EvaluateTeacher(const DemoOptions& o);
Result<net::Network> TrainBcMimic(const DemoOptions& o);

// Where both algorithms start: the teacher and the BC mimic scored on the held-out trials, and
// the network to improve (the BC mimic, or with --from-scratch a fresh actor, also scored).
struct DemoStart {
  Score teacher;
  Score bc;
  net::Network actor;
};
Result<DemoStart> Begin(const DemoOptions& o);

// What acts in a collected trial: the outputs Explore reads for a state (the mimic's own, or
// MP-DQN's with the Q values as the logits: mp_dqn.h's MpDqnPolicy::Outputs) and their layout.
struct Acting {
  net::OutputLayout layout;
  std::function<void(const float* features, float* outputs)> outputs;
  // Store the executed action's weights one-hot (MP-DQN's Q reads only which action was played)
  // instead of the explored softmax.
  bool one_hot = false;
};
// A network acting with its own outputs (PA-DDPG's actor, the mimic).
Acting ActingNetwork(net::InferenceNet& network);

// Plays trials into the replay: with the acting network and exploration, or (teacher_acts) with
// the teacher itself; the teacher labels every state either way.
class Collector {
 public:
  explicit Collector(const DemoOptions& o);

  // One trial; returns its status.
  world::TrialStatus PlayTrial(const Acting& acting, uint64_t version, bool teacher_acts,
                               improve::Replay* replay, Score* score);

  int64_t env_steps() const { return env_steps_; }
  // The exploration the next acting step uses.
  double epsilon() const { return explore_.epsilon.At(acting_steps_); }
  double sigma() const { return explore_.sigma.At(acting_steps_); }

 private:
  struct Step {
    float action[improve::kCriticActionSize];
    float reward = 0.0f;
    bool terminal = false;
    uint8_t teacher_action = improve::kNoTeacherLabel;
    float teacher_params[net::kNumParams] = {};
  };
  const DemoOptions& o_;
  improve::Reward reward_;
  features::FeatureExtractor extractor_;
  Rng rng_;
  improve::ExplorationOptions explore_;
  std::unique_ptr<env::TaskEnvironment> env_;
  std::vector<float> states_;
  std::vector<Step> steps_;
  uint64_t acting_steps_ = 0;
  int64_t env_steps_ = 0;
};

// The critic's pretraining trials (--pretrain-trials): every other one the teacher's (unless
// --no-pretrain-teacher or --from-scratch), the rest played by `acting` with exploration.
void PlayPretrainTrials(const DemoOptions& o, const Acting& acting, uint64_t version,
                        Collector* collector, improve::Replay* replay);

// What the improvement loop asks of an algorithm (PA-DDPG's, MP-DQN's).
struct Improver {
  std::function<Acting()> acting;  // what plays the next trial: the published version
  std::function<void(const improve::ReplayBatch&)> update;
  std::function<void(uint64_t version)> publish;  // the acting copy becomes the learner's
  std::function<Score()> evaluate;                // the learner's policy on the held-out trials
  std::function<std::string()> stats;  // the last update's figures, "key=value ..." for the log
};
// The loop both share: one explored trial with the acting version, then updates while the
// samples-per-insert limit allows (--updates in all), a new acting version every
// --publish-every updates and an evaluation line every --eval-every; prints event=improve lines
// and event=improved at the end. *version is the acting version, advanced by the loop.
void Improve(const DemoOptions& o, Improver& improver, Collector* collector,
             improve::Replay* replay, Rng* sample_rng, uint64_t* version);

// The mimic's network spec: --network, --hidden, the kick bins and frame, the paper's features.
net::NetworkSpec MimicSpec(const DemoOptions& o);

// A fresh actor of the mimic's shape (the Trainer's initialisation: Gaussian weights of 0.01,
// zero biases), from its own seed.
Result<net::Network> FreshActor(const DemoOptions& o);

// MP-DQN's run (mp_dqn_arm.cc): --algo mp-dqn.
int RunMpDqn(const DemoOptions& o);

}  // namespace mimic::improve_demo
