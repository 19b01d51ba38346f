// The visual sensor against a real rcssserver 19.0.0: replays the captures of
// tests/data/rcss19/see/ (see its README) through Match and compares every see and sense_body
// each player got, in order, with what mimic sends for the same world at the same moments.
//
// rcssserver's see is deterministic with noise off, but for three draws: within the far lengths
// (a flag's or the ball's change fields, a player's number and, before protocol 18, its team,
// between 20 and 40 m, 40 and 60 m) it decides by a Bernoulli draw, and a client that sent
// (gaussian_see) gets Gaussian distances. An object where the two servers drew differently
// is accepted when its distance lies in such a band and everything both wrote agrees; distances
// of the Gaussian client must agree within 6 standard deviations of the difference. Every other
// object, and the objects' number and order, must be the same, byte for byte.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "sim/protocol/match.h"

namespace mimic::protocol {
namespace {

namespace fs = std::filesystem;

const fs::path kSeeDir = "tests/data/rcss19/see";

struct Line {
  char kind;  // 'S' or 'R'
  std::string client;
  std::string text;
};

std::vector<Line> Load(const fs::path& path) {
  std::vector<Line> lines;
  std::ifstream in(path);
  std::string s;
  while (std::getline(in, s)) {
    if (s.size() < 4 || (s[0] != 'S' && s[0] != 'R')) continue;
    const size_t sp = s.find(' ', 2);
    lines.push_back({s[0], s.substr(2, sp - 2), s.substr(sp + 1)});
  }
  return lines;
}

bool Starts(const std::string& s, const char* prefix) {
  return s.rfind(prefix, 0) == 0;
}

// One object of a see: its name ("(f c)", "(p \"A\" 2 goalie)") and the tokens after it.
struct Object {
  std::string name;
  std::vector<std::string> tokens;
  std::string text;
};

std::vector<Object> Objects(const std::string& see) {
  std::vector<Object> out;
  size_t i = see.find(' ', 5);  // after "(see T"
  while (i != std::string::npos && i < see.size()) {
    const size_t open = see.find('(', i);
    if (open == std::string::npos) break;
    const size_t name_end = see.find(')', open + 1);
    const size_t end = see.find(')', name_end + 1);
    Object o;
    o.text = see.substr(open, end - open + 1);
    o.name = see.substr(open + 1, name_end - open);
    std::string rest = see.substr(name_end + 1, end - name_end - 1);
    size_t p = 0;
    while (p < rest.size()) {
      while (p < rest.size() && rest[p] == ' ') ++p;
      const size_t q = rest.find(' ', p);
      const std::string tok = rest.substr(p, q == std::string::npos ? q : q - p);
      if (!tok.empty()) o.tokens.push_back(tok);
      if (q == std::string::npos) break;
      p = q;
    }
    out.push_back(o);
    i = end + 1;
  }
  return out;
}

// The coarse kind of a name: what stays when a draw hides the number or the team.
std::string Kind(const std::string& name) {
  if (Starts(name, "(p")) return "(p";
  return name;
}

struct Tally {
  int messages = 0;
  int identical_messages = 0;
  int objects = 0;
  int identical_objects = 0;
  int drawn_objects = 0;     // accepted: rcssserver and mimic drew differently within a band
  int gaussian_objects = 0;  // accepted: Gaussian distances within the bound
  int sense_bodies = 0;
  int identical_sense_bodies = 0;
  std::vector<std::string> mismatches;
};

bool InBand(double d, bool gaussian) {
  // The far-length bands of flags, ball and players (20-40 m) and, before protocol 18, of the
  // team (40-60 m); the Gaussian client's noisy distance decides, so its band is wider.
  const double slack = gaussian ? 0.1 * d : 0.0;
  return d >= 20.0 - slack && d <= 60.0 + slack;
}

void CompareSee(const std::string& client, bool gaussian, const std::string& rcss,
                const std::string& mimic, Tally* t) {
  ++t->messages;
  if (rcss == mimic) ++t->identical_messages;
  const auto a = Objects(rcss), b = Objects(mimic);
  const auto fail = [&](const std::string& why) {
    if (t->mismatches.size() < 12)
      t->mismatches.push_back(client + ": " + why + "\n  rcss  " + rcss + "\n  mimic " + mimic);
  };
  if (rcss.substr(0, rcss.find(' ', 5)) != mimic.substr(0, mimic.find(' ', 5))) {
    fail("time");
    return;
  }
  if (a.size() != b.size()) {
    fail("object count " + std::to_string(a.size()) + " vs " + std::to_string(b.size()));
    return;
  }
  for (size_t i = 0; i < a.size(); ++i) {
    ++t->objects;
    const Object& r = a[i];
    const Object& m = b[i];
    if (r.text == m.text) {
      ++t->identical_objects;
      continue;
    }
    // Low view quality writes the direction alone; the draws then show in the name only.
    const bool low = r.tokens.size() == 1 || m.tokens.size() == 1;
    const size_t dir = low ? 0 : 1;
    if (Kind(r.name) != Kind(m.name) || r.tokens.size() <= dir || m.tokens.size() <= dir ||
        r.tokens[dir] != m.tokens[dir]) {
      fail("object " + r.text + " vs " + m.text);
      return;
    }
    // A draw changes what is written (the change fields, the number, the team), never a value.
    const bool other_draw = r.name != m.name || r.tokens.size() != m.tokens.size();
    if (low) {
      if (!other_draw || r.tokens.size() != m.tokens.size()) {
        fail("object " + r.text + " vs " + m.text);
        return;
      }
      ++t->drawn_objects;
      continue;
    }
    const double dr = std::stod(r.tokens[0]), dm = std::stod(m.tokens[0]);
    if (gaussian) {
      // sd = actual * (rate + focus rate): 0.025 for the ball and players, 0.0025 for landmarks.
      const bool landmark = Starts(r.name, "(f") || Starts(r.name, "(g");
      const double sd = dm * (landmark ? 0.0025 : 0.025);
      const bool line = Starts(r.name, "(l");
      if (line ? r.tokens[0] != m.tokens[0]
               : std::fabs(dr - dm) > 6.0 * std::sqrt(2.0) * sd + 0.1) {
        fail("gaussian distance " + r.text + " vs " + m.text);
        return;
      }
      ++t->gaussian_objects;
      continue;
    }
    if (!other_draw || r.tokens[0] != m.tokens[0] || !InBand(dm, false)) {
      fail("object " + r.text + " vs " + m.text);
      return;
    }
    ++t->drawn_objects;
  }
}

struct Replay {
  Tally tally;
  bool complete = false;
};

// Replays one capture with `pre_steps` steps before the first client (rcssserver's timers run
// from its start, so the cycle phase at the first init is not in the capture).
Replay ReplayCapture(const std::vector<Line>& lines, int pre_steps) {
  soccer::ServerParams params;
  params.synch_mode = true;
  params.coach_w_referee = true;
  params.DisableNoise();
  params.player.allow_mult_default_type = true;  // as the capture's command line
  Match match(params, 1);
  std::vector<Outgoing> out;
  for (int i = 0; i < pre_steps; ++i) match.Step(&out);
  std::map<std::string, std::string> pending_init;
  std::map<std::string, sim::PlayerId> ids;
  std::map<sim::PlayerId, std::string> names;
  std::map<std::string, uint64_t> connect_step, sense_bodies;
  std::map<std::string, std::vector<std::string>> recorded, mine;
  std::map<std::string, bool> gaussian;
  bool trainer = false;
  const auto collect = [&] {
    for (const Outgoing& o : out) {
      auto it = names.find(o.to);
      if (it == names.end()) continue;
      if (Starts(o.text, "(see ") || Starts(o.text, "(sense_body ")) {
        mine[it->second].push_back(o.text);
      }
    }
    out.clear();
  };
  for (const Line& l : lines) {
    bool done = false, bye = false;
    if (l.kind == 'S') {
      if (l.client == "T") {
        if (!trainer) {
          trainer = match.ConnectTrainer(l.text + '\0', &out);
        } else {
          match.HandleTrainer(l.text + '\0', &out, &done);
        }
      } else if (Starts(l.text, "(init ")) {
        pending_init[l.client] = l.text;
      } else if (ids.count(l.client)) {
        if (l.text.find("(gaussian_see)") != std::string::npos) gaussian[l.client] = true;
        if (l.text != "(bye)") match.HandlePlayer(ids[l.client], l.text + '\0', &out, &done, &bye);
      }
      collect();
      continue;
    }
    if (l.client == "T") continue;
    if (Starts(l.text, "(init ")) {
      out.clear();
      const auto id = match.ConnectPlayer(pending_init[l.client] + '\0', &out);
      if (!id) return {};
      ids[l.client] = *id;
      names[*id] = l.client;
      connect_step[l.client] = match.world().steps();
      out.clear();
      continue;
    }
    if (Starts(l.text, "(sense_body ")) {
      const uint64_t step = connect_step[l.client] + ++sense_bodies[l.client];
      if (step > match.world().steps()) {
        match.Step(&out);
        match.CycleMessages(&out);
        collect();
      }
      recorded[l.client].push_back(l.text);
    } else if (Starts(l.text, "(see ")) {
      recorded[l.client].push_back(l.text);
    }
  }
  if (std::getenv("MIMIC_SEE_DEBUG")) {
    for (const auto& [client, texts] : recorded) {
      std::string a, b;
      for (const auto& x : texts)
        a += x.substr(1, 4) + x.substr(x.find(' '), x.find(' ', x.find(' ') + 1) - x.find(' ')) +
             ",";
      for (const auto& x : mine[client])
        b += x.substr(1, 4) + x.substr(x.find(' '), x.find(' ', x.find(' ') + 1) - x.find(' ')) +
             ",";
      std::printf("%s\n rcss  %s\n mimic %s\n", client.c_str(), a.substr(0, 300).c_str(),
                  b.substr(0, 300).c_str());
    }
  }
  Replay r;
  r.complete = true;
  for (const auto& [client, texts] : recorded) {
    const std::vector<std::string>& m = mine[client];
    for (size_t i = 0; i < texts.size(); ++i) {
      if (i >= m.size()) {
        r.tally.mismatches.push_back(client + ": mimic sent fewer messages than " +
                                     std::to_string(texts.size()));
        r.complete = false;
        break;
      }
      const bool see = Starts(texts[i], "(see ");
      if (see != Starts(m[i], "(see ")) {
        r.tally.mismatches.push_back(client + " message " + std::to_string(i) +
                                     ": kind differs\n  rcss  " + texts[i] + "\n  mimic " + m[i]);
        r.complete = false;
        break;
      }
      if (see) {
        CompareSee(client, gaussian[client], texts[i], m[i], &r.tally);
      } else {
        ++r.tally.sense_bodies;
        if (texts[i] == m[i]) {
          ++r.tally.identical_sense_bodies;
        } else if (r.tally.mismatches.size() < 12) {
          r.tally.mismatches.push_back(client + " sense_body\n  rcss  " + texts[i] + "\n  mimic " +
                                       m[i]);
        }
      }
    }
  }
  return r;
}

class SeeReplay : public ::testing::TestWithParam<std::string> {};

TEST_P(SeeReplay, MatchesRcssserver19) {
  const auto lines = Load(kSeeDir / (GetParam() + ".capture"));
  ASSERT_GT(lines.size(), 100u) << "missing capture " << GetParam();
  // The phase of rcssserver's 300 ms timer period at the first init is not recorded: one of the
  // three must give every message.
  int matched = -1;
  std::string detail;
  for (int phase = 0; phase < 3 && matched < 0; ++phase) {
    const Replay r = ReplayCapture(lines, phase);
    const Tally& t = r.tally;
    if (r.complete && t.mismatches.empty()) {
      matched = phase;
      std::printf(
          "%s (phase %d): %d sees (%d byte-identical), %d objects: %d identical, %d drawn "
          "differently in a far-length band, %d Gaussian within bounds; %d/%d sense_body "
          "identical\n",
          GetParam().c_str(), phase, t.messages, t.identical_messages, t.objects,
          t.identical_objects, t.drawn_objects, t.gaussian_objects, t.identical_sense_bodies,
          t.sense_bodies);
      EXPECT_GT(t.messages, 200);
      EXPECT_EQ(t.identical_sense_bodies, t.sense_bodies);
      RecordProperty("identical_objects", t.identical_objects);
    } else {
      detail += "phase " + std::to_string(phase) + ":\n";
      for (const auto& m : t.mismatches) detail += m + "\n";
    }
  }
  EXPECT_GE(matched, 0) << detail;
}

std::vector<std::string> Captures() {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(kSeeDir)) {
    if (e.path().extension() == ".capture") names.push_back(e.path().stem().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

INSTANTIATE_TEST_SUITE_P(Rcss19, SeeReplay, ::testing::ValuesIn(Captures()),
                         [](const auto& param_info) { return param_info.param; });

}  // namespace
}  // namespace mimic::protocol
