// The improvement mode's replay: a ring of the last `capacity` transitions in memory, sampled
// uniformly with replacement from a seeded generator, with the counts behind a samples-per-insert
// ratio (Reverb's rate limiter measures the same) and, per transition, the policy version that
// acted (a sampled batch's lag behind the learner's version, as Sample Factory logs it).
//
// Memory: every transition takes TransitionFloats(state_size) = 2 S + 18 floats, an 8-byte version
// and two flag bytes: 546 bytes for the empty goal's 58 features, so the default capacity of
// 200,000 transitions holds 109 MB (BytesFor says it exactly). Allocated once, at construction.
//
// Thread safety: none (one learner thread inserts and samples).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "common/core/rng.h"
#include "common/improve/critic.h"
#include "common/net/spec.h"

namespace mimic::improve {

inline constexpr uint8_t kNoTeacherLabel = 0xFF;

// One transition as inserted (the arrays are copied).
struct Transition {
  const float* state = nullptr;          // state_size features
  const float* next_state = nullptr;     // state_size features (unread when terminal)
  float action[kCriticActionSize] = {};  // the critic's input for the action played
  float reward = 0.0f;
  bool terminal = false;  // the trial ended with this step (no bootstrap)
  // The discounted return from this step to the trial's end (MonteCarloReturns), for the critic's
  // pretraining and PA-DDPG's mixed target; NaN when unknown.
  float mc_return = 0.0f;
  // The teacher's label for `state` (as DAgger's actors label every state), for the
  // behaviour-cloning term; kNoTeacherLabel when there is none.
  uint8_t teacher_action = kNoTeacherLabel;
  float teacher_params[net::kNumParams] = {};  // kick direction in the network's frame
  uint64_t policy_version = 0;                 // the snapshot version that acted
};

// A sampled batch, column-major: sample j's values contiguous.
struct ReplayBatch {
  int n = 0;
  std::vector<float> states;       // state_size x n
  std::vector<float> next_states;  // state_size x n
  std::vector<float> actions;      // kCriticActionSize x n
  std::vector<float> rewards;
  std::vector<uint8_t> terminals;
  std::vector<float> mc_returns;
  std::vector<uint8_t> teacher_actions;
  std::vector<float> teacher_params;  // kNumParams x n
  std::vector<uint64_t> policy_versions;
  std::vector<uint64_t> indices;  // the slots sampled (for tests)
};

// Lag of a batch behind the learner's current policy version.
struct PolicyLag {
  double mean = 0.0;
  uint64_t max = 0;
};
PolicyLag LagOf(const ReplayBatch& batch, uint64_t current_version);

// returns[t] = rewards[t] + gamma returns[t + 1], returns[n - 1] = rewards[n - 1]: a finished
// trial's discounted returns (a trial cut short by its time limit is treated as ended too).
void MonteCarloReturns(const float* rewards, int n, float gamma, float* returns);

class Replay {
 public:
  static constexpr size_t kDefaultCapacity = 200'000;

  // REQUIRES: state_size >= 1, capacity >= 1.
  Replay(int state_size, size_t capacity = kDefaultCapacity);

  static size_t TransitionFloats(int state_size) {
    return 2 * static_cast<size_t>(state_size) + kCriticActionSize + 2 + net::kNumParams;
  }
  static size_t BytesFor(int state_size, size_t capacity) {
    return capacity * (TransitionFloats(state_size) * sizeof(float) + sizeof(uint64_t) + 2);
  }

  int state_size() const { return state_size_; }
  size_t capacity() const { return capacity_; }
  size_t size() const { return size_; }
  uint64_t inserted() const { return inserted_; }  // ever, evicted ones included
  uint64_t sampled() const { return sampled_; }    // transitions handed out by Sample
  // sampled() / inserted() (0 before the first insert).
  double samples_per_insert() const {
    return inserted_ == 0 ? 0.0 : static_cast<double>(sampled_) / static_cast<double>(inserted_);
  }
  // Whether sampling n more keeps samples_per_insert() within `limit` (Reverb's
  // SampleToInsertRatio without its error buffer): (sampled + n) <= limit x inserted.
  bool CanSample(int n, double limit) const {
    return size_ > 0 && static_cast<double>(sampled_ + static_cast<uint64_t>(n)) <=
                            limit * static_cast<double>(inserted_);
  }

  // Stores a transition, over the oldest once full.
  void Insert(const Transition& t);
  // n transitions drawn uniformly with replacement from those held. REQUIRES: size() > 0, n >= 1.
  void Sample(int n, Rng& rng, ReplayBatch* batch);
  // The same draw without counting it in sampled() (a measurement that must not move the
  // samples-per-insert limit).
  void Peek(int n, Rng& rng, ReplayBatch* batch) const;
  // The n transitions inserted last, oldest first (the freshest data, for a check of the critic
  // against the acting policy's returns); not counted in sampled(). REQUIRES: 1 <= n <= size().
  void Latest(int n, ReplayBatch* batch) const;

 private:
  float* Slot(size_t i) { return data_.data() + i * TransitionFloats(state_size_); }
  const float* Slot(size_t i) const { return data_.data() + i * TransitionFloats(state_size_); }
  void Resize(int n, ReplayBatch* batch) const;
  void CopySlot(size_t i, int j, ReplayBatch* batch) const;  // slot i into the batch's sample j
  int state_size_;
  size_t capacity_;
  std::vector<float> data_;
  std::vector<uint64_t> versions_;
  std::vector<uint8_t> terminal_;
  std::vector<uint8_t> teacher_;  // the teacher's action or kNoTeacherLabel
  size_t next_ = 0;
  size_t size_ = 0;
  uint64_t inserted_ = 0;
  uint64_t sampled_ = 0;
};

}  // namespace mimic::improve
