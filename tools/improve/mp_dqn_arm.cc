// mimic-improve-demo --algo mp-dqn: MP-DQN (common/improve/mp_dqn.h) at the PA-DDPG run's budget,
// for issue 17's comparison. The same start (demo_parts.h's Begin: the teacher, the BC mimic, or a
// fresh network with --from-scratch), the same pretraining trials (half the teacher's, half the
// mimic's with exploration, on the same streams), the same Monte Carlo pretraining updates, then
// the same number of updates under the same samples-per-insert limit, so the environment steps
// and the updates match. What differs: the mimic network is MP-DQN's parameter network (its
// action head no longer decides: argmax_k Q does), the Q network takes one pass per action, and
// the improving policy explores epsilon-greedily over argmax_k Q with the parameters' noise.
#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

#include "common/core/rng.h"
#include "common/improve/mp_dqn.h"
#include "common/improve/replay.h"
#include "common/net/inference.h"
#include "tools/improve/demo_parts.h"

namespace mimic::improve_demo {
namespace {

// States from the replay on which argmax_k Q is compared with a network's action head and the
// teacher's labels.
constexpr int kAgreementStates = 2000;

int Argmax4(const float* v) {
  int best = 0;
  for (int k = 1; k < improve::kPasses; ++k) {
    if (v[k] > v[best]) best = k;
  }
  return best;
}

// How often the policy's argmax_k Q is the action head's argmax (the mimic's, or the fresh
// network's from scratch) and the teacher's label, on replay states; and which actions it picks.
void ReportAgreement(const char* when, improve::MpDqnPolicy& policy, net::InferenceNet& head,
                     const improve::Replay& replay, uint64_t seed) {
  Rng rng(Rng::DeriveSeed(seed, 12));
  improve::ReplayBatch b;
  replay.Peek(kAgreementStates, rng, &b);
  const int s = replay.state_size();
  std::vector<float> outputs(head.spec().outputs().size());
  int with_head = 0, with_teacher = 0, labelled = 0;
  int q_picks[improve::kPasses] = {}, head_picks[improve::kPasses] = {};
  for (int j = 0; j < b.n; ++j) {
    const float* f = b.states.data() + static_cast<size_t>(j) * s;
    float q[improve::kPasses];
    policy.QValues(f, q);
    const int k = Argmax4(q);
    head.Outputs(f, 1, outputs.data());
    const int h = Argmax4(outputs.data());
    ++q_picks[k];
    ++head_picks[h];
    with_head += k == h ? 1 : 0;
    if (b.teacher_actions[j] != improve::kNoTeacherLabel) {
      ++labelled;
      with_teacher += k == b.teacher_actions[j] ? 1 : 0;
    }
  }
  std::printf(
      "event=q_agreement when=%s states=%d with_action_head=%.4f labelled=%d with_teacher=%.4f "
      "q_picks=%d,%d,%d,%d head_picks=%d,%d,%d,%d\n",
      when, b.n, double(with_head) / b.n, labelled, double(with_teacher) / std::max(1, labelled),
      q_picks[0], q_picks[1], q_picks[2], q_picks[3], head_picks[0], head_picks[1], head_picks[2],
      head_picks[3]);
  std::fflush(stdout);
}

Score EvaluatePolicy(const improve::MpDqn& dqn, const DemoOptions& o) {
  improve::MpDqnPolicy policy(dqn.param_net(), dqn.q());
  return EvaluateDecisions([&](const float* f) { return policy.Act(f); }, o);
}

}  // namespace

int RunMpDqn(const DemoOptions& o) {
  const Clock::time_point start = Clock::now();
  Result<DemoStart> begun = Begin(o);
  if (!begun.ok()) {
    std::fprintf(stderr, "mimic-improve-demo: %s\n", begun.status().message().c_str());
    return 1;
  }
  // The PA-DDPG arm's seeds and rates, so the two arms differ in the algorithm alone.
  improve::MpDqnOptions m;
  m.q_hidden = o.critic_hidden;
  m.q_seed = Rng::DeriveSeed(o.seed, 20);
  m.q_adam.learning_rate = o.critic_lr;
  m.param_adam.learning_rate = o.actor_lr;
  m.q_adam.beta1 = m.param_adam.beta1 = o.beta1;
  m.q_adam.clip_norm = m.param_adam.clip_norm = o.clip_norm;
  m.gamma = o.gamma;
  m.tau = o.tau;
  m.codec.invert_gradients = o.invert_gradients;
  m.param_start = o.actor_start;
  m.margin_weight =
      improve::LinearSchedule{o.from_scratch ? 0.0 : o.q_margin, 0.0, o.bc_decay_updates};
  m.margin = o.margin;
  Result<improve::MpDqn> dqn = improve::MpDqn::Create(begun->actor, m, o.batch);
  if (!dqn.ok()) {
    std::fprintf(stderr, "mimic-improve-demo: %s\n", dqn.status().message().c_str());
    return 1;
  }
  improve::Replay replay(Spec(o).Size(), o.replay_capacity);
  std::printf("event=replay capacity=%zu bytes=%zu\n", replay.capacity(),
              improve::Replay::BytesFor(Spec(o).Size(), replay.capacity()));
  Collector collector(o);
  uint64_t version = 1;
  // The start's own action head: it plays the pretraining's non-teacher trials from the mimic
  // (the same trials as PA-DDPG's pretraining), and is what argmax_k Q is compared with.
  net::InferenceNet head = net::InferenceNet::FromNetwork(begun->actor, {version}, 1);
  Acting head_acting = ActingNetwork(head);
  head_acting.one_hot = true;
  improve::MpDqnPolicy acting(dqn->param_net(), dqn->q());
  const Acting policy_acting{
      acting.layout(), [&acting](const float* f, float* out) { acting.Outputs(f, out); }, true};
  Rng sample_rng(Rng::DeriveSeed(o.seed, 11));
  improve::ReplayBatch batch;

  // Q pretrained on Monte Carlo returns of the teacher's and the mimic's trials; from scratch, on
  // the fresh MP-DQN policy's.
  Clock::time_point t = Clock::now();
  PlayPretrainTrials(o, o.from_scratch ? policy_acting : head_acting, version, &collector, &replay);
  double loss = 0.0;
  for (int u = 0; u < o.pretrain_updates; ++u) {
    replay.Sample(o.batch, sample_rng, &batch);
    loss = dqn->UpdateQ(batch, /*monte_carlo=*/true).q_loss;
  }
  std::printf(
      "event=critic_pretrained trials=%d transitions=%zu updates=%d last_loss=%.5f seconds=%.2f\n",
      o.pretrain_trials, replay.size(), o.pretrain_updates, loss, Seconds(t));
  acting = improve::MpDqnPolicy(dqn->param_net(), dqn->q());
  ReportAgreement("pretrained", acting, head, replay, o.seed);
  // What the start plays once argmax_k Q decides, before any update.
  t = Clock::now();
  PrintScore("mp_dqn_pretrained", EvaluatePolicy(*dqn, o), Seconds(t));

  improve::MpDqnStats stats;
  Improver improver{
      [&] { return policy_acting; }, [&](const improve::ReplayBatch& b) { stats = dqn->Update(b); },
      [&](uint64_t) { acting = improve::MpDqnPolicy(dqn->param_net(), dqn->q()); },
      [&] { return EvaluatePolicy(*dqn, o); },
      [&] {
        char line[512];
        std::snprintf(line, sizeof line,
                      "critic_loss=%.5f mean_q=%.4f critic_grad_norm=%.4g param_grad_norm=%.4g "
                      "param_q=%.4f margin_weight=%.3f margin_loss=%.4f ranked_first=%d "
                      "labelled=%d",
                      stats.q_loss, stats.mean_q, stats.q_grad_norm, stats.param_grad_norm,
                      stats.param_q, stats.margin_weight, stats.margin_loss, stats.ranked_first,
                      stats.labelled);
        return std::string(line);
      }};
  Improve(o, improver, &collector, &replay, &sample_rng, &version);
  improve::MpDqnPolicy final_policy(dqn->param_net(), dqn->q());
  ReportAgreement("improved", final_policy, head, replay, o.seed);
  const Score improved = EvaluatePolicy(*dqn, o);
  PrintScore("teacher", begun->teacher, 0.0);
  PrintScore("bc_mimic", begun->bc, 0.0);
  PrintScore("improved", improved, 0.0);
  std::printf("event=done seconds=%.2f\n", Seconds(start));
  return 0;
}

}  // namespace mimic::improve_demo
