// mimic-rollout-check: how a policy improved by rollouts (improve/rollout.h) plays the held-out
// trials, beside the mimic and the teacher on the same trials. At every step the base action
// (the mimic's, or with --play teacher-rollout the teacher's) is compared with the candidates
// (perturbations, the mimic's other actions, shots at the goal), each played out by the mimic in
// forks of the simulator; the best is played. What imitating such a policy could at most reach.
// --verify N scores every switched decision again on N fresh futures: the true gain of the
// switch, against the selection's own optimism. Prints key=value lines every 10 trials.
#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <memory>

#include "common/env/task_environment.h"
#include "common/policies/factory.h"
#include "common/policies/mimic_policy.h"
#include "common/rollout/rollout.h"
#include "tools/improve/demo_parts.h"

namespace mimic {
namespace {

struct CheckOptions {
  std::string mimic;
  std::string task = "empty-goal";
  std::string teacher = "stochastic";
  std::string play = "rollout";  // mimic | teacher | rollout | teacher-rollout
  uint64_t seed = 1001;          // the held-out trials of improve.sh --seed 1
  int trials = 100;
  bool other_actions = false;
  std::vector<double> shot_y;  // empty: no shots
  double shot_power = 100.0;
  int verify = 0;
  rollout::Options rollout;
};

// The outcome counts (the demo's Score), and the verified switches.
struct Tally {
  improve_demo::Score score;
  int64_t verified = 0;
  double verified_gain = 0.0;
};

int Run(const CheckOptions& o) {
  auto task = env::ParseTask(o.task);
  if (!task.ok()) {
    std::fprintf(stderr, "mimic-rollout-check: --task: %s\n", task.status().message().c_str());
    return 2;
  }
  auto loaded = policies::LoadMimicPolicy(o.mimic);
  if (!loaded.ok()) {
    std::fprintf(stderr, "mimic-rollout-check: --mimic: %s\n", loaded.status().message().c_str());
    return 2;
  }
  auto* mimic = static_cast<policies::MimicPolicy*>(loaded->get());
  env::TaskOptions task_options;
  task_options.task = *task;
  task_options.seed = o.seed;
  auto env = env::TaskEnvironment::Create(task_options);
  if (!env.ok()) return 2;
  const bool teacher_acts = o.play == "teacher" || o.play == "teacher-rollout";
  const bool improve = o.play == "rollout" || o.play == "teacher-rollout";
  rollout::Improver improver(o.rollout, mimic);
  Tally t;
  const auto start = std::chrono::steady_clock::now();
  for (int k = 0; k < o.trials; ++k) {
    if (!(*env)->Reset().ok()) return 1;
    std::unique_ptr<world::Policy> teacher;
    if (teacher_acts) {
      auto made = policies::MakeTeacher(o.teacher, (*env)->seeds().policy);
      if (!made.ok()) {
        std::fprintf(stderr, "mimic-rollout-check: --teacher: %s\n",
                     made.status().message().c_str());
        return 2;
      }
      teacher = std::move(*made);
      teacher->BeginTrial();
    }
    world::TrialStatus status = world::TrialStatus::kInGame;
    while (status == world::TrialStatus::kInGame) {
      const world::WorldState& state = (*env)->State();
      world::Action action = mimic->Act(state);
      std::vector<world::Action> alternatives;
      if (o.other_actions) {
        alternatives = rollout::OtherActions(action.type, mimic->last_decision().params);
      }
      if (teacher) action = teacher->Act(state);
      if (improve) {
        for (const world::Action& shot : rollout::ShotsAtTheGoal(state, o.shot_y, o.shot_power)) {
          alternatives.push_back(shot);
        }
        const world::Action chosen = improver.Improve(**env, action, alternatives);
        if (o.verify > 0 && (chosen.type != action.type || chosen.params != action.params)) {
          const uint64_t fresh = 0x5eed0000u + static_cast<uint64_t>(t.verified);
          t.verified_gain += improver.Value(**env, chosen, o.verify, fresh) -
                             improver.Value(**env, action, o.verify, fresh);
          ++t.verified;
        }
        action = chosen;
      }
      (*env)->Act(action);
      status = (*env)->Step();
    }
    improve_demo::Count(status, (*env)->trial_steps(), &t.score);
    const improve_demo::Score& sc = t.score;
    if (sc.trials % 10 == 0 || sc.trials == o.trials) {
      const rollout::Stats& s = improver.stats();
      const double compared = s.compared > 0 ? static_cast<double>(s.compared) : 1.0;
      std::printf(
          "play=%s trials=%d goal_pct=%.2f captured=%d out_of_bounds=%d out_of_time=%d "
          "steps_per_goal=%.2f decisions=%ld compared=%ld changed=%ld alternative=%ld "
          "base_value=%.4f best_value=%.4f verified=%ld verified_gain=%.5f rollout_steps=%ld "
          "seconds=%.1f\n",
          o.play.c_str(), sc.trials, 100.0 * sc.goals / sc.trials, sc.captured, sc.out_of_bounds,
          sc.out_of_time, sc.steps_per_goal(), static_cast<long>(s.decisions),
          static_cast<long>(s.compared), static_cast<long>(s.changed),
          static_cast<long>(s.alternative), s.base_value_sum / compared,
          s.best_value_sum / compared, static_cast<long>(t.verified),
          t.verified > 0 ? t.verified_gain / static_cast<double>(t.verified) : 0.0,
          static_cast<long>(s.rollout_steps),
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
      std::fflush(stdout);
    }
  }
  return 0;
}

}  // namespace
}  // namespace mimic

int main(int argc, char** argv) {
  mimic::CheckOptions o;
  CLI::App app{
      "mimic-rollout-check: a policy improved by rollouts in forks of the simulator, on "
      "the held-out trials (docs/IMPROVEMENT.md)"};
  app.add_option("--mimic", o.mimic, "the base policy's snapshot file (it plays the rollouts)")
      ->required();
  app.add_option("--task", o.task, "empty-goal or keeper")->capture_default_str();
  app.add_option("--play", o.play,
                 "mimic | teacher | rollout (improving the mimic's action) | teacher-rollout "
                 "(improving the teacher's)")
      ->check(CLI::IsMember({"mimic", "teacher", "rollout", "teacher-rollout"}))
      ->capture_default_str();
  app.add_option("--teacher", o.teacher, "the teacher of --play teacher*")->capture_default_str();
  app.add_option("--seed", o.seed, "the trials' seed (improve.sh's held-out: its --seed + 1000)")
      ->capture_default_str();
  app.add_option("--trials", o.trials)->check(CLI::Range(1, 1000000))->capture_default_str();
  app.add_option("--perturbations", o.rollout.perturbations,
                 "candidates drawn around the base action")
      ->check(CLI::Range(0, 1000000))
      ->capture_default_str();
  app.add_option("--power-sigma", o.rollout.power_sigma)->capture_default_str();
  app.add_option("--direction-sigma", o.rollout.direction_sigma)->capture_default_str();
  app.add_flag("--other-actions", o.other_actions,
               "the mimic's other discrete actions, with its parameters, as candidates");
  app.add_option("--shot-y", o.shot_y,
                 "when kickable, shots at these points of the goal line (metres) as candidates");
  app.add_option("--shot-power", o.shot_power)
      ->check(CLI::Range(0.0, 100.0))
      ->capture_default_str();
  app.add_option("--samples", o.rollout.samples, "rollouts per candidate")
      ->check(CLI::Range(1, 1000000))
      ->capture_default_str();
  app.add_option("--confidence", o.rollout.confidence,
                 "standard errors a candidate must beat the base action by")
      ->check(CLI::Range(0, 1000000))
      ->capture_default_str();
  app.add_option("--rollout-seed", o.rollout.seed)->capture_default_str();
  app.add_option("--verify", o.verify, "score each switch again on this many fresh futures")
      ->check(CLI::Range(0, 1000000))
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  return mimic::Run(o);
}
