#include "tools/improve/demo_parts.h"

#include <algorithm>
#include <cstdio>

#include "common/env/embedded_environment.h"
#include "common/net/dataset.h"
#include "common/net/loss.h"
#include "common/net/snapshot.h"
#include "common/net/trainer.h"
#include "common/policies/factory.h"
#include "proto/mimic.pb.h"

namespace mimic::improve_demo {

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
env::TaskOptions TaskOf(const DemoOptions& o, uint64_t stream) {
  env::TaskOptions t;
  t.task = o.task_kind;
  t.seed = o.seed;
  t.stream = stream;
  return t;
}

features::FeatureSpec Spec(const DemoOptions& o) {
  return env::FeatureSpecOf(o.task_kind, features::FeatureProfile::kPaper);
}

Score EvaluateDecisions(const Decider& decide, const DemoOptions& o, int trials) {
  features::FeatureExtractor extractor(Spec(o));
  std::vector<float> f(extractor.size());
  auto env = env::TaskEnvironment::Create(TaskOf(o));
  Score s;
  for (int k = 0; k < (trials > 0 ? trials : o.eval_trials); ++k) {
    if (!(*env)->Reset().ok()) break;
    world::TrialStatus status = world::TrialStatus::kInGame;
    while (status == world::TrialStatus::kInGame) {
      extractor.Extract((*env)->State(), f.data());
      const net::Decision d = decide(f.data());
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

Score EvaluateNetwork(const net::Network& network, const DemoOptions& o, int trials) {
  net::InferenceNet net = net::InferenceNet::FromNetwork(network, {}, 1);
  return EvaluateDecisions([&](const float* f) { return net.Act(f); }, o, trials);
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
  t.network = MimicSpec(o);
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

Result<DemoStart> Begin(const DemoOptions& o) {
  Clock::time_point t = Clock::now();
  const Score teacher = EvaluateTeacher(o);
  PrintScore("teacher", teacher, Seconds(t));
  t = Clock::now();
  Result<net::Network> mimic = TrainBcMimic(o);
  if (!mimic.ok()) return mimic.status();
  std::printf("event=bc_trained seconds=%.2f\n", Seconds(t));
  t = Clock::now();
  const Score bc = EvaluateNetwork(*mimic, o);
  PrintScore("bc_mimic", bc, Seconds(t));
  if (o.from_scratch) {
    mimic = FreshActor(o);
    if (!mimic.ok()) return mimic.status();
    const Score fresh = EvaluateNetwork(*mimic, o);
    PrintScore("fresh_actor", fresh, 0.0);
  }
  return DemoStart{teacher, bc, std::move(*mimic)};
}

Acting ActingNetwork(net::InferenceNet& network) {
  return Acting{network.spec().outputs(),
                [&network](const float* f, float* out) { network.Outputs(f, 1, out); }, false};
}

Collector::Collector(const DemoOptions& o)
    : o_(o),
      reward_(o.reward_kind),
      extractor_(Spec(o)),
      rng_(Rng::DeriveSeed(o.seed, 10)),
      explore_{improve::LinearSchedule{o.epsilon, o.epsilon_end, o.explore_steps},
               improve::LinearSchedule{o.sigma, o.sigma_end, o.explore_steps}} {
  Result<std::unique_ptr<env::TaskEnvironment>> env = env::TaskEnvironment::Create(TaskOf(o, 1));
  env_ = std::move(*env);
}

world::TrialStatus Collector::PlayTrial(const Acting& acting, uint64_t version, bool teacher_acts,
                                        improve::Replay* replay, Score* score) {
  const int s = extractor_.size();
  if (!env_->Reset().ok()) return world::TrialStatus::kServerDown;
  auto teacher = policies::MakeTeacher(o_.teacher, env_->seeds().policy);
  const net::OutputLayout layout = acting.layout;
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
      if (step.teacher_action != improve::kNoTeacherLabel) step.action[step.teacher_action] = 1.0f;
      for (int p = 0; p < net::kNumParams; ++p) {
        step.action[improve::kActionWeights + p] = improve::NormalizeParam(p, label.params[p]);
      }
    } else {
      acting.outputs(f.data(), outputs.data());
      const improve::Explored e = improve::Explore(
          outputs.data(), layout, f.data(), improve::CodecOptions{},
          explore_.epsilon.At(acting_steps_), explore_.sigma.At(acting_steps_), rng_);
      ++acting_steps_;
      played = e.action;
      std::copy(e.critic_action, e.critic_action + improve::kCriticActionSize, step.action);
      if (acting.one_hot) {
        std::fill(step.action, step.action + improve::kActionWeights, 0.0f);
        step.action[static_cast<int>(e.action.type)] = 1.0f;
      }
    }
    states_.insert(states_.end(), f.begin(), f.end());
    env_->Act(played);
    status = env_->Step();
    extractor_.Extract(env_->State(), f.data());
    step.reward = static_cast<float>(
        reward_.Step(f.data(), status, improve::HolderOf(env_->embedded()->referee().holder_side()))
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

void PlayPretrainTrials(const DemoOptions& o, const Acting& acting, uint64_t version,
                        Collector* collector, improve::Replay* replay) {
  Score played;
  for (int k = 0; k < o.pretrain_trials; ++k) {
    const bool teacher_acts = o.pretrain_teacher && !o.from_scratch && k % 2 == 0;
    collector->PlayTrial(acting, version, teacher_acts, replay, &played);
  }
}

void Improve(const DemoOptions& o, Improver& improver, Collector* collector,
             improve::Replay* replay, Rng* sample_rng, uint64_t* version) {
  const Clock::time_point t = Clock::now();
  Score played;
  int64_t updates = 0;
  double update_seconds = 0.0;
  double lag_sum = 0.0;
  uint64_t lag_max = 0;
  improve::ReplayBatch batch;
  while (updates < o.updates) {
    collector->PlayTrial(improver.acting(), *version, false, replay, &played);
    while (updates < o.updates && replay->CanSample(o.batch, o.samples_per_insert)) {
      replay->Sample(o.batch, *sample_rng, &batch);
      const improve::PolicyLag lag = improve::LagOf(batch, *version);
      lag_sum += lag.mean;
      lag_max = std::max(lag_max, lag.max);
      const Clock::time_point u0 = Clock::now();
      improver.update(batch);
      update_seconds += Seconds(u0);
      ++updates;
      if (updates % o.publish_every == 0) improver.publish(++*version);
      if (updates % o.eval_every == 0 || updates == o.updates) {
        const Clock::time_point e0 = Clock::now();
        const Score s = improver.evaluate();
        std::printf(
            "event=improve updates=%lld env_steps=%lld version=%llu epsilon=%.4f sigma=%.4f "
            "%s samples_per_insert=%.3f lag_mean=%.2f lag_max=%llu played_goal_rate=%.4f "
            "eval_goal_rate=%.4f eval_steps_per_goal=%.2f updates_per_second=%.1f "
            "eval_seconds=%.2f\n",
            static_cast<long long>(updates), static_cast<long long>(collector->env_steps()),
            static_cast<unsigned long long>(*version), collector->epsilon(), collector->sigma(),
            improver.stats().c_str(), replay->samples_per_insert(), lag_sum / updates,
            static_cast<unsigned long long>(lag_max),
            double(played.goals) / std::max(1, played.trials), double(s.goals) / s.trials,
            s.steps_per_goal(), updates / update_seconds, Seconds(e0));
        std::fflush(stdout);
      }
    }
  }
  std::printf("event=improved updates=%lld seconds=%.2f update_seconds=%.2f\n",
              static_cast<long long>(updates), Seconds(t), update_seconds);
}

net::NetworkSpec MimicSpec(const DemoOptions& o) {
  net::NetworkSpec spec = net::NetworkSpec::Unified(Spec(o).Size(), o.hidden);
  spec.kind = o.network_kind;
  spec.feature_profile = proto::FEATURE_PROFILE_PAPER;
  spec.kick_direction_bins = o.kick_direction_bins;
  spec.kick_power_bins = o.kick_power_bins;
  spec.kick_direction_frame = o.frame;
  return spec;
}

Result<net::Network> FreshActor(const DemoOptions& o) {
  Result<net::Network> net = net::Network::Create(MimicSpec(o));
  if (!net.ok()) return net.status();
  Rng rng(Rng::DeriveSeed(o.seed, 30));
  net->InitGaussian(net::TrainerOptions{}.init_stddev, rng);
  return net;
}
}  // namespace mimic::improve_demo
