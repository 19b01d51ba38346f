#include "actor/collector.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <utility>

#include "common/core/rng.h"
#include "common/env/embedded_environment.h"
#include "common/env/rcss_environment.h"
#include "common/policies/factory.h"

namespace mimic::actor {
namespace {

// Stream ids under one trial's seed, one per consumer of randomness.
enum SeedStream : uint64_t { kPlacement = 1, kSimulator = 2, kTeacher = 3, kKeeper = 4 };

bool IsLearned(world::ActionType a) { return static_cast<int>(a) < world::kNumLearnedActions; }

bool ParamsFinite(const world::Action& a) {
  return std::all_of(a.params.begin(), a.params.end(), [](double p) { return std::isfinite(p); });
}

}  // namespace

TrialSeeds SeedsFor(uint64_t seed, uint64_t actor_id, uint64_t trial_id) {
  const uint64_t trial = Rng::DeriveSeed(Rng::DeriveSeed(seed, actor_id), trial_id);
  return {Rng::DeriveSeed(trial, kPlacement), Rng::DeriveSeed(trial, kSimulator),
          Rng::DeriveSeed(trial, kTeacher), Rng::DeriveSeed(trial, kKeeper)};
}

proto::Task ToProto(env::Task task) {
  return task == env::Task::kKeeper ? proto::TASK_KEEPER : proto::TASK_EMPTY_GOAL;
}

proto::FeatureProfile ToProto(features::FeatureProfile profile) {
  return profile == features::FeatureProfile::kCurrent ? proto::FEATURE_PROFILE_CURRENT
                                                       : proto::FEATURE_PROFILE_PAPER;
}

proto::TrialStatus ToProto(world::TrialStatus status) {
  // The wire enum is numbered as world::TrialStatus (both follow HFO's codes).
  return static_cast<proto::TrialStatus>(static_cast<int>(status));
}

proto::Teacher TeacherFromName(std::string_view name) {
  if (name == "deterministic") return proto::TEACHER_DETERMINISTIC;
  if (name == "stochastic") return proto::TEACHER_STOCHASTIC;
  return proto::TEACHER_UNSPECIFIED;
}

features::FeatureSpec FeatureSpecFor(const CollectorOptions& options) {
  features::FeatureSpec spec;
  spec.profile = options.profile;
  spec.num_opponents = options.task == env::Task::kKeeper ? 1 : 0;
  return spec;
}

void Describe(const CollectorOptions& options, proto::Hello* hello) {
  hello->set_teacher(TeacherFromName(options.teacher));
  hello->set_task(ToProto(options.task));
  hello->set_profile(ToProto(options.profile));
  hello->set_feature_size(static_cast<uint32_t>(FeatureSpecFor(options).Size()));
}

Status CheckOptions(const CollectorOptions& options) {
  if (TeacherFromName(options.teacher) == proto::TEACHER_UNSPECIFIED) {
    return Status::InvalidArgument("unknown teacher '" + options.teacher +
                                   "' (deterministic or stochastic)");
  }
  if (!options.server.empty()) {
    env::RcssOptions rcss;
    MIMIC_RETURN_IF_ERROR(env::ParseServerAddress(options.server, &rcss));
  }
  return FeatureSpecFor(options).Validate();
}

Collector::Collector(const CollectorOptions& options, features::FeatureExtractor extractor,
                     uint64_t first_trial_id)
    : options_(options),
      extractor_(std::move(extractor)),
      teacher_kind_(TeacherFromName(options.teacher)),
      features_(static_cast<size_t>(extractor_.size())),
      next_trial_id_(first_trial_id) {}

Collector::~Collector() = default;

Result<std::unique_ptr<Collector>> Collector::Create(const CollectorOptions& options,
                                                     uint64_t first_trial_id) {
  MIMIC_RETURN_IF_ERROR(CheckOptions(options));
  auto extractor = features::FeatureExtractor::Create(FeatureSpecFor(options));
  if (!extractor.ok()) return extractor.status();
  std::unique_ptr<Collector> c(new Collector(options, std::move(*extractor), first_trial_id));
  if (!options.server.empty()) {
    // One connection for the whole run: seed the policies and placements once.
    env::RcssOptions rcss;
    rcss.task = options.task;
    MIMIC_RETURN_IF_ERROR(env::ParseServerAddress(options.server, &rcss));
    const TrialSeeds seeds = SeedsFor(options.seed, options.actor_id, first_trial_id);
    rcss.trial.seed = seeds.placement;
    auto teacher = policies::MakeTeacher(options.teacher, seeds.teacher);
    if (!teacher.ok()) return teacher.status();
    c->teacher_ = std::move(*teacher);
    if (options.task == env::Task::kKeeper) c->keeper_ = policies::MakeKeeper(seeds.keeper);
    auto environment = env::RcssEnvironment::Create(rcss, c->keeper_.get());
    if (!environment.ok()) return environment.status();
    c->env_ = std::move(*environment);
  }
  return c;
}

void Collector::set_next_trial_id(uint64_t trial_id) {
  assert(!in_trial_);
  next_trial_id_ = trial_id;
}

Status Collector::BeginTrial() {
  trial_id_ = next_trial_id_++;
  if (options_.server.empty()) {
    // A fresh simulator and fresh policies per trial, so trial k depends on k alone.
    const TrialSeeds seeds = SeedsFor(options_.seed, options_.actor_id, trial_id_);
    auto teacher = policies::MakeTeacher(options_.teacher, seeds.teacher);
    if (!teacher.ok()) return teacher.status();
    teacher_ = std::move(*teacher);
    if (options_.task == env::Task::kKeeper) keeper_ = policies::MakeKeeper(seeds.keeper);
    env::EmbeddedOptions embedded;
    embedded.task = options_.task;
    embedded.trial.seed = seeds.placement;
    embedded.sim_seed = seeds.simulator;
    env_ = std::make_unique<env::EmbeddedEnvironment>(embedded, keeper_.get());
  }
  MIMIC_RETURN_IF_ERROR(env_->Reset());
  teacher_->BeginTrial();
  in_trial_ = true;
  return Status::Ok();
}

Status Collector::Step(Batcher& batch) {
  if (!in_trial_) MIMIC_RETURN_IF_ERROR(BeginTrial());
  const world::WorldState& state = env_->State();
  const world::Action action = teacher_->Act(state);
  const int step = env_->trial_steps();
  bool recorded = false;
  if (IsLearned(action.type) && ParamsFinite(action)) {
    extractor_.Extract(state, features_);
    if (features::AllInRange(features_)) {
      proto::Transition* t = batch.AddTransition();
      t->mutable_features()->Add(features_.begin(), features_.end());
      t->set_profile(ToProto(options_.profile));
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
      t->set_trial_id(trial_id_);
      t->set_step(static_cast<uint32_t>(step));
      t->set_teacher(teacher_kind_);
      t->set_task(ToProto(options_.task));
      recorded = true;
      ++counters_.transitions;
    }
  }
  if (!recorded) ++counters_.skipped;
  env_->Act(action);
  const world::TrialStatus status = env_->Step();
  ++counters_.cycles;
  if (status == world::TrialStatus::kServerDown) {
    in_trial_ = false;
    return env_->last_error().ok() ? Status::Unavailable("server down") : env_->last_error();
  }
  if (status != world::TrialStatus::kInGame) {
    proto::TrialEnd* end = batch.AddTrialEnd();
    end->set_trial_id(trial_id_);
    end->set_status(ToProto(status));
    end->set_steps(static_cast<uint32_t>(env_->trial_steps()));
    in_trial_ = false;
    ++counters_.trials;
  }
  return Status::Ok();
}

}  // namespace mimic::actor
