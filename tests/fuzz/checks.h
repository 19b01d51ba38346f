// What must hold for any input, shared by the libFuzzer targets of this folder and the replay of
// their corpora and regressions in the normal test suite (fuzz_replay_test). Each check feeds one
// byte string to a decoder or a handler and returns "" when all holds, else the first violation.
//  * CheckEnvelope: proto/codec.h decoding of every message type; whatever decodes encodes,
//    re-decodes and re-encodes to the same bytes, and a limit below the input's size refuses it.
//  * CheckMatch: a mimic-server session (sim/protocol's Match) driven by the input's datagrams;
//    every line it writes holds only finite numbers, and so does the World.
//  * CheckStoredFile: the input as a record file, through RecordReader and ReadDatasetLog, the
//    public reader API (the record format itself may change); what they report stays within the
//    file and every record handed out is a valid DatasetRecord.
#pragma once

#include <cctype>
#include <cmath>
#include <cstdio>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "common/storage/dataset_log.h"
#include "common/storage/record_file.h"
#include "proto/codec.h"
#include "sim/protocol/match.h"
#include "tests/testing/non_finite.h"

namespace mimic::fuzz {

// ---- the wire envelope -------------------------------------------------------------------------

template <typename Message>
std::string CheckOneEnvelope(const char* type, std::string_view bytes) {
  Message m;
  const Status decoded = proto::DecodeInto(bytes, &m);
  if (!decoded.ok()) {
    if (decoded.code() != Status::Code::kInvalidArgument || decoded.message().empty()) {
      return std::string(type) + ": a refusal must be kInvalidArgument with a reason, got " +
             decoded.ToString();
    }
    return "";
  }
  std::string first;
  if (Status st = proto::Encode(m, &first); !st.ok()) {
    return std::string(type) + ": decoded but does not encode: " + st.ToString();
  }
  Message again;
  if (Status st = proto::DecodeInto(first, &again); !st.ok()) {
    return std::string(type) + ": its own encoding does not decode: " + st.ToString();
  }
  std::string second;
  if (Status st = proto::Encode(again, &second); !st.ok() || second != first) {
    return std::string(type) + ": encoding is not stable";
  }
  if (!bytes.empty()) {
    Message small;
    if (proto::DecodeInto(bytes, &small, bytes.size() - 1).ok()) {
      return std::string(type) + ": decoded past its byte limit";
    }
  }
  return "";
}

inline std::string CheckEnvelope(std::string_view bytes) {
  for (const std::string& problem :
       {CheckOneEnvelope<proto::ActorToLearner>("ActorToLearner", bytes),
        CheckOneEnvelope<proto::LearnerToActor>("LearnerToActor", bytes),
        CheckOneEnvelope<proto::WeightSnapshot>("WeightSnapshot", bytes),
        CheckOneEnvelope<proto::EvalReport>("EvalReport", bytes),
        CheckOneEnvelope<proto::TransitionBatch>("TransitionBatch", bytes),
        CheckOneEnvelope<proto::DatasetRecord>("DatasetRecord", bytes),
        CheckOneEnvelope<proto::Checkpoint>("Checkpoint", bytes)}) {
    if (!problem.empty()) return problem;
  }
  if (!bytes.empty()) {
    // A body name for whatever decodes (log lines use them).
    proto::ActorToLearner a;
    if (proto::DecodeInto(bytes, &a).ok() && std::string(proto::BodyName(a)) == "none") {
      return "ActorToLearner: decoded without a body";
    }
  }
  return "";
}

// ---- a mimic-server session --------------------------------------------------------------------

using test::NonFiniteToken;

inline bool FiniteVec(Vec2 v) {
  return std::isfinite(v.x) && std::isfinite(v.y);
}

// A match with the left player A, the right goalie B and the trainer connected, as every session
// starts. Built once: copying it costs far less than the three init bursts (server_param,
// player_param and 18 player types each). Null when a fixed client did not connect.
struct ConnectedMatch {
  protocol::Match match;
  sim::PlayerId a = -1, b = -1;
};

inline const ConnectedMatch* FreshMatch() {
  static const std::optional<ConnectedMatch> connected = []() -> std::optional<ConnectedMatch> {
    soccer::ServerParams params;  // rcssserver's noise on
    params.coach = true;
    params.fullstate_l = true;
    params.fullstate_r = true;
    ConnectedMatch c{protocol::Match(params, 11)};
    std::vector<protocol::Outgoing> out;
    const auto a = c.match.ConnectPlayer(std::string("(init A (version 19))") + '\0', &out);
    const auto b =
        c.match.ConnectPlayer(std::string("(init B (version 18) (goalie))") + '\0', &out);
    if (!a || !b || !c.match.ConnectTrainer(std::string("(init (version 19))") + '\0', &out)) {
      return std::nullopt;
    }
    c.a = *a;
    c.b = *b;
    return c;
  }();
  return connected ? &*connected : nullptr;
}

// The input is lines; each is a datagram, routed by its first character: 'T' to the trainer,
// 'Q' to the right team's goalie, 'S' steps the world and writes the cycle's messages, anything
// else (a leading 'P' is dropped) to the left player. Says are echoed as heard, so a line quoting
// "inf" in a say is the client's own text: says are left out of the check.
inline std::string CheckMatch(std::string_view input) {
  constexpr int kMaxSteps = 64;
  constexpr int kMaxLines = 512;
  const ConnectedMatch* fresh = FreshMatch();
  if (fresh == nullptr) return "match: the fixed clients did not connect";
  protocol::Match m = fresh->match;
  const std::optional<sim::PlayerId> a = fresh->a, b = fresh->b;
  std::vector<protocol::Outgoing> out;
  int steps = 0, lines = 0;
  bool done = false, bye_a = false, bye_b = false;
  auto check = [&]() -> std::string {
    for (const protocol::Outgoing& o : out) {
      if (o.text.find("(hear") != std::string::npos) continue;  // says are the clients' text
      const std::string bad = NonFiniteToken(o.text);
      if (!bad.empty()) return "match: wrote '" + bad + "' in: " + o.text;
    }
    out.clear();
    const sim::World& w = m.world();
    if (!FiniteVec(w.ball().pos) || !FiniteVec(w.ball().vel))
      return "match: the ball is not finite";
    for (sim::PlayerId id : {*a, *b}) {
      const sim::Player& p = w.player(id);
      if (!FiniteVec(p.pos) || !FiniteVec(p.vel) || !FiniteVec(p.arm_target) ||
          !std::isfinite(p.body) || !std::isfinite(p.neck) || !std::isfinite(p.stamina)) {
        return "match: player " + std::to_string(id) + " is not finite";
      }
    }
    return "";
  };
  size_t start = 0;
  while (start <= input.size() && lines++ < kMaxLines) {
    size_t end = input.find('\n', start);
    if (end == std::string_view::npos) end = input.size();
    std::string_view line = input.substr(start, end - start);
    start = end + 1;
    if (line.empty()) continue;
    const char route = line.front();
    if (route == 'S') {
      if (++steps > kMaxSteps) break;
      m.Step(&out);
      m.CycleMessages(&out);
    } else if (route == 'T') {
      m.HandleTrainer(std::string(line.substr(1)) + '\0', &out, &done);
    } else if (route == 'Q') {
      if (!bye_b) m.HandlePlayer(*b, std::string(line.substr(1)) + '\0', &out, &done, &bye_b);
    } else {
      if (route == 'P') line.remove_prefix(1);
      if (!bye_a) m.HandlePlayer(*a, std::string(line) + '\0', &out, &done, &bye_a);
    }
    if (std::string problem = check(); !problem.empty()) return problem;
  }
  m.Step(&out);
  m.CycleMessages(&out);
  return check();
}

// ---- record files and the dataset log ----------------------------------------------------------

// Writes bytes to scratch_path and reads it back through the public reader API.
inline std::string CheckStoredFile(std::string_view bytes, const std::string& scratch_path) {
  if (std::FILE* f = std::fopen(scratch_path.c_str(), "wb")) {
    const bool written = std::fwrite(bytes.data(), 1, bytes.size(), f) == bytes.size();
    if (std::fclose(f) != 0 || !written) return "storage: cannot write " + scratch_path;
  } else {
    return "storage: cannot create " + scratch_path;
  }
  const uint64_t size = bytes.size();

  // Small buffers: reads cross buffer refills within a few frames, and no run allocates megabytes.
  storage::RecordFileOptions any;
  any.content = storage::kAnyContent;
  any.buffer_bytes = 64;
  any.max_record_bytes = 1u << 20;
  auto reader = storage::RecordReader::Open(scratch_path, any);
  if (reader.ok()) {
    uint64_t last_valid = (*reader)->valid_bytes();
    uint64_t payload_bytes = 0;
    std::string_view payload;
    for (int frames = 0;; ++frames) {
      auto more = (*reader)->Next(&payload);
      if (!more.ok()) return "storage: RecordReader::Next failed: " + more.status().ToString();
      if (!*more) break;
      payload_bytes += payload.size();
      if (payload.empty()) return "storage: RecordReader handed out an empty frame";
      if ((*reader)->valid_bytes() <= last_valid) return "storage: valid_bytes did not advance";
      last_valid = (*reader)->valid_bytes();
      if (frames > static_cast<int>(size)) return "storage: more frames than bytes";
    }
    if ((*reader)->valid_bytes() > size || payload_bytes > size) {
      return "storage: RecordReader reports more than the file holds";
    }
    if ((*reader)->stop_status().ok() && (*reader)->valid_bytes() != size) {
      return "storage: a clean end before the end of the file";
    }
  } else if (reader.status().message().empty()) {
    return "storage: RecordReader::Open refused without a reason";
  }

  storage::DatasetLogOptions log_options;
  log_options.buffer_bytes = 256;
  storage::DatasetLogRecovery recovery;
  uint64_t delivered = 0;
  std::string invalid;
  const Status read = storage::ReadDatasetLog(
      scratch_path,
      [&](const proto::DatasetRecord& record) {
        ++delivered;
        if (Status valid = proto::Validate(record); !valid.ok() && invalid.empty()) {
          invalid = valid.ToString();
        }
        return Status::Ok();
      },
      &recovery, log_options);
  if (!invalid.empty()) return "storage: ReadDatasetLog handed out an invalid record: " + invalid;
  if (read.ok()) {
    if (delivered != recovery.records) {
      return "storage: ReadDatasetLog delivered " + std::to_string(delivered) +
             " records but reports " + std::to_string(recovery.records);
    }
    if (recovery.valid_bytes > size)
      return "storage: ReadDatasetLog's valid prefix exceeds the file";
  } else if (read.message().empty()) {
    return "storage: ReadDatasetLog refused without a reason";
  }
  return "";
}

}  // namespace mimic::fuzz
