// DAgger's rounds as the learner counts them (--dagger-rounds, issue 12; docs/SERVICE.md).
//
// Round 0 is behaviour cloning: the first min_samples tuples (teacher alone), trained for
// bc_epochs. Round i >= 1 is collected by the actors with the snapshot of round i (the policy
// trained through round i - 1, mixed with the teacher by beta_i) until the dataset holds
// CollectUntil(i) tuples, then trained for round_epochs on everything so far (DAgger's
// aggregate). The snapshot published after round i's last epoch collects round i + 1; the one
// after round `rounds` is final.
//
// Everything is a function of the epochs done and the options, so a restarted learner (from its
// checkpoint) is in the same round without storing more state.
#pragma once

#include <algorithm>
#include <cstdint>

namespace mimic::learner {

struct DaggerSchedule {
  int rounds = 0;             // DAgger rounds after behaviour cloning; 0: off
  uint64_t first_tuples = 0;  // round 0's data (the learner's min_samples)
  uint64_t round_tuples = 0;  // new tuples per round
  int bc_epochs = 0;          // round 0's epochs
  int round_epochs = 0;       // each later round's

  bool on() const { return rounds > 0; }
  int total_epochs() const { return bc_epochs + rounds * round_epochs; }
  // The round the next epoch trains (rounds + 1 once every round is trained).
  uint32_t RoundOf(uint32_t epochs_done) const {
    if (epochs_done < static_cast<uint32_t>(bc_epochs)) return 0;
    return 1 + (epochs_done - static_cast<uint32_t>(bc_epochs)) /
                   static_cast<uint32_t>(std::max(round_epochs, 1));
  }
  // The dataset size round `round`'s training waits for (and its collection stops at).
  uint64_t CollectUntil(uint32_t round) const {
    return first_tuples + static_cast<uint64_t>(std::min<uint32_t>(round, rounds)) * round_tuples;
  }
};

}  // namespace mimic::learner
