// Internal to common/rcss: the pieces of ParseServerMessage shared between its files
// (server_messages_parse.cc, body_parse.cc).
#pragma once

#include "common/rcss/decode.h"
#include "common/rcss/numbers.h"
#include "common/rcss/server_messages.h"

namespace mimic::rcss::internal {

bool ReadSide(Decoder& d, Args& a, Side* out);
bool ReadMode(Decoder& d, Args& a, PlayMode* out);
bool ReadVec(Decoder& d, Args& a, Vec2* v);
// A player entry's action flags (kick, tackle, ...) and its card.
bool ReadPlayerFlags(Decoder& d, Args& a, PlayerAction* action, Card* card);

// The arguments after the message's name.
bool DecodeSenseBody(Decoder& d, Args& a, SenseBody* m);
bool DecodeFullstate(Decoder& d, Args& a, Fullstate* m);

}  // namespace mimic::rcss::internal
