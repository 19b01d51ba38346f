// mimic-improve-demo: the improvement mode's pieces moving together in one process, without the
// daemons (docs/IMPROVEMENT.md, "The in-process demo"). On the embedded empty goal (or, with
// --task keeper, against the keeper) it
//   1. collects a teacher's trials and trains a BC mimic on them (net::Trainer, as the learner),
//   2. plays trials with the mimic plus exploration, the teacher labelling every state, and keeps
//      the transitions (rewards, Monte Carlo returns, the acting snapshot version) in a Replay,
//   3. pretrains the critic on Monte Carlo returns, then runs PA-DDPG updates under a
//      samples-per-insert limit, publishing the actor to the acting copy every K updates,
//   4. evaluates the teacher, the BC mimic and the improved actor on the same held-out trials.
// --from-scratch starts PA-DDPG from a freshly initialised actor instead (no BC term, no teacher
// trials), at the same budget; --probe-batches and --check-states measure whether the critic's
// policy gradient points uphill in the true goal rate and returns (gradient_check.h).
// Every figure it prints is a key=value line. Deterministic for a seed (one thread).
#include <CLI/CLI.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "common/core/rng.h"
#include "common/env/embedded_environment.h"
#include "common/env/task.h"
#include "common/env/task_environment.h"
#include "common/features/feature_extractor.h"
#include "common/improve/exploration.h"
#include "common/improve/pa_ddpg.h"
#include "common/improve/replay.h"
#include "common/improve/reward.h"
#include "common/net/dataset.h"
#include "common/net/inference.h"
#include "common/net/loss.h"
#include "common/net/snapshot.h"
#include "common/net/trainer.h"
#include "common/policies/factory.h"
#include "proto/mimic.pb.h"
#include "tools/improve/gradient_check.h"

namespace mimic {
namespace {

using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point since) {
  return std::chrono::duration<double>(Clock::now() - since).count();
}

struct DemoOptions {
  std::string teacher = "stochastic";
  std::string task = "empty-goal";
  env::Task task_kind = env::Task::kEmptyGoal;
  bool from_scratch = false;
  bool pretrain_teacher = true;  // half the pretraining trials played by the teacher
  uint64_t seed = 1;
  int bc_trials = 100;
  int bc_epochs = 5;
  std::vector<int> hidden = {256, 128, 64};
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

void Count(world::TrialStatus status, int steps, Score* s) {
  ++s->trials;
  switch (status) {
    case world::TrialStatus::kGoal:
      ++s->goals;
      s->goal_steps += steps;
      break;
    case world::TrialStatus::kCapturedByDefense:
      ++s->captured;
      break;
    case world::TrialStatus::kOutOfBounds:
      ++s->out_of_bounds;
      break;
    default:
      ++s->out_of_time;
      break;
  }
}

void PrintScore(const char* who, const Score& s, double seconds) {
  std::printf(
      "event=score policy=%s trials=%d goals=%d goal_rate=%.4f captured=%d out_of_bounds=%d "
      "out_of_time=%d steps_per_goal=%.2f seconds=%.2f\n",
      who, s.trials, s.goals, double(s.goals) / std::max(1, s.trials), s.captured, s.out_of_bounds,
      s.out_of_time, s.steps_per_goal(), seconds);
  std::fflush(stdout);
}

// The task's trials of a stream (an actor's id; the evaluations' by default).
env::TaskOptions TaskOf(const DemoOptions& o, uint64_t stream = env::kEvaluationStream) {
  env::TaskOptions t;
  t.task = o.task_kind;
  t.seed = o.seed;
  t.stream = stream;
  return t;
}

features::FeatureSpec Spec(const DemoOptions& o) {
  return env::FeatureSpecOf(o.task_kind, features::FeatureProfile::kPaper);
}

// The held-out trials (the evaluation stream) played by a network, greedily; the first `trials`
// of them (0: --eval-trials).
Score EvaluateNetwork(const net::Network& network, const DemoOptions& o, int trials = 0) {
  net::InferenceNet net = net::InferenceNet::FromNetwork(network, {}, 1);
  features::FeatureExtractor extractor(Spec(o));
  std::vector<float> f(extractor.size());
  auto env = env::TaskEnvironment::Create(TaskOf(o));
  Score s;
  for (int k = 0; k < (trials > 0 ? trials : o.eval_trials); ++k) {
    if (!(*env)->Reset().ok()) break;
    world::TrialStatus status = world::TrialStatus::kInGame;
    while (status == world::TrialStatus::kInGame) {
      extractor.Extract((*env)->State(), f.data());
      const net::Decision d = net.Act(f.data());
      world::Action a;
      a.type = d.action;
      for (int p = 0; p < net::kNumParams; ++p) {
        a.params[p] = world::ParamBelongsTo(d.action, p) ? double{d.params[p]} : 0.0;
      }
      (*env)->Act(a);
      status = (*env)->Step();
    }
    Count(status, (*env)->trial_steps(), &s);
  }
  return s;
}

Score EvaluateTeacher(const DemoOptions& o) {
  auto env = env::TaskEnvironment::Create(TaskOf(o));
  Score s;
  for (int k = 0; k < o.eval_trials; ++k) {
    if (!(*env)->Reset().ok()) break;
    auto teacher = policies::MakeTeacher(o.teacher, (*env)->seeds().policy);
    world::TrialStatus status = world::TrialStatus::kInGame;
    while (status == world::TrialStatus::kInGame) {
      (*env)->Act((*teacher)->Act((*env)->State()));
      status = (*env)->Step();
    }
    Count(status, (*env)->trial_steps(), &s);
  }
  return s;
}

Result<net::Network> TrainBcMimic(const DemoOptions& o) {
  features::FeatureExtractor extractor(Spec(o));
  std::vector<float> f(extractor.size());
  net::Dataset data(extractor.size(), 1'000'000);
  auto env = env::TaskEnvironment::Create(TaskOf(o, 0));
  if (!env.ok()) return env.status();
  for (int k = 0; k < o.bc_trials; ++k) {
    MIMIC_RETURN_IF_ERROR((*env)->Reset());
    auto teacher = policies::MakeTeacher(o.teacher, (*env)->seeds().policy);
    if (!teacher.ok()) return teacher.status();
    world::TrialStatus status = world::TrialStatus::kInGame;
    while (status == world::TrialStatus::kInGame) {
      extractor.Extract((*env)->State(), f.data());
      const world::Action a = (*teacher)->Act((*env)->State());
      if (static_cast<int>(a.type) < net::kNumActions) {
        float params[net::kNumParams];
        for (int p = 0; p < net::kNumParams; ++p) params[p] = static_cast<float>(a.params[p]);
        MIMIC_RETURN_IF_ERROR(data.Add(f.data(), static_cast<int>(a.type), params));
      }
      (*env)->Act(a);
      status = (*env)->Step();
    }
  }
  net::TrainerOptions t;
  t.network = net::NetworkSpec::Unified(extractor.size(), o.hidden);
  t.network.feature_profile = proto::FEATURE_PROFILE_PAPER;
  t.seed = o.seed;
  t.epochs = o.bc_epochs;
  t.loss.circular_directions = true;
  auto trainer = net::Trainer::Create(t, &data);
  if (!trainer.ok()) return trainer.status();
  for (int e = 0; e < o.bc_epochs; ++e) {
    Result<net::EpochReport> r = (*trainer)->TrainEpoch();
    if (!r.ok()) return r.status();
    std::printf("event=bc_epoch epoch=%u samples=%llu train_accuracy=%.4f heldout_accuracy=%.4f\n",
                r->epoch, static_cast<unsigned long long>(r->dataset_size), r->train.accuracy,
                r->heldout.accuracy);
  }
  proto::WeightSnapshot snapshot;
  (*trainer)->ExportSnapshot(1, 0, &snapshot);
  return net::ReadSnapshot(snapshot);
}

// Plays trials into the replay: with the acting network and exploration, or (teacher_acts) with
// the teacher itself; the teacher labels every state either way.
class Collector {
 public:
  Collector(const DemoOptions& o, improve::RewardKind reward)
      : o_(o),
        reward_(reward),
        extractor_(Spec(o)),
        rng_(Rng::DeriveSeed(o.seed, 10)),
        explore_{improve::LinearSchedule{o.epsilon, o.epsilon_end, o.explore_steps},
                 improve::LinearSchedule{o.sigma, o.sigma_end, o.explore_steps}} {
    Result<std::unique_ptr<env::TaskEnvironment>> env = env::TaskEnvironment::Create(TaskOf(o, 1));
    env_ = std::move(*env);
  }

  // One trial; returns its status.
  world::TrialStatus PlayTrial(net::InferenceNet& acting, uint64_t version, bool teacher_acts,
                               improve::Replay* replay, Score* score) {
    const int s = extractor_.size();
    if (!env_->Reset().ok()) return world::TrialStatus::kServerDown;
    auto teacher = policies::MakeTeacher(o_.teacher, env_->seeds().policy);
    const net::OutputLayout layout = acting.spec().outputs();
    std::vector<float> outputs(layout.size());
    states_.clear();
    steps_.clear();
    std::vector<float> f(s);
    extractor_.Extract(env_->State(), f.data());
    reward_.BeginTrial(f.data());
    world::TrialStatus status = world::TrialStatus::kInGame;
    while (status == world::TrialStatus::kInGame) {
      Step step;
      const world::Action label = (*teacher)->Act(env_->State());
      step.teacher_action = static_cast<int>(label.type) < net::kNumActions
                                ? static_cast<uint8_t>(label.type)
                                : improve::kNoTeacherLabel;
      for (int p = 0; p < net::kNumParams; ++p) {
        step.teacher_params[p] = static_cast<float>(label.params[p]);
      }
      step.teacher_params[world::kKickDirection] =
          net::KickDirectionLabel(step.teacher_params[world::kKickDirection], f.data(), layout);
      world::Action played;
      if (teacher_acts) {
        played = label;
        // The teacher's action as the critic sees an action: a one-hot weight and its parameters.
        std::fill(step.action, step.action + improve::kActionWeights, 0.0f);
        if (step.teacher_action != improve::kNoTeacherLabel)
          step.action[step.teacher_action] = 1.0f;
        for (int p = 0; p < net::kNumParams; ++p) {
          step.action[improve::kActionWeights + p] = improve::NormalizeParam(p, label.params[p]);
        }
      } else {
        acting.Outputs(f.data(), 1, outputs.data());
        const improve::Explored e = improve::Explore(
            outputs.data(), layout, f.data(), improve::CodecOptions{},
            explore_.epsilon.At(acting_steps_), explore_.sigma.At(acting_steps_), rng_);
        ++acting_steps_;
        played = e.action;
        std::copy(e.critic_action, e.critic_action + improve::kCriticActionSize, step.action);
      }
      states_.insert(states_.end(), f.begin(), f.end());
      env_->Act(played);
      status = env_->Step();
      extractor_.Extract(env_->State(), f.data());
      step.reward = static_cast<float>(
          reward_
              .Step(f.data(), status, improve::HolderOf(env_->embedded()->referee().holder_side()))
              .total);
      step.terminal = status != world::TrialStatus::kInGame;
      steps_.push_back(step);
    }
    states_.insert(states_.end(), f.begin(), f.end());  // the last next state
    // Monte Carlo returns, then the trial's transitions into the replay.
    const int n = static_cast<int>(steps_.size());
    std::vector<float> rewards(n), returns(n);
    for (int t = 0; t < n; ++t) rewards[t] = steps_[t].reward;
    improve::MonteCarloReturns(rewards.data(), n, o_.gamma, returns.data());
    for (int t = 0; t < n; ++t) {
      improve::Transition tr;
      tr.state = states_.data() + static_cast<size_t>(t) * s;
      tr.next_state = states_.data() + static_cast<size_t>(t + 1) * s;
      std::copy(steps_[t].action, steps_[t].action + improve::kCriticActionSize, tr.action);
      tr.reward = steps_[t].reward;
      tr.terminal = steps_[t].terminal;
      tr.mc_return = returns[t];
      tr.teacher_action = steps_[t].teacher_action;
      std::copy(steps_[t].teacher_params, steps_[t].teacher_params + net::kNumParams,
                tr.teacher_params);
      tr.policy_version = version;
      replay->Insert(tr);
    }
    env_steps_ += n;
    Count(status, env_->trial_steps(), score);
    return status;
  }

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

// A fresh actor of the mimic's shape (the Trainer's initialisation: Gaussian weights of 0.01,
// zero biases), from its own seed.
Result<net::Network> FreshActor(const DemoOptions& o) {
  net::NetworkSpec spec = net::NetworkSpec::Unified(Spec(o).Size(), o.hidden);
  spec.feature_profile = proto::FEATURE_PROFILE_PAPER;
  Result<net::Network> net = net::Network::Create(spec);
  if (!net.ok()) return net.status();
  Rng rng(Rng::DeriveSeed(o.seed, 30));
  net->InitGaussian(net::TrainerOptions{}.init_stddev, rng);
  return net;
}

int Run(const DemoOptions& o) {
  Result<improve::RewardKind> reward = improve::ParseRewardKind(o.reward);
  if (!reward.ok()) {
    std::fprintf(stderr, "mimic-improve-demo: %s\n", reward.status().message().c_str());
    return 2;
  }
  const Clock::time_point start = Clock::now();
  Clock::time_point t = Clock::now();
  const Score teacher = EvaluateTeacher(o);
  PrintScore("teacher", teacher, Seconds(t));

  t = Clock::now();
  Result<net::Network> mimic = TrainBcMimic(o);
  if (!mimic.ok()) {
    std::fprintf(stderr, "mimic-improve-demo: %s\n", mimic.status().message().c_str());
    return 1;
  }
  std::printf("event=bc_trained seconds=%.2f\n", Seconds(t));
  t = Clock::now();
  const Score bc = EvaluateNetwork(*mimic, o);
  PrintScore("bc_mimic", bc, Seconds(t));
  if (o.from_scratch) {
    mimic = FreshActor(o);
    if (!mimic.ok()) {
      std::fprintf(stderr, "mimic-improve-demo: %s\n", mimic.status().message().c_str());
      return 1;
    }
    const Score fresh = EvaluateNetwork(*mimic, o);
    PrintScore("fresh_actor", fresh, 0.0);
  }

  improve::PaDdpgOptions p;
  p.critic_hidden = o.critic_hidden;
  p.critic_seed = Rng::DeriveSeed(o.seed, 20);
  p.critic_adam.learning_rate = o.critic_lr;
  p.actor_adam.learning_rate = o.actor_lr;
  p.critic_adam.beta1 = p.actor_adam.beta1 = o.beta1;
  p.critic_adam.clip_norm = p.actor_adam.clip_norm = o.clip_norm;
  p.twin_critics = o.twin_critics;
  p.target_noise = o.target_noise;
  p.target_noise_clip = o.target_noise_clip;
  p.noise_seed = Rng::DeriveSeed(o.seed, 21);
  p.actor_every = o.actor_every;
  p.actor_start = o.actor_start;
  p.normalize_q = o.normalize_q;
  p.q_to_weights = o.q_through != "params";
  p.q_to_params = o.q_through != "weights";
  p.q_filter = o.q_filter;
  p.gamma = o.gamma;
  p.tau = o.tau;
  p.mc_mix = o.mc_mix;
  p.q_weight = o.q_weight;
  p.codec.invert_gradients = o.invert_gradients;
  p.bc_weight =
      improve::LinearSchedule{o.from_scratch ? 0.0 : o.bc_weight, 0.0, o.bc_decay_updates};
  p.bc_loss.circular_directions = true;
  Result<improve::PaDdpg> ddpg = improve::PaDdpg::Create(*mimic, p, o.batch);
  if (!ddpg.ok()) {
    std::fprintf(stderr, "mimic-improve-demo: %s\n", ddpg.status().message().c_str());
    return 1;
  }
  improve::Replay replay(Spec(o).Size(), o.replay_capacity);
  std::printf("event=replay capacity=%zu bytes=%zu\n", replay.capacity(),
              improve::Replay::BytesFor(Spec(o).Size(), replay.capacity()));
  Collector collector(o, *reward);
  uint64_t version = 1;
  net::InferenceNet acting = net::InferenceNet::FromNetwork(ddpg->actor(), {version}, 1);
  Rng sample_rng(Rng::DeriveSeed(o.seed, 11));
  improve::ReplayBatch batch;

  // Critic pretraining on the teacher's and the mimic's trials (Monte Carlo returns); from
  // scratch, on the fresh actor's alone.
  t = Clock::now();
  Score pretrain_play;
  for (int k = 0; k < o.pretrain_trials; ++k) {
    const bool teacher_acts = o.pretrain_teacher && !o.from_scratch && k % 2 == 0;
    collector.PlayTrial(acting, version, teacher_acts, &replay, &pretrain_play);
  }
  double loss = 0.0;
  for (int u = 0; u < o.pretrain_updates; ++u) {
    replay.Sample(o.batch, sample_rng, &batch);
    loss = ddpg->UpdateCritic(batch, /*monte_carlo=*/true).critic_loss;
  }
  std::printf(
      "event=critic_pretrained trials=%d transitions=%zu updates=%d last_loss=%.5f seconds=%.2f\n",
      o.pretrain_trials, replay.size(), o.pretrain_updates, loss, Seconds(t));
  improve_demo::ProbeOptions probe{o.probe_batches, o.batch,       o.probe_trials,
                                   o.seed,          o.probe_steps, o.probe_sign_steps};
  const improve_demo::Evaluate evaluate = [&](const net::Network& n) {
    const Score s = EvaluateNetwork(n, o, o.probe_trials);
    return improve_demo::Rate{double(s.goals) / std::max(1, s.trials), s.steps_per_goal()};
  };
  const improve_demo::CheckOptions check{o.check_states, o.check_delta, *reward, o.gamma,
                                         o.teacher};
  if (o.probe_batches > 0) ProbeGradient("pretrained", *ddpg, replay, probe, evaluate);
  CheckCriticGradient("pretrained", *ddpg, TaskOf(o), Spec(o), check);

  // PA-DDPG.
  t = Clock::now();
  Score played;
  int64_t updates = 0;
  double update_seconds = 0.0;
  double lag_sum = 0.0;
  uint64_t lag_max = 0;
  improve::UpdateStats stats;
  while (updates < o.updates) {
    collector.PlayTrial(acting, version, false, &replay, &played);
    while (updates < o.updates && replay.CanSample(o.batch, o.samples_per_insert)) {
      replay.Sample(o.batch, sample_rng, &batch);
      const improve::PolicyLag lag = improve::LagOf(batch, version);
      lag_sum += lag.mean;
      lag_max = std::max(lag_max, lag.max);
      const Clock::time_point u0 = Clock::now();
      stats = ddpg->Update(batch);
      update_seconds += Seconds(u0);
      ++updates;
      if (updates % o.publish_every == 0) {
        acting = net::InferenceNet::FromNetwork(ddpg->actor(), {++version}, 1);
      }
      if (updates % o.eval_every == 0 || updates == o.updates) {
        const Clock::time_point e0 = Clock::now();
        const Score s = EvaluateNetwork(ddpg->actor(), o);
        std::printf(
            "event=improve updates=%lld env_steps=%lld version=%llu epsilon=%.4f sigma=%.4f "
            "critic_loss=%.5f mean_q=%.4f critic_grad_norm=%.4g actor_grad_norm=%.4g q_scale=%.4g "
            "actor_q=%.4f bc_weight=%.3f bc_loss=%.4f bc_kept=%d samples_per_insert=%.3f "
            "lag_mean=%.2f "
            "lag_max=%llu played_goal_rate=%.4f eval_goal_rate=%.4f eval_steps_per_goal=%.2f "
            "updates_per_second=%.1f eval_seconds=%.2f\n",
            static_cast<long long>(updates), static_cast<long long>(collector.env_steps()),
            static_cast<unsigned long long>(version), collector.epsilon(), collector.sigma(),
            stats.critic_loss, stats.mean_q, stats.critic_grad_norm, stats.actor_grad_norm,
            stats.q_scale, stats.actor_q, stats.bc_weight, stats.bc_loss, stats.bc_kept,
            replay.samples_per_insert(), lag_sum / updates,
            static_cast<unsigned long long>(lag_max),
            double(played.goals) / std::max(1, played.trials), double(s.goals) / s.trials,
            s.steps_per_goal(), updates / update_seconds, Seconds(e0));
        std::fflush(stdout);
      }
    }
  }
  std::printf("event=improved updates=%lld seconds=%.2f update_seconds=%.2f\n",
              static_cast<long long>(updates), Seconds(t), update_seconds);
  if (o.probe_batches > 0) ProbeGradient("improved", *ddpg, replay, probe, evaluate);
  CheckCriticGradient("improved", *ddpg, TaskOf(o), Spec(o), check);
  const Score improved = EvaluateNetwork(ddpg->actor(), o);
  PrintScore("teacher", teacher, 0.0);
  PrintScore("bc_mimic", bc, 0.0);
  PrintScore("improved", improved, 0.0);
  std::printf("event=done seconds=%.2f\n", Seconds(start));
  return 0;
}

}  // namespace
}  // namespace mimic

int main(int argc, char** argv) {
  mimic::DemoOptions o;
  CLI::App app{
      "mimic-improve-demo: PA-DDPG from a BC mimic on the embedded empty goal or keeper task, "
      "in one process (docs/IMPROVEMENT.md)"};
  app.add_option("--teacher", o.teacher, "deterministic | stochastic | helios")
      ->capture_default_str();
  app.add_option("--seed", o.seed)->capture_default_str();
  app.add_option("--task", o.task, "empty-goal | keeper")->capture_default_str();
  app.add_flag("--from-scratch", o.from_scratch,
               "PA-DDPG from a fresh actor: no BC term, no teacher trials");
  app.add_option("--bc-trials", o.bc_trials, "teacher trials the BC mimic learns from")
      ->capture_default_str();
  app.add_option("--bc-epochs", o.bc_epochs)->capture_default_str();
  app.add_option("--hidden", o.hidden, "the mimic's hidden sizes")
      ->delimiter(',')
      ->capture_default_str();
  app.add_option("--critic-hidden", o.critic_hidden)->delimiter(',')->capture_default_str();
  app.add_option("--eval-trials", o.eval_trials, "held-out trials per evaluation")
      ->capture_default_str();
  app.add_option("--pretrain-trials", o.pretrain_trials, "half teacher, half mimic")
      ->capture_default_str();
  app.add_flag("!--no-pretrain-teacher", o.pretrain_teacher,
               "every pretraining trial played by the mimic (with exploration)");
  app.add_option("--pretrain-updates", o.pretrain_updates,
                 "critic-only updates on Monte Carlo returns")
      ->capture_default_str();
  app.add_option("--updates", o.updates, "PA-DDPG updates")->capture_default_str();
  app.add_option("--batch", o.batch)->capture_default_str();
  app.add_option("--samples-per-insert", o.samples_per_insert)->capture_default_str();
  app.add_option("--publish-every", o.publish_every, "updates between acting versions")
      ->capture_default_str();
  app.add_option("--eval-every", o.eval_every)->capture_default_str();
  app.add_option("--replay", o.replay_capacity, "transitions held")->capture_default_str();
  app.add_option("--reward", o.reward, "shaped | sparse")->capture_default_str();
  app.add_option("--epsilon", o.epsilon)->capture_default_str();
  app.add_option("--epsilon-end", o.epsilon_end)->capture_default_str();
  app.add_option("--sigma", o.sigma, "parameter noise, a fraction of the half range")
      ->capture_default_str();
  app.add_option("--sigma-end", o.sigma_end)->capture_default_str();
  app.add_option("--explore-steps", o.explore_steps)->capture_default_str();
  app.add_option("--actor-lr", o.actor_lr)->capture_default_str();
  app.add_option("--critic-lr", o.critic_lr)->capture_default_str();
  app.add_option("--gamma", o.gamma)->capture_default_str();
  app.add_option("--tau", o.tau)->capture_default_str();
  app.add_option("--mc-mix", o.mc_mix)->capture_default_str();
  app.add_option("--bc-weight", o.bc_weight, "behaviour cloning's weight at the start")
      ->capture_default_str();
  app.add_option("--q-weight", o.q_weight,
                 "weight of -Q in the actor's loss (0: behaviour cloning alone)")
      ->capture_default_str();
  app.add_option("--bc-decay-updates", o.bc_decay_updates, "updates until it reaches 0")
      ->capture_default_str();
  app.add_flag("!--no-invert-gradients", o.invert_gradients);
  app.add_option("--beta1", o.beta1, "Adam's, both optimizers (dqn-hfo: 0.95)")
      ->capture_default_str();
  app.add_option("--clip-norm", o.clip_norm,
                 "both gradients' L2 norm clipped to this (0: none; dqn-hfo: 10)")
      ->capture_default_str();
  app.add_flag("--twin-critics", o.twin_critics, "TD3's clipped double Q");
  app.add_option("--target-noise", o.target_noise, "TD3's target smoothing sigma (0: none)")
      ->capture_default_str();
  app.add_option("--target-noise-clip", o.target_noise_clip)->capture_default_str();
  app.add_option("--actor-every", o.actor_every, "TD3's delayed policy updates")
      ->capture_default_str();
  app.add_option("--actor-start", o.actor_start, "updates with the actor frozen first")
      ->capture_default_str();
  app.add_flag("--normalize-q", o.normalize_q,
               "TD3+BC: the Q term's weight over the batch's mean |Q|");
  app.add_flag("--q-filter", o.q_filter, "the BC term only where Q prefers the teacher's action");
  app.add_option("--q-through", o.q_through,
                 "the action inputs the Q term's gradient flows through: both | params | weights")
      ->check(CLI::IsMember({"both", "params", "weights"}))
      ->capture_default_str();
  app.add_option("--probe-batches", o.probe_batches,
                 "replay batches for the gradient probe (0: no probe)")
      ->capture_default_str();
  app.add_option("--probe-trials", o.probe_trials)->capture_default_str();
  app.add_option("--check-states", o.check_states,
                 "states where dQ/dx is checked against finite-difference returns (0: none)")
      ->capture_default_str();
  app.add_option("--check-delta", o.check_delta, "the check's step, normalised units")
      ->capture_default_str();
  app.add_option("--probe-steps", o.probe_steps, "relative L2 step sizes eta")
      ->delimiter(',')
      ->capture_default_str();
  app.add_option("--probe-sign-steps", o.probe_sign_steps, "per-weight steps along the sign")
      ->delimiter(',')
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  mimic::Result<mimic::env::Task> task = mimic::env::ParseTask(o.task);
  if (!task.ok()) {
    std::fprintf(stderr, "mimic-improve-demo: %s\n", task.status().message().c_str());
    return 2;
  }
  o.task_kind = *task;
  if (o.eval_trials < 1 || o.batch < 1 || o.publish_every < 1 || o.eval_every < 1 ||
      o.replay_capacity < 1) {
    std::fprintf(stderr,
                 "mimic-improve-demo: --eval-trials, --batch, --publish-every, "
                 "--eval-every and --replay must be >= 1\n");
    return 2;
  }
  return mimic::Run(o);
}
