#include "learner/sessions.h"

#include <algorithm>
#include <cassert>

namespace mimic::learner {

SessionTable::SessionTable(const SessionOptions& options)
    : options_(options), ids_(std::random_device{}()) {}

uint64_t SessionTable::NewId() {
  uint64_t id = 0;
  while (id == 0) id = ids_();
  return id;
}

void SessionTable::Erase(uint64_t actor_id) {
  const auto it = by_actor_.find(actor_id);
  if (it == by_actor_.end()) return;
  by_route_.erase(it->second.routing_id);
  by_actor_.erase(it);
}

SessionTable::OpenResult SessionTable::Open(const std::string& routing_id, uint64_t actor_id,
                                            const Peer& peer, uint64_t stored_cursor,
                                            Clock::TimePoint now) {
  OpenResult result;
  if (const auto route = by_route_.find(routing_id);
      route != by_route_.end() && route->second != actor_id) {
    Erase(route->second);
  }
  const auto fresh = [&] {
    Session s;
    s.id = NewId();
    s.actor_id = actor_id;
    s.routing_id = routing_id;
    s.peer = peer;
    s.opened = now;
    s.last_heard = now;
    s.cursor = stored_cursor;
    return s;
  };
  auto it = by_actor_.find(actor_id);
  if (it == by_actor_.end()) {
    if (by_actor_.size() >= options_.max_sessions) {
      result.outcome = Outcome::kFull;
      return result;
    }
    it = by_actor_.emplace(actor_id, fresh()).first;
    by_route_[routing_id] = actor_id;
    result.session = &it->second;
    return result;
  }
  Session& current = it->second;
  if (current.routing_id == routing_id || current.peer.SameProcess(peer)) {
    // The same process: a fresh socket after an ack timeout, or a Hello again after a lost reply.
    // It keeps its session (id and cursor), now on this connection.
    by_route_.erase(current.routing_id);
    current.routing_id = routing_id;
    current.peer = peer;
    current.last_heard = now;
    by_route_[routing_id] = actor_id;
    result.outcome = Outcome::kResumed;
    result.session = &current;
    return result;
  }
  result.previous = current;
  if (Live(current, now)) {
    result.outcome = Outcome::kConflict;
    return result;
  }
  // The other process has been silent for the timeout: it is taken to be gone.
  by_route_.erase(current.routing_id);
  current = fresh();
  by_route_[routing_id] = actor_id;
  result.outcome = Outcome::kTakenOver;
  result.session = &current;
  return result;
}

Session* SessionTable::Find(const std::string& routing_id) {
  const auto route = by_route_.find(routing_id);
  if (route == by_route_.end()) return nullptr;
  const auto it = by_actor_.find(route->second);
  return it == by_actor_.end() ? nullptr : &it->second;
}

const Session* SessionTable::FindActor(uint64_t actor_id) const {
  const auto it = by_actor_.find(actor_id);
  return it == by_actor_.end() ? nullptr : &it->second;
}

const Session* SessionTable::FindProcess(const Peer& peer) const {
  if (peer.instance == 0) return nullptr;  // without an instance, processes are not told apart
  for (const auto& [actor_id, session] : by_actor_) {
    if (session.peer.SameProcess(peer)) return &session;
  }
  return nullptr;
}

void SessionTable::Heard(const std::string& routing_id, Clock::TimePoint now) {
  if (Session* s = Find(routing_id)) s->last_heard = now;
}

bool SessionTable::End(const std::string& routing_id) {
  const auto route = by_route_.find(routing_id);
  if (route == by_route_.end()) return false;
  Erase(route->second);
  return true;
}

std::vector<Session> SessionTable::Expire(Clock::TimePoint now) {
  std::vector<Session> lapsed;
  for (auto it = by_actor_.begin(); it != by_actor_.end();) {
    if (Live(it->second, now)) {
      ++it;
      continue;
    }
    by_route_.erase(it->second.routing_id);
    lapsed.push_back(std::move(it->second));
    it = by_actor_.erase(it);
  }
  if (!lapsed.empty() && by_actor_.size() < by_actor_.bucket_count() / 4) {
    // A flood of short sessions is over: give its buckets back too.
    by_actor_.rehash(0);
    by_route_.rehash(0);
  }
  return lapsed;
}

void StoredBatches::Add(uint64_t actor_id, uint64_t sequence) {
  std::vector<Range>& ranges = ranges_[actor_id];
  assert(ranges.empty() || sequence > ranges.back().last);
  if (!ranges.empty() && sequence == ranges.back().last + 1) {
    ranges.back().last = sequence;
  } else {
    ranges.push_back({sequence, sequence});
  }
}

bool StoredBatches::Contains(uint64_t actor_id, uint64_t sequence) const {
  const auto it = ranges_.find(actor_id);
  if (it == ranges_.end()) return false;
  const std::vector<Range>& ranges = it->second;
  // The first range that ends at or after sequence.
  const auto r = std::lower_bound(ranges.begin(), ranges.end(), sequence,
                                  [](const Range& range, uint64_t s) { return range.last < s; });
  return r != ranges.end() && r->first <= sequence;
}

uint64_t StoredBatches::Highest(uint64_t actor_id) const {
  const auto it = ranges_.find(actor_id);
  return it == ranges_.end() || it->second.empty() ? 0 : it->second.back().last;
}

Admission Admit(uint64_t sequence, uint64_t stored, bool stored_contains, uint64_t cursor,
                uint64_t window) {
  if (sequence <= stored) return stored_contains ? Admission::kDuplicate : Admission::kBehind;
  const uint64_t base = std::max(stored, cursor);
  // Unsigned: sequence > base here unless the session answered above it (base >= sequence).
  if (sequence > base && sequence - base > window) return Admission::kOutOfWindow;
  return Admission::kAdmit;
}

}  // namespace mimic::learner
