#include "actor/batcher.h"

#include <cassert>
#include <utility>

#include "proto/codec.h"

namespace mimic::actor {

Batcher::Batcher(uint64_t actor_id, int batch_size, uint64_t next_sequence)
    : actor_id_(actor_id), batch_size_(batch_size), next_sequence_(next_sequence) {
  assert(batch_size >= 1 && next_sequence >= 1);
}

proto::Transition* Batcher::AddTransition() {
  proto::Transition* t = batch_.add_transitions();
  t->set_schema_version(proto::kSchemaVersion);
  t->set_actor_id(actor_id_);
  return t;
}

proto::TrialEnd* Batcher::AddTrialEnd() {
  proto::TrialEnd* e = batch_.add_trial_ends();
  e->set_schema_version(proto::kSchemaVersion);
  e->set_actor_id(actor_id_);
  return e;
}

proto::TransitionBatch Batcher::Take() {
  proto::TransitionBatch out;
  out.Swap(&batch_);
  out.set_schema_version(proto::kSchemaVersion);
  out.set_actor_id(actor_id_);
  out.set_sequence(next_sequence_++);
  return out;
}

}  // namespace mimic::actor
