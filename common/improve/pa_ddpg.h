// PA-DDPG (Hausknecht & Stone 2016, "Deep Reinforcement Learning in Parameterized Action Space")
// over the mimic network: the actor is the mimic network itself (4 logits, 6 parameters, any
// kick bins), the critic a Q(s, a, x) MLP (critic.h). One update on a replay batch:
//
//   critic   y_j = r_j + gamma (1 - terminal_j) Q'(s'_j, mu'(s'_j))      (target networks)
//            y_j <- mc_mix R_j + (1 - mc_mix) y_j   with R_j the trial's Monte Carlo return
//                                                   (PA-DDPG's mixed target; 0: plain DDPG)
//            L_Q = 1/(2N) sum_j (Q(s_j, a_j) - y_j)^2, one Adam step
//   actor    L_mu = -w_Q/N sum_j Q(s_j, enc(mu(s_j)))  (enc: action_codec.h, inverting gradients;
//                                                       w_Q = q_weight, 1)
//                   + lambda_t L_dual(mu(s_j); teacher labels)  (the mimic's own dual loss, over
//                   the batch's labelled samples, its weight lambda_t on a schedule: behaviour
//                   cloning toward the teacher that decays)
//            dL_mu/d(outputs) flows through the critic to its action inputs, through the codec
//            to the network's outputs, then net::Backward to its weights; one Adam step
//   targets  theta' <- tau theta + (1 - tau) theta' for the critic and the actor
//
// Stability options, all off by default (the update above, bit for bit):
//   Adam's clip_norm and beta1 (adam.h; dqn-hfo's were 10 and 0.95)
//   twin_critics     TD3's clipped double Q (Fujimoto et al. 2018): a second critic Q_2 trained
//                    on the same targets, y_j = r_j + gamma (1 - terminal_j) min_i Q'_i(s'_j, .);
//                    the actor climbs Q_1
//   target_noise     TD3's target policy smoothing: N(0, sigma^2) clipped to +-c on the target
//                    action's six normalised parameters, then clamped to [-1, 1]
//   actor_every      TD3's delayed policy updates: Update() steps the actor every d-th call
//   actor_start      a critic warm-up with the actor frozen: Update() leaves the actor alone for
//                    its first K calls (TD targets from the frozen mimic)
//   q_to_weights, q_to_params   which of the action's inputs the Q term's gradient flows through
//                    (both: PA-DDPG; the parameters alone leave the discrete choices to the BC
//                    term, as P-DQN's actor, which outputs only parameters); q_to_param, per
//                    parameter slot (world::Param), narrows q_to_params to some of the six (e.g.
//                    the kick's alone, the dash left to the BC term)
//   q_filter         Nair et al. 2018's Q-filter: a labelled sample's BC term counts only where
//                    the critic prefers the teacher's action, Q(s, teacher) > Q(s, enc(mu(s)))
//                    (the teacher's action encoded as a teacher-played step: one-hot weights and
//                    its parameters; still divided by all the labelled samples), so the actor may
//                    leave the teacher where the critic says it does better
//   normalize_q      TD3+BC (Fujimoto & Gu 2021): w_Q = q_weight / mean_j |Q(s_j, enc(mu(s_j)))|
//                    (the mean held constant), so q_weight is their alpha and the Q term's size
//                    against the BC term does not depend on the reward's scale
//   sil_weight       self-imitation (Oh et al. 2018) on the replay's own trials: each sample
//                    whose Monte Carlo return R_j beats the critic's value of the current policy
//                    there, A_j = R_j - Q(s_j, enc(mu(s_j))) > 0, adds
//                        sil_weight/N min(A_j, sil_clip) L_dual(mu(s_j); a_j, x_j)
//                    with a_j the action played (the argmax of the stored weights, exploration's
//                    replacement included: exploration.h) and x_j its parameters as played (the
//                    kick direction back in the network's frame): the actor imitates what was
//                    played where it paid better than the critic expects of the policy, the
//                    teacher's trials and the explored ones alike, instead of following dQ/dx,
//                    which the data's little action variety leaves to extrapolation
// The soft target updates run on every Update() call whichever of these is on.
//
// Critic-chosen kick bins (bin_q_weight; off by default): the codec gives a binned kick's bin
// logits no gradient (the bin is a discrete choice), so the Q term can move a kick within its bin
// but never change the bin. With bin_q_weight w > 0, on each sample where the mimic's action is
// Kick, the critic scores every direction bin b, Q(s, enc(mu(s)) with the direction decoded from
// b and b's own residual), takes b_Q = argmax_b Q (the lowest on ties), and where
// Q(b_Q) - Q(b*) > bin_q_margin (b* the mimic's bin) the actor's loss gains
//            w/N CE(direction-bin logits, b_Q)
// and the same over the power bins (the direction the mimic's own). N is the batch size, as the
// Q term's 1/N. Only kicks: on other samples the bin is never played and the critic has not seen
// the states' kicks. bin_q_top_k = k > 0 takes b_Q among the mimic's k most likely bins only.

//
// Pretraining the critic before the policy moves: UpdateCritic(batch, /*monte_carlo=*/true)
// regresses Q on the batch's Monte Carlo returns (the issue's "critic pretrained on the teacher's
// and the mimic's trials"), the actor untouched; the target critics are set to the critics after
// each such step, so the TD updates that follow bootstrap from the pretrained values.
//
// Everything is deterministic: the same options, networks and batches give the same bits.
// Thread safety: one thread.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "common/core/status.h"
#include "common/improve/action_codec.h"
#include "common/improve/adam.h"
#include "common/improve/critic.h"
#include "common/improve/exploration.h"
#include "common/improve/replay.h"
#include "common/net/loss.h"
#include "common/net/network.h"

namespace mimic::improve {

struct PaDdpgOptions {
  // The critic's hidden layers; its state size is the actor's input size.
  std::vector<int> critic_hidden = {256, 128, 64};
  uint64_t critic_seed = 1;
  AdamOptions critic_adam{1e-3f};
  // dqn-hfo's rates (adam.h). The actor's is small, and the demo's first runs say it is still
  // too large for a mimic (docs/IMPROVEMENT.md).
  AdamOptions actor_adam{1e-5f};
  float gamma = 0.99f;
  float tau = 0.001f;   // PA-DDPG's (dqn-hfo's --tau)
  float mc_mix = 0.0f;  // dqn-hfo's --beta was 0.5
  CodecOptions codec;
  // The weight of -Q in the actor's loss: 1 is PA-DDPG; 0 leaves the behaviour-cloning term alone
  // (an ablation: DAgger's labels on the replay's states, no critic).
  float q_weight = 1.0f;
  // The behaviour-cloning weight lambda by actor update (0: none).
  LinearSchedule bc_weight{0.0, 0.0, 1};
  net::LossOptions bc_loss;

  // Stability (see the top of this file); the defaults change nothing.
  bool twin_critics = false;
  float target_noise = 0.0f;
  float target_noise_clip = 0.5f;
  uint64_t noise_seed = 2;
  int actor_every = 1;
  uint64_t actor_start = 0;
  bool normalize_q = false;
  bool q_to_weights = true;
  bool q_to_params = true;
  std::array<bool, net::kNumParams> q_to_param = {true, true, true, true, true, true};
  bool q_filter = false;
  float sil_weight = 0.0f;  // self-imitation (above); 0: off, the update bit for bit as without
  float sil_clip = 1.0f;    // the advantage's cap; > 0

  // Critic-chosen kick bins (see the top of this file); 0: off, the update bit for bit as without.
  float bin_q_weight = 0.0f;
  float bin_q_margin = 0.0f;  // Q(b_Q) - Q(b*) must exceed this; >= 0
  // b_Q among the k bins of largest logit only (the mimic's own and its runners-up; 0: all
  // bins): the critic chooses among kicks the mimic finds plausible, not in bins it never plays.
  int bin_q_top_k = 0;
  // Score the bins and count disagreements (UpdateStats) even at weight 0 (costs the critic's
  // pass over the bins; changes no bit of the update).
  bool bin_q_stats = false;
};

// One Adam's learning state (adam.h).
struct AdamState {
  std::vector<float> m;
  std::vector<float> v;
  uint64_t steps = 0;
};

// Everything Update()'s results depend on beyond the options and the batches: a checkpoint.
// A PaDdpg created with the same options and actor architecture, then Restore()d from
// SaveState()'s result, gives the same bits on the same batches as the saved object would have.
struct PaDdpgState {
  std::vector<float> actor;  // actor().layout().total_floats() floats each
  std::vector<float> target_actor;
  std::vector<float> critic;  // critic().num_parameters() floats each
  std::vector<float> target_critic;
  std::vector<float> critic2;  // the twin's (kept whether or not twin_critics is on)
  std::vector<float> target_critic2;
  AdamState actor_adam;
  AdamState critic_adam;
  AdamState critic2_adam;
  std::array<uint64_t, 4> noise_rng{};
  uint64_t update_calls = 0;
  uint64_t actor_updates = 0;
  uint64_t critic_updates = 0;
};

struct UpdateStats {
  double critic_loss = 0.0;  // L_Q before the step
  double mean_q = 0.0;       // mean Q(s, a) of the batch before the step
  double mean_target = 0.0;  // mean y
  double actor_q = 0.0;      // mean Q(s, enc(mu(s))) before the actor's step (0: no actor step)
  double bc_loss = 0.0;      // L_dual of the labelled samples (0 without a BC term)
  double bc_weight = 0.0;    // lambda of this update
  int labelled = 0;          // samples with a teacher label
  double q_scale = 0.0;      // the Q term's weight w_Q of the actor's step (normalize_q: scaled)
  double critic_grad_norm = 0.0;  // L2 norm of the critic's gradient before clipping
  double actor_grad_norm = 0.0;   // the actor's (0: no actor step)
  bool actor_stepped = false;
  int bc_kept = 0;  // labelled samples whose BC term counted (q_filter: where the teacher won)
  // Self-imitation (sil_weight > 0): the samples whose return beat the critic's value, and
  // the sum of their clipped advantages.
  int sil_kept = 0;
  double sil_advantage_sum = 0.0;
  // Critic-chosen kick bins (bin_q_weight or bin_q_stats; else 0): the samples scored (the
  // mimic's action is Kick), those whose b_Q is not the mimic's bin, those whose CE counted (past
  // the margin, weight > 0), the sum over the scored of Q(b_Q) - Q(b*); then the power bins'.
  int bin_q_kicks = 0;
  int bin_q_differs = 0;
  int bin_q_applied = 0;
  double bin_q_gain = 0.0;
  int power_q_differs = 0;
  int power_q_applied = 0;
  double power_q_gain = 0.0;
  // Where the critic pushes the actor: the batch's mean dQ/dx of each action input x (the four
  // action weights, then the six parameters on their [-1, 1] scale) at the actor's own action;
  // a negative dash power entry asks for softer dashes. Measured when the Q term has a weight
  // (q_push_measured; its gradient is what holds it).
  std::array<double, kCriticActionSize> q_push{};
  bool q_push_measured = false;
};

// A check of the critic against what the acting policy got: over transitions whose discounted
// Monte Carlo return R is known (replay.h), the mean Q(s, a) of the action played, the mean
// Q(s, enc(mu(s))) of the actor's own action, and the mean R. Q(s, a) above R on the freshest
// transitions (played by nearly the current policy) is overestimation, which the actor's
// gradient then climbs (Fujimoto et al. 2018 measured DDPG's the same way).
struct ValueCheck {
  int n = 0;
  double q_played = 0.0;
  double q_policy = 0.0;
  double mc_return = 0.0;
  double bias() const { return q_played - mc_return; }
};

// The per-update means of UpdateStats::q_push over the updates that measured it.
struct QPushMeans {
  std::array<double, kCriticActionSize> sum{};
  int64_t updates = 0;
  void Add(const UpdateStats& s) {
    if (!s.q_push_measured) return;
    for (int k = 0; k < kCriticActionSize; ++k) sum[k] += s.q_push[k];
    ++updates;
  }
  double Mean(int k) const { return updates > 0 ? sum[k] / static_cast<double>(updates) : 0.0; }
};

// The critic-chosen bins' counts of UpdateStats summed over updates (a batch holds few kicks, so
// the learner and the demo report them per interval).
struct BinQCounts {
  int64_t kicks = 0, differs = 0, applied = 0, power_differs = 0, power_applied = 0;
  double gain = 0.0, power_gain = 0.0;
  void Add(const UpdateStats& s) {
    kicks += s.bin_q_kicks, differs += s.bin_q_differs, applied += s.bin_q_applied;
    power_differs += s.power_q_differs, power_applied += s.power_q_applied;
    gain += s.bin_q_gain, power_gain += s.power_q_gain;
  }
};

class PaDdpg {
 public:
  // The actor starts as `actor` (the mimic), its target a copy; the critic from critic_seed.
  // REQUIRES: batch_capacity >= 1. InvalidArgument for a bad critic spec.
  static Result<PaDdpg> Create(const net::Network& actor, const PaDdpgOptions& options,
                               int batch_capacity);

  const PaDdpgOptions& options() const { return options_; }
  const net::Network& actor() const { return actor_; }
  const net::Network& target_actor() const { return target_actor_; }
  const Critic& critic() const { return critic_; }
  Critic& mutable_critic() { return critic_; }
  const Critic& target_critic() const { return target_critic_; }
  // The second critic (twin_critics; created, and left untrained, otherwise).
  const Critic& critic2() const { return critic2_; }
  Critic& mutable_critic2() { return critic2_; }
  const Critic& target_critic2() const { return target_critic2_; }
  uint64_t actor_updates() const { return actor_updates_; }
  uint64_t critic_updates() const { return critic_updates_; }

  // The whole learning state (see PaDdpgState).
  PaDdpgState SaveState() const;
  // Replaces the learning state with `state`. InvalidArgument, naming the buffer and both sizes,
  // when a buffer's size is not this object's (another architecture or critic), or the noise
  // Rng's state is all zero; the object is untouched then.
  Status RestoreState(const PaDdpgState& state);

  // The TD targets y of a batch (n values), from the target networks (see above).
  void Targets(const ReplayBatch& batch, float* y);
  // A critic step toward the TD targets, or toward the Monte Carlo returns (pretraining).
  UpdateStats UpdateCritic(const ReplayBatch& batch, bool monte_carlo = false);
  // dL_mu/d(actor parameters) of a batch into grads (actor().layout().total_floats() floats; the
  // padding left as it is), without a step; fills the actor's stats.
  void ActorGradient(const ReplayBatch& batch, double bc_weight, float* grads, UpdateStats* stats);
  // An actor step alone (the critic and the targets untouched): ActorGradient with the
  // schedule's BC weight, then Adam.
  UpdateStats UpdateActor(const ReplayBatch& batch);
  // The whole update: critic step, actor step, soft target updates.
  UpdateStats Update(const ReplayBatch& batch);
  // The ValueCheck of a batch (any size: run in pieces of the batch capacity); samples whose
  // Monte Carlo return is NaN are left out. Changes no learning state.
  ValueCheck CheckValues(const ReplayBatch& batch);

  // Critic inputs of a batch's states with the given action inputs (kCriticActionSize x n).
  void CriticInputs(const float* states, const float* actions, int n,
                    std::vector<float>* out) const;

 private:
  PaDdpg(const net::Network& actor, const PaDdpgOptions& options, Critic critic, Critic critic2,
         int capacity);
  // Q(s_j, teacher's action_j) into q_teacher_ (the unlabelled samples' from a zero action).
  void TeacherQ(const ReplayBatch& batch);
  // The critic-chosen bins' CE into d_outputs (the actor's forward pass in actor_ws_), and
  // their counts into *stats.
  void BinQ(const ReplayBatch& batch, float* d_outputs, UpdateStats* stats);
  // The self-imitation term's gradient into d_outputs (the actor's outputs in actor_ws_, its
  // Q(s, enc(mu(s))) in q_), and its counts into *stats.
  void SelfImitation(const ReplayBatch& batch, float* d_outputs, UpdateStats* stats);
  // enc(mu(s)) of n states through `actor` (forward pass in `ws`): kCriticActionSize x n into
  // *actions, the TD targets' and the value check's action inputs.
  void OwnActions(const net::Network& actor, net::Workspace& ws, const float* states, int n,
                  std::vector<float>* actions) const;

  PaDdpgOptions options_;
  int capacity_;
  net::Network actor_;
  net::Network target_actor_;
  Critic critic_;
  Critic target_critic_;
  Adam critic_adam_;
  Critic critic2_;
  Critic target_critic2_;
  Adam critic2_adam_;
  CriticPass pass2_;
  CriticPass target_pass2_;
  std::vector<float> q2_;
  Rng noise_rng_;
  uint64_t update_calls_ = 0;
  Adam actor_adam_;
  net::Workspace actor_ws_;
  net::Workspace target_ws_;
  CriticPass pass_;         // the critic step's
  CriticPass target_pass_;  // the TD targets'
  CriticPass actor_pass_;   // the actor step's
  CriticPass filter_pass_;  // the Q-filter's
  CriticPass bin_pass_;     // the critic-chosen bins'
  CriticPass check_pass_;   // CheckValues'
  std::vector<float> bin_states_;
  std::vector<float> bin_actions_;
  std::vector<float> bin_q_;
  std::vector<float> q_teacher_;
  std::vector<float> inputs_;
  std::vector<float> q_;
  std::vector<float> y_;
  std::vector<float> dq_;
  std::vector<float> critic_grads_;
  std::vector<float> d_inputs_;
  std::vector<float> actions_;
  std::vector<float> actor_grads_;
  std::vector<float> bc_d_;
  uint64_t actor_updates_ = 0;
  uint64_t critic_updates_ = 0;
};

}  // namespace mimic::improve
