#include "common/improve/replay.h"

#include <algorithm>
#include <cassert>

namespace mimic::improve {

PolicyLag LagOf(const ReplayBatch& batch, uint64_t current_version) {
  PolicyLag lag;
  if (batch.n == 0) return lag;
  double sum = 0.0;
  for (int j = 0; j < batch.n; ++j) {
    const uint64_t v = batch.policy_versions[j];
    const uint64_t behind = current_version > v ? current_version - v : 0;
    sum += static_cast<double>(behind);
    lag.max = std::max(lag.max, behind);
  }
  lag.mean = sum / batch.n;
  return lag;
}

void MonteCarloReturns(const float* rewards, int n, float gamma, float* returns) {
  double g = 0.0;
  for (int t = n - 1; t >= 0; --t) {
    g = rewards[t] + gamma * g;
    returns[t] = static_cast<float>(g);
  }
}

Replay::Replay(int state_size, size_t capacity)
    : state_size_(state_size),
      capacity_(capacity),
      data_(capacity * TransitionFloats(state_size), 0.0f),
      versions_(capacity, 0),
      terminal_(capacity, 0),
      teacher_(capacity, kNoTeacherLabel) {
  assert(state_size >= 1 && capacity >= 1);
}

// A slot: state | next state | action (10) | reward | mc return | teacher params (6).
void Replay::Insert(const Transition& t) {
  float* slot = Slot(next_);
  const size_t s = static_cast<size_t>(state_size_);
  std::copy(t.state, t.state + s, slot);
  if (t.next_state != nullptr) {
    std::copy(t.next_state, t.next_state + s, slot + s);
  } else {
    std::fill(slot + s, slot + 2 * s, 0.0f);
  }
  float* rest = slot + 2 * s;
  std::copy(t.action, t.action + kCriticActionSize, rest);
  rest[kCriticActionSize] = t.reward;
  rest[kCriticActionSize + 1] = t.mc_return;
  std::copy(t.teacher_params, t.teacher_params + net::kNumParams, rest + kCriticActionSize + 2);
  versions_[next_] = t.policy_version;
  terminal_[next_] = t.terminal ? 1 : 0;
  teacher_[next_] = t.teacher_action;
  next_ = (next_ + 1) % capacity_;
  size_ = std::min(size_ + 1, capacity_);
  ++inserted_;
}

void Replay::Sample(int n, Rng& rng, ReplayBatch* b) {
  Peek(n, rng, b);
  sampled_ += static_cast<uint64_t>(n);
}

void Replay::Peek(int n, Rng& rng, ReplayBatch* b) const {
  assert(size_ > 0 && n >= 1);
  Resize(n, b);
  for (int j = 0; j < n; ++j) CopySlot(rng.UniformInt(size_), j, b);
}

void Replay::Latest(int n, ReplayBatch* b) const {
  assert(n >= 1 && static_cast<size_t>(n) <= size_);
  Resize(n, b);
  // next_ is the slot after the newest; the oldest of the n is n slots before it, around the ring.
  const size_t first = (next_ + capacity_ - static_cast<size_t>(n)) % capacity_;
  for (int j = 0; j < n; ++j) CopySlot((first + static_cast<size_t>(j)) % capacity_, j, b);
}

void Replay::Resize(int n, ReplayBatch* b) const {
  const size_t s = static_cast<size_t>(state_size_);
  b->n = n;
  b->states.resize(s * n);
  b->next_states.resize(s * n);
  b->actions.resize(static_cast<size_t>(kCriticActionSize) * n);
  b->rewards.resize(n);
  b->terminals.resize(n);
  b->mc_returns.resize(n);
  b->teacher_actions.resize(n);
  b->teacher_params.resize(static_cast<size_t>(net::kNumParams) * n);
  b->policy_versions.resize(n);
  b->indices.resize(n);
}

void Replay::CopySlot(size_t i, int j, ReplayBatch* b) const {
  const size_t s = static_cast<size_t>(state_size_);
  const float* slot = Slot(i);
  const float* rest = slot + 2 * s;
  std::copy(slot, slot + s, b->states.data() + j * s);
  std::copy(slot + s, slot + 2 * s, b->next_states.data() + j * s);
  std::copy(rest, rest + kCriticActionSize, b->actions.data() + j * kCriticActionSize);
  b->rewards[j] = rest[kCriticActionSize];
  b->mc_returns[j] = rest[kCriticActionSize + 1];
  std::copy(rest + kCriticActionSize + 2, rest + kCriticActionSize + 2 + net::kNumParams,
            b->teacher_params.data() + j * net::kNumParams);
  b->terminals[j] = terminal_[i];
  b->teacher_actions[j] = teacher_[i];
  b->policy_versions[j] = versions_[i];
  b->indices[j] = i;
}

}  // namespace mimic::improve
