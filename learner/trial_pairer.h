// Improvement mode: turns the stored Transitions of actors' trials (those with a PlayedStep,
// proto/mimic.proto) into replay transitions (improve::Transition). The next state is the next
// step's features of the same (actor, trial): a trial is held until its terminal step arrives,
// then its Monte Carlo returns are computed (improve::MonteCarloReturns, discount gamma) and its
// steps go into the replay in step order. A step whose successor was not recorded (the actor
// skips a cycle whose label or features the learner would refuse) is left out (unpaired), and
// its reward is lost to the returns. Transitions without a PlayedStep (imitation's) are counted
// and ignored. At most max_pending_trials unfinished trials are held (an actor killed mid-trial
// never sends the rest); past it the lowest (actor, trial) is dropped (evicted_trials).
//
// The same code refills the replay from the dataset log at a restart and takes batches as they
// are stored, so both give the same replay for the same records.
//
// Thread safety: one thread.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <utility>
#include <vector>

#include "common/improve/replay.h"
#include "common/net/spec.h"
#include "proto/mimic.pb.h"

namespace mimic::learner {

struct PairerCounters {
  uint64_t trials = 0;          // finished trials put into the replay
  uint64_t inserted = 0;        // transitions put into the replay
  uint64_t unpaired = 0;        // steps left out: no successor recorded
  uint64_t unplayed = 0;        // transitions without a PlayedStep
  uint64_t duplicates = 0;      // a step seen twice in one trial (the later is dropped)
  uint64_t evicted_trials = 0;  // unfinished trials dropped at the bound
  uint64_t pending_trials = 0;  // unfinished trials held now
};

class TrialPairer {
 public:
  // layout: the acting network's outputs (the teacher's kick direction is stored in its frame).
  TrialPairer(float gamma, const net::OutputLayout& layout, size_t max_pending_trials = 4096);

  // Takes one stored transition (REQUIRES it passed learner/validation's CheckBatch); when it
  // is its trial's terminal step, the trial goes into the replay. Returns the transitions
  // inserted by this call.
  size_t Add(const proto::Transition& t, improve::Replay* replay);

  // The largest acting_version seen (a restart numbers its snapshots above it).
  uint64_t max_acting_version() const { return max_acting_version_; }
  const PairerCounters& counters() const { return counters_; }

 private:
  struct Step {
    uint32_t step = 0;
    std::vector<float> features;
    std::array<float, improve::kCriticActionSize> action{};
    float reward = 0.0f;
    bool terminal = false;
    uint8_t teacher_action = improve::kNoTeacherLabel;
    std::array<float, net::kNumParams> teacher_params{};
    uint64_t version = 0;
  };
  size_t Flush(std::vector<Step>& steps, improve::Replay* replay);

  float gamma_;
  net::OutputLayout layout_;
  size_t max_pending_;
  std::map<std::pair<uint64_t, uint64_t>, std::vector<Step>> pending_;  // (actor, trial)
  uint64_t max_acting_version_ = 0;
  PairerCounters counters_;
  std::vector<float> rewards_, returns_;
};

}  // namespace mimic::learner
