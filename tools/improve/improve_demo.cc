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
// --algo mp-dqn runs MP-DQN instead at the same budget (mp_dqn_arm.cc; the pieces both share are
// in demo_parts.h). Every figure it prints is a key=value line. Deterministic for a seed (one
// thread).
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

#include "common/core/rng.h"
#include "common/improve/exploration.h"
#include "common/improve/pa_ddpg.h"
#include "common/improve/replay.h"
#include "common/improve/reward.h"
#include "common/net/inference.h"
#include "tools/improve/demo_parts.h"
#include "tools/improve/gradient_check.h"

namespace mimic {
namespace {

using namespace improve_demo;  // NOLINT: the demo's own pieces

int Run(const DemoOptions& o) {
  const Clock::time_point start = Clock::now();
  Result<DemoStart> begun = Begin(o);
  if (!begun.ok()) {
    std::fprintf(stderr, "mimic-improve-demo: %s\n", begun.status().message().c_str());
    return 1;
  }
  const Score& teacher = begun->teacher;
  const Score& bc = begun->bc;
  const net::Network* mimic = &begun->actor;
  Clock::time_point t;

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
  p.bin_q_weight = o.bin_q_weight;
  p.bin_q_margin = o.bin_q_margin;
  p.bin_q_top_k = o.bin_q_top_k;
  p.bin_q_stats = o.bin_q_stats;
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
  Collector collector(o);
  uint64_t version = 1;
  net::InferenceNet acting = net::InferenceNet::FromNetwork(ddpg->actor(), {version}, 1);
  Rng sample_rng(Rng::DeriveSeed(o.seed, 11));
  improve::ReplayBatch batch;

  // Critic pretraining on the teacher's and the mimic's trials (Monte Carlo returns); from
  // scratch, on the fresh actor's alone.
  t = Clock::now();
  PlayPretrainTrials(o, ActingNetwork(acting), version, &collector, &replay);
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
  const improve_demo::CheckOptions check{o.check_states, o.check_delta, o.reward_kind, o.gamma,
                                         o.teacher};
  if (o.probe_batches > 0) ProbeGradient("pretrained", *ddpg, replay, probe, evaluate);
  CheckCriticGradient("pretrained", *ddpg, TaskOf(o), Spec(o), check);

  // PA-DDPG. The critic-chosen bins' counts are summed between log lines (a batch holds few
  // kicks); the rate is over the kicks scored.
  improve::UpdateStats stats;
  improve::BinQCounts bins;
  Improver improver{
      [&] { return ActingNetwork(acting); },
      [&](const improve::ReplayBatch& b) {
        stats = ddpg->Update(b);
        bins.Add(stats);
      },
      [&](uint64_t v) { acting = net::InferenceNet::FromNetwork(ddpg->actor(), {v}, 1); },
      [&] { return EvaluateNetwork(ddpg->actor(), o); },
      [&] {
        char line[512];
        std::snprintf(line, sizeof line,
                      "critic_loss=%.5f mean_q=%.4f critic_grad_norm=%.4g actor_grad_norm=%.4g "
                      "q_scale=%.4g actor_q=%.4f bc_weight=%.3f bc_loss=%.4f bc_kept=%d",
                      stats.critic_loss, stats.mean_q, stats.critic_grad_norm,
                      stats.actor_grad_norm, stats.q_scale, stats.actor_q, stats.bc_weight,
                      stats.bc_loss, stats.bc_kept);
        std::string out(line);
        if (o.bin_q_weight > 0.0f || o.bin_q_stats) {
          const double k = static_cast<double>(std::max<int64_t>(1, bins.kicks));
          std::snprintf(line, sizeof line,
                        " bin_q_kicks=%lld bin_q_differ_rate=%.4f bin_q_applied_rate=%.4f "
                        "bin_q_gain=%.5f power_q_differ_rate=%.4f power_q_applied_rate=%.4f "
                        "power_q_gain=%.5f",
                        static_cast<long long>(bins.kicks), bins.differs / k, bins.applied / k,
                        bins.gain / k, bins.power_differs / k, bins.power_applied / k,
                        bins.power_gain / k);
          out += line;
          bins = {};
        }
        return out;
      }};
  Improve(o, improver, &collector, &replay, &sample_rng, &version);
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
  mimic::improve_demo::DemoOptions o;
  CLI::App app{
      "mimic-improve-demo: PA-DDPG from a BC mimic on the embedded empty goal or keeper task, "
      "in one process (docs/IMPROVEMENT.md)"};
  app.add_option("--teacher", o.teacher, "deterministic | stochastic | helios")
      ->capture_default_str();
  app.add_option("--seed", o.seed)->capture_default_str();
  app.add_option("--task", o.task, "empty-goal | keeper")->capture_default_str();
  app.add_option("--algo", o.algo,
                 "pa-ddpg: the mimic as PA-DDPG's actor; mp-dqn: its parameters as MP-DQN's "
                 "parameter network, argmax_k Q the discrete choice (mp_dqn.h)")
      ->check(CLI::IsMember({"pa-ddpg", "mp-dqn"}))
      ->capture_default_str();
  app.add_flag("--from-scratch", o.from_scratch,
               "PA-DDPG from a fresh actor: no BC term, no teacher trials");
  app.add_option("--bc-trials", o.bc_trials, "teacher trials the BC mimic learns from")
      ->capture_default_str();
  app.add_option("--bc-epochs", o.bc_epochs)->capture_default_str();
  app.add_option("--hidden", o.hidden, "the mimic's hidden sizes")
      ->delimiter(',')
      ->capture_default_str();
  app.add_option("--network", o.network, "the mimic's: unified | separated | kick-tower")
      ->capture_default_str();
  app.add_option("--kick-direction-bins", o.kick_direction_bins,
                 "the mimic's kick direction as this many bins (0: regressed)")
      ->capture_default_str();
  app.add_option("--kick-power-bins", o.kick_power_bins,
                 "the mimic's kick power as this many bins (0: regressed)")
      ->capture_default_str();
  app.add_option("--kick-direction-frame", o.kick_direction_frame, "body | goal")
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
  app.add_option("--q-margin", o.q_margin,
                 "mp-dqn: DQfD's margin term toward the teacher's action, its weight at the start "
                 "(decays as the BC term; 0: none)")
      ->capture_default_str();
  app.add_option("--margin", o.margin, "mp-dqn: DQfD's margin l")->capture_default_str();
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
  app.add_option("--bin-q-weight", o.bin_q_weight,
                 "the CE toward the critic's best kick bins on the mimic's kicks (0: off)")
      ->capture_default_str();
  app.add_option("--bin-q-margin", o.bin_q_margin,
                 "that CE only where Q(best bin) - Q(mimic's bin) exceeds this")
      ->capture_default_str();
  app.add_option("--bin-q-top-k", o.bin_q_top_k,
                 "the critic's best bin among the mimic's k most likely bins only (0: all)")
      ->capture_default_str();
  app.add_flag("--bin-q-stats", o.bin_q_stats,
               "score the kick bins and log how often the critic's best differs, at any weight");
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
  mimic::Result<mimic::improve::RewardKind> reward = mimic::improve::ParseRewardKind(o.reward);
  if (!reward.ok()) {
    std::fprintf(stderr, "mimic-improve-demo: %s\n", reward.status().message().c_str());
    return 2;
  }
  o.reward_kind = *reward;
  mimic::Result<mimic::net::NetworkKind> kind = mimic::net::ParseNetworkKind(o.network);
  mimic::Result<mimic::net::KickDirectionFrame> frame =
      mimic::net::ParseKickDirectionFrame(o.kick_direction_frame);
  if (!kind.ok() || !frame.ok()) {
    std::fprintf(stderr, "mimic-improve-demo: %s\n",
                 (!kind.ok() ? kind.status() : frame.status()).message().c_str());
    return 2;
  }
  o.network_kind = *kind;
  o.frame = *frame;
  if (!(o.bin_q_weight >= 0.0f) || !(o.bin_q_margin >= 0.0f) || o.bin_q_top_k < 0) {
    std::fprintf(stderr,
                 "mimic-improve-demo: --bin-q-weight, --bin-q-margin and --bin-q-top-k must be "
                 ">= 0\n");
    return 2;
  }
  if (o.algo == "mp-dqn" && (o.kick_direction_bins > 0 || o.kick_power_bins > 0)) {
    std::fprintf(stderr, "mimic-improve-demo: --algo mp-dqn takes no kick bins\n");
    return 2;
  }
  if (o.eval_trials < 1 || o.batch < 1 || o.publish_every < 1 || o.eval_every < 1 ||
      o.replay_capacity < 1) {
    std::fprintf(stderr,
                 "mimic-improve-demo: --eval-trials, --batch, --publish-every, "
                 "--eval-every and --replay must be >= 1\n");
    return 2;
  }
  if (o.algo == "mp-dqn") return mimic::improve_demo::RunMpDqn(o);
  return mimic::Run(o);
}
