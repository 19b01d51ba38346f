// The Hello an actor or a replay opens every connection to the learner with (proto/mimic.proto):
// who speaks, and what its stream holds, so the learner refuses a stream it was not started for
// (another task, profile or feature size) before storing any of it. Filled in here only.
#pragma once

#include <cstdint>
#include <string_view>

#include "actor/collector.h"
#include "proto/mimic.pb.h"

namespace mimic::actor {

// What a stream of transitions holds.
struct StreamKind {
  proto::Teacher teacher = proto::TEACHER_UNSPECIFIED;
  proto::Task task = proto::TASK_UNSPECIFIED;
  proto::FeatureProfile profile = proto::FEATURE_PROFILE_UNSPECIFIED;
  uint32_t feature_size = 0;
};

// What an actor with these options plays.
StreamKind KindOf(const CollectorOptions& options);
// What a recorded stream holds, read off one of its transitions.
StreamKind KindOf(const proto::Transition& transition);

// A Hello for actor_id (0: the learner assigns one) in role ("actor", "replay"), with this
// process's host, pid and instance (random, drawn once per process).
proto::Hello MakeHello(uint64_t actor_id, std::string_view role, const StreamKind& kind);

}  // namespace mimic::actor
