// Who may deliver for which actor id, and which batch sequences are admitted.
//
// Sessions. An actor's Hello opens a session for its actor id, with a learner-issued session id,
// bound to the connection (ROUTER routing id) the Hello came on. While a session is live, a Hello
// for its actor id is taken only from the same process (host, pid and the Hello's random
// instance; a renewed socket after an ack timeout, or a Hello whose reply was lost), which moves
// the session to its new connection; a Hello from any other process is refused as
// session_conflict, naming both, and the live actor is untouched. A session lapses when its
// connection has sent nothing for the timeout (a small multiple of the actors' 2 s heartbeat):
// its process is taken to be gone, and another may take the id over with a new session. A Bye
// ends a session at once. Sessions are released when they end or lapse, and there are at most
// max_sessions, so the table is bounded whatever the churn of connections and actor ids.
//
// Windows. Each session has a cursor: the highest sequence it has stored or answered (a batch
// refused for its content counts as answered, so a run of refusals never strands an actor), at
// least the actor's stored cursor. A batch is admitted only if its sequence is above the actor's
// stored cursor and at most `window` above the session's; a far-out sequence (2^64 - 1, say) is
// refused and moves nothing, so it can never be stored nor shadow the real batches after it.
//
// Thread safety: one thread at a time (the ingest thread).
#pragma once

#include <chrono>
#include <cstdint>
#include <random>
#include <string>
#include <unordered_map>
#include <vector>

#include "common/core/clock.h"

namespace mimic::learner {

// The process on the other end of a connection, as its Hello describes it.
struct Peer {
  std::string host;
  uint32_t pid = 0;
  uint64_t instance = 0;  // random per process; 0 from actors that do not send it
  std::string role;       // "actor", "replay": for the log only

  bool SameProcess(const Peer& other) const {
    return host == other.host && pid == other.pid && instance == other.instance;
  }
};

struct Session {
  uint64_t id = 0;  // learner-issued, never 0
  uint64_t actor_id = 0;
  std::string routing_id;  // the connection the session speaks on
  Peer peer;
  Clock::TimePoint opened;
  Clock::TimePoint last_heard;  // the last message from routing_id
  uint64_t cursor = 0;          // the highest sequence stored or answered in this session
};

struct SessionOptions {
  // A session whose connection is silent this long has lapsed (the actors heartbeat every 2 s).
  Clock::Duration timeout = std::chrono::seconds(10);
  // Sessions open at once, at most; Open refuses a new one beyond them (kFull). The caller
  // releases the lapsed ones first (Expire).
  size_t max_sessions = 10000;
};

class SessionTable {
 public:
  explicit SessionTable(const SessionOptions& options);

  enum class Outcome {
    kOpened,     // a new session: the actor id had none
    kResumed,    // the same process again: its session, now on this connection
    kTakenOver,  // the id's session had lapsed; a new session for another process
    kConflict,   // refused: another process holds a live session for the id
    kFull,       // refused: max_sessions are live
  };
  struct OpenResult {
    Outcome outcome = Outcome::kOpened;
    Session* session = nullptr;  // the connection's session now; null when refused
    Session previous;            // kTakenOver, kConflict: the other process's session
  };
  // A Hello for actor_id on routing_id from peer at now; stored_cursor: the actor's highest stored
  // sequence (a new session's cursor). A connection speaks for one actor: a Hello for another id
  // ends its previous session first.
  OpenResult Open(const std::string& routing_id, uint64_t actor_id, const Peer& peer,
                  uint64_t stored_cursor, Clock::TimePoint now);

  // The connection's session, or null.
  Session* Find(const std::string& routing_id);
  // The actor id's session, or null.
  const Session* FindActor(uint64_t actor_id) const;
  // Some session of this process (instance given), or null: a repeated Hello without an actor id
  // gets the id it was given before.
  const Session* FindProcess(const Peer& peer) const;
  // A message came on routing_id: its session (if any) is live.
  void Heard(const std::string& routing_id, Clock::TimePoint now);
  // Ends the connection's session; false when it had none.
  bool End(const std::string& routing_id);
  // Releases every session silent for the timeout at now; returns them.
  std::vector<Session> Expire(Clock::TimePoint now);

  bool Live(const Session& session, Clock::TimePoint now) const {
    return now - session.last_heard < options_.timeout;
  }
  const SessionOptions& options() const { return options_; }
  size_t size() const { return by_actor_.size(); }
  // Entries of the routing id index (equal to size(): kept apart so tests can see both maps).
  size_t routes() const { return by_route_.size(); }

 private:
  void Erase(uint64_t actor_id);
  uint64_t NewId();

  SessionOptions options_;
  std::unordered_map<uint64_t, Session> by_actor_;
  std::unordered_map<std::string, uint64_t> by_route_;  // routing id -> actor id
  // Session ids only name sessions (in Acks and log lines); they decide nothing reproducible, so
  // they come from the OS's entropy rather than a seed, and differ between learner runs.
  std::mt19937_64 ids_;
};

// Per actor, the batch sequences the dataset log holds, as ascending ranges, so "duplicate" is
// said only of a batch that really is stored. Sequences come in ascending order per actor (the
// log's invariant), so an actor's gap-free stream is one range; a gap (a refused batch, damage
// the log recovered around) starts another.
class StoredBatches {
 public:
  // REQUIRES sequence > Highest(actor_id).
  void Add(uint64_t actor_id, uint64_t sequence);
  bool Contains(uint64_t actor_id, uint64_t sequence) const;
  // The actor's highest stored sequence, 0 when none.
  uint64_t Highest(uint64_t actor_id) const;
  bool Knows(uint64_t actor_id) const { return ranges_.contains(actor_id); }
  size_t actors() const { return ranges_.size(); }

 private:
  struct Range {
    uint64_t first, last;
  };
  std::unordered_map<uint64_t, std::vector<Range>> ranges_;
};

// Where a batch's sequence stands for its session.
enum class Admission {
  kAdmit,        // above the stored cursor and within the window: validate and store
  kDuplicate,    // stored already: acknowledged again, not stored
  kBehind,       // at or below the stored cursor but never stored: can no longer be stored
  kOutOfWindow,  // more than window above the session's cursor: refused, moves nothing
};
// stored: the actor's highest stored (or staged) sequence; stored_contains: whether sequence is
// one of its stored batches; cursor: the session's. REQUIRES sequence >= 1.
Admission Admit(uint64_t sequence, uint64_t stored, bool stored_contains, uint64_t cursor,
                uint64_t window);

}  // namespace mimic::learner
