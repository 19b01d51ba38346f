#include "actor/collector.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <utility>

#include "common/env/proto_enums.h"
#include "common/features/profile_proto.h"
#include "common/policies/factory.h"

namespace mimic::actor {
namespace {

// The seed stream of the teacher/mimic draws (Rng::DeriveSeed of the trial's policy seed).
constexpr uint64_t kMixStream = 0xDA66E2;

bool IsLearned(world::ActionType a) { return static_cast<int>(a) < world::kNumLearnedActions; }

bool ParamsFinite(const world::Action& a) {
  return std::all_of(a.params.begin(), a.params.end(), [](double p) { return std::isfinite(p); });
}

env::TaskOptions TaskOptionsOf(const CollectorOptions& options) {
  env::TaskOptions t;
  t.task = options.task;
  t.seed = options.seed;
  t.stream = options.actor_id;
  t.server = options.server;
  t.no_fullstate = options.no_fullstate;
  return t;
}

}  // namespace

Status CheckOptions(const CollectorOptions& options) {
  if (env::TeacherFromName(options.teacher) == proto::TEACHER_UNSPECIFIED) {
    return Status::InvalidArgument("unknown teacher '" + options.teacher +
                                   "' (deterministic, stochastic, stochastic-decisive or helios)");
  }
  if (options.actor_id == env::kEvaluationStream) {
    return Status::InvalidArgument("--actor-id " + std::to_string(options.actor_id) +
                                   " is the evaluators' seed stream; take another id");
  }
  MIMIC_RETURN_IF_ERROR(env::CheckTaskOptions(TaskOptionsOf(options)));
  const RolloutLabelOptions& rollout = options.rollout;
  if (!rollout.shot_y.empty()) {
    if (!options.server.empty()) {
      return Status::InvalidArgument(
          "--rollout-shot-y forks the embedded simulator (a server cannot be forked)");
    }
    if (rollout.samples < 1) {
      return Status::InvalidArgument("--rollout-samples must be at least 1, not " +
                                     std::to_string(rollout.samples));
    }
    if (!(rollout.confidence >= 0.0)) {
      return Status::InvalidArgument("--rollout-confidence must be 0 or more");
    }
    for (double y : rollout.shot_y) {
      if (!(std::abs(y) <= 34.0)) {
        return Status::InvalidArgument("--rollout-shot-y: " + std::to_string(y) +
                                       " is off the goal line (|y| <= 34)");
      }
    }
  }
  if (options.improve.on && !options.server.empty()) {
    // The shaped reward needs who holds the ball (the embedded referee's playerOnBall).
    return Status::InvalidArgument("--improve plays the embedded simulator only (no --server yet)");
  }
  return env::FeatureSpecOf(options.task, options.profile).Validate();
}

Collector::Collector(const CollectorOptions& options, features::FeatureExtractor extractor)
    : options_(options),
      extractor_(std::move(extractor)),
      teacher_kind_(env::TeacherFromName(options.teacher)),
      features_(static_cast<size_t>(extractor_.size())) {}

Collector::~Collector() = default;

Result<std::unique_ptr<Collector>> Collector::Create(const CollectorOptions& options,
                                                     uint64_t first_trial_id) {
  MIMIC_RETURN_IF_ERROR(CheckOptions(options));
  auto extractor =
      features::FeatureExtractor::Create(env::FeatureSpecOf(options.task, options.profile));
  if (!extractor.ok()) return extractor.status();
  std::unique_ptr<Collector> c(new Collector(options, std::move(*extractor)));
  auto environment = env::TaskEnvironment::Create(TaskOptionsOf(options), first_trial_id);
  if (!environment.ok()) return environment.status();
  c->env_ = std::move(*environment);
  if (!options.server.empty()) {
    // One connection for the whole run: the teacher too is seeded once.
    auto teacher = policies::MakeTeacher(
        options.teacher, env::SeedsFor(options.seed, options.actor_id, first_trial_id).policy);
    if (!teacher.ok()) return teacher.status();
    c->teacher_ = std::move(*teacher);
  }
  return c;
}

void Collector::set_next_trial_id(uint64_t trial_id) {
  assert(!in_trial_);
  env_->set_next_trial_id(trial_id);
}

void Collector::SetMimic(MimicMix mix) {
  next_mix_ = std::move(mix);
  mix_pending_ = true;
}

Status Collector::BeginTrial() {
  MIMIC_RETURN_IF_ERROR(env_->Reset());
  if (mix_pending_) {
    mix_ = std::move(next_mix_);
    next_mix_ = MimicMix{};
    mix_pending_ = false;
    if (mix_.policy) SetRolloutBase(mix_.policy.get());
  }
  // Its own stream, so the teacher's draws are the same whatever beta is.
  mix_rng_.Seed(Rng::DeriveSeed(env_->seeds().policy, kMixStream));
  teacher_plays_trial_ = !mix_.policy || mix_rng_.Uniform01() < mix_.beta;
  if (rollout_) rollout_->Reseed(Rng::DeriveSeed(env_->seeds().policy, kRolloutStream));
  if (options_.server.empty()) {
    // A fresh teacher per trial, so trial k depends on k alone.
    auto teacher = policies::MakeTeacher(options_.teacher, env_->seeds().policy);
    if (!teacher.ok()) return teacher.status();
    teacher_ = std::move(*teacher);
  }
  teacher_->BeginTrial();
  in_trial_ = true;
  return Status::Ok();
}

void Collector::SetRolloutBase(world::Policy* base) {
  if (options_.rollout.shot_y.empty()) return;
  if (!rollout_) {
    rollout::Options o;
    o.samples = options_.rollout.samples;
    o.confidence = options_.rollout.confidence;
    rollout_ = std::make_unique<rollout::Improver>(o, base);
  }
  rollout_->set_base(base);
}

world::Action Collector::ImproveLabel(const world::WorldState& state, const world::Action& label) {
  const std::vector<world::Action> shots = rollout::ShotsAtTheGoal(state, options_.rollout.shot_y);
  if (shots.empty()) return label;
  const world::Action improved = rollout_->Improve(*env_, label, shots);
  if (improved.type != label.type || improved.params != label.params) ++counters_.rollout_labels;
  return improved;
}

bool Collector::Recordable(const world::Action& label) {
  const bool ok = IsLearned(label.type) && ParamsFinite(label) && features::AllInRange(features_);
  if (!ok) ++counters_.skipped;
  return ok;
}

void Collector::FillLabel(const world::Action& action, int step, proto::Transition* t) {
  t->mutable_features()->Add(features_.begin(), features_.end());
  t->set_profile(features::ToProto(options_.profile));
  t->set_action(static_cast<proto::ActionType>(static_cast<int>(action.type)));
  for (int i = 0; i < world::kNumParams; ++i) {
    // The teacher's jitter can step just past a range (a turn of -181 degrees); the learner
    // refuses a whole batch for one such value, so the label is clamped as the server would.
    const world::ParamRange r = world::kParamRanges[static_cast<size_t>(i)];
    const double p = action.params[static_cast<size_t>(i)];
    const double clamped = std::clamp(p, r.lo, r.hi);
    if (clamped != p) ++counters_.clamped;
    t->add_params(static_cast<float>(clamped));
  }
  t->set_trial_id(env_->trial_id());
  t->set_step(static_cast<uint32_t>(step));
  t->set_teacher(teacher_kind_);
  t->set_task(env::ToProto(options_.task));
  ++counters_.transitions;
}

Status Collector::EndStep(world::TrialStatus status, Batcher& batch) {
  ++counters_.cycles;
  if (status == world::TrialStatus::kServerDown) {
    in_trial_ = false;
    return env_->last_error().ok() ? Status::Unavailable("server down") : env_->last_error();
  }
  if (status != world::TrialStatus::kInGame) {
    proto::TrialEnd* end = batch.AddTrialEnd();
    end->set_trial_id(env_->trial_id());
    end->set_status(env::ToProto(status));
    end->set_steps(static_cast<uint32_t>(env_->trial_steps()));
    in_trial_ = false;
    ++counters_.trials;
  }
  return Status::Ok();
}

Status Collector::Step(Batcher& batch) {
  if (options_.improve.on) return StepImproving(batch);
  if (!in_trial_) MIMIC_RETURN_IF_ERROR(BeginTrial());
  const world::WorldState& state = env_->State();
  world::Action action = teacher_->Act(state);  // the label, executed or not
  if (mix_.policy && !options_.rollout.shot_y.empty()) action = ImproveLabel(state, action);
  world::Action executed = action;
  bool mimic_acts = false;
  if (mix_.policy) {
    mimic_acts = mix_.per_trial ? !teacher_plays_trial_ : !(mix_rng_.Uniform01() < mix_.beta);
    if (mimic_acts) {
      executed = mix_.policy->Act(state);
      ++counters_.mimic_steps;
    }
  }
  const int step = env_->trial_steps();
  extractor_.Extract(state, features_);
  if (Recordable(action)) {
    proto::Transition* t = batch.AddTransition();
    FillLabel(action, step, t);
    if (mix_.policy) {
      t->set_acting_version(mix_.version);
      t->set_dagger_round(mix_.round);
      if (mimic_acts) t->set_executor(proto::EXECUTOR_MIMIC);
    }
  }
  env_->Act(executed);
  return EndStep(env_->Step(), batch);
}

}  // namespace mimic::actor
