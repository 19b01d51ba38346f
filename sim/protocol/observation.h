// What the server tells a player each cycle, as protocol structs: sense_body and fullstate built
// from the World exactly as rcssserver 19 builds them (quantization, truncation, flags). Used by
// Match (match.h) to write them and by the embedded environment (common/env/observe.h) to
// observe without any text, so both observe identically.
#pragma once

#include "common/rcss/server_messages.h"
#include "sim/world.h"

namespace mimic::protocol {

// `version` is the receiver's protocol version (18+ adds change_focus and focus_point).
void MakeSenseBody(const sim::World& world, sim::PlayerId id, double version, rcss::SenseBody* out);
// Global coordinates for every receiver; the score is the receiver's team first.
void MakeFullstate(const sim::World& world, sim::PlayerId receiver, double version,
                   rcss::Fullstate* out);
// The two parts of it (rcss::WriteFullstateOwn / WriteFullstateObjects): the receiver's own
// fields, and the ball and players, the same for every receiver of one protocol class.
void MakeFullstateOwn(const sim::World& world, sim::PlayerId receiver, double version,
                      rcss::Fullstate* out);
void MakeFullstateObjects(const sim::World& world, double version, rcss::Fullstate* out);

}  // namespace mimic::protocol
