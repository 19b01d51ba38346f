// Batching: transitions and trial ends collect into one TransitionBatch until it holds
// batch_size transitions; Take() numbers it with the next sequence (1, 2, 3, ... per actor id,
// never reused) and starts the next one.
#pragma once

#include <cstdint>

#include "proto/mimic.pb.h"

namespace mimic::actor {

class Batcher {
 public:
  // REQUIRES batch_size >= 1, next_sequence >= 1.
  Batcher(uint64_t actor_id, int batch_size, uint64_t next_sequence);

  // A new transition (schema version and actor id filled in) for the caller to fill.
  proto::Transition* AddTransition();
  // A new trial end (schema version and actor id filled in) for the caller to fill.
  proto::TrialEnd* AddTrialEnd();

  bool full() const { return batch_.transitions_size() >= batch_size_; }
  uint64_t transitions() const { return static_cast<uint64_t>(batch_.transitions_size()); }
  bool empty() const { return batch_.transitions_size() == 0 && batch_.trial_ends_size() == 0; }
  int size() const { return batch_.transitions_size(); }

  // The batch so far, numbered next_sequence(); the next batch starts empty.
  proto::TransitionBatch Take();

  uint64_t next_sequence() const { return next_sequence_; }
  // Renumbers from here on. REQUIRES empty().
  void set_next_sequence(uint64_t sequence) { next_sequence_ = sequence; }

 private:
  uint64_t actor_id_;
  int batch_size_;
  uint64_t next_sequence_;
  proto::TransitionBatch batch_;
};

}  // namespace mimic::actor
