// Compatibility with a real rcssserver 19.0.0: replays the golden traces recorded from it
// (tests/data/rcss19/, see its README) through Match and compares every fullstate A1 received,
// and every trainer reply, with what mimic produces for the same command sequence.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <string>
#include <vector>

#include "sim/protocol/match.h"

namespace mimic::protocol {
namespace {

namespace fs = std::filesystem;

const fs::path kTraceDir = "tests/data/rcss19";

soccer::ServerParams TraceParams() {
  // The command line in every trace header.
  soccer::ServerParams p;
  p.synch_mode = true;
  p.coach_w_referee = true;
  p.DisableNoise();
  p.fullstate_l = p.fullstate_r = true;
  return p;
}

struct Line {
  char kind;           // 'S' or 'R'
  std::string client;  // T, A1, B1
  std::string text;
};

struct Trace {
  std::string name;
  std::map<std::string, std::string> inits;  // client -> its init datagram
  std::vector<Line> lines;
};

Trace Load(const fs::path& path) {
  Trace t;
  t.name = path.stem().string();
  std::ifstream in(path);
  std::string s;
  const std::regex client_init(R"((A1|B1) = (\(init [^)]*\)(?: \(goalie\))?\)?))");
  while (std::getline(in, s)) {
    if (s.rfind("# clients:", 0) == 0) {
      for (std::sregex_iterator it(s.begin(), s.end(), client_init), end; it != end; ++it) {
        std::string init = (*it)[2];
        if (init.find("(goalie)") == std::string::npos && init.back() == ')' &&
            std::count(init.begin(), init.end(), '(') < std::count(init.begin(), init.end(), ')')) {
          init.pop_back();
        }
        t.inits[(*it)[1]] = init;
      }
      continue;
    }
    if (s.size() < 4 || (s[0] != 'S' && s[0] != 'R')) continue;
    const size_t sp = s.find(' ', 2);
    t.lines.push_back({s[0], s.substr(2, sp - 2), s.substr(sp + 1)});
  }
  return t;
}

// Numbers of a fullstate text, in order, for a tolerance comparison when the texts differ.
std::vector<double> Numbers(const std::string& text) {
  std::vector<double> out;
  const std::regex num(R"((^|[ (])(-?[0-9.]+(?:e[-+]?[0-9]+)?)(?=[ )]))");
  for (std::sregex_iterator it(text.begin(), text.end(), num), end; it != end; ++it) {
    out.push_back(std::stod((*it)[2]));
  }
  return out;
}

struct ReplayResult {
  int fullstates = 0;
  int exact = 0;
  int within_tolerance = 0;
  int trainer_replies = 0;
  int trainer_replies_equal = 0;
  std::vector<std::string> first_mismatches;
};

ReplayResult Replay(const Trace& t) {
  ReplayResult r;
  Match match(TraceParams(), 1);
  std::vector<Outgoing> out;
  std::map<std::string, sim::PlayerId> ids;
  for (const std::string who : {"A1", "B1"}) {
    auto it = t.inits.find(who);
    if (it == t.inits.end()) continue;
    auto id = match.ConnectPlayer(it->second + '\0', &out);
    EXPECT_TRUE(id.has_value()) << t.name << ": " << it->second;
    if (id) ids[who] = *id;
  }
  EXPECT_TRUE(match.ConnectTrainer(std::string("(init (version 15))") + '\0', &out));
  bool done = false, bye = false;
  match.HandleTrainer(std::string("(eye on)") + '\0', &out, &done);

  std::vector<std::string> trainer_replies;  // replies not yet matched with an R T line
  for (const Line& line : t.lines) {
    if (line.kind == 'S') {
      out.clear();
      if (line.client == "T") {
        match.HandleTrainer(line.text + '\0', &out, &done);
      } else if (ids.count(line.client)) {
        match.HandlePlayer(ids[line.client], line.text + '\0', &out, &done, &bye);
      }
      for (const Outgoing& o : out) {
        if (o.to == kTrainer && o.text.rfind("(hear", 0) != 0) trainer_replies.push_back(o.text);
      }
      continue;
    }
    if (line.client == "T") {
      ++r.trainer_replies;
      if (!trainer_replies.empty()) {
        std::string mine = trainer_replies.front();
        trainer_replies.erase(trainer_replies.begin());
        if (mine == line.text)
          ++r.trainer_replies_equal;
        else if (r.first_mismatches.size() < 5)
          r.first_mismatches.push_back("trainer: rcss " + line.text + " | mimic " + mine);
      }
      continue;
    }
    if (line.client != "A1" || line.text.rfind("(fullstate", 0) != 0) continue;
    // The first fullstate recorded was preceded by before_kick_off cycles: step once, as those did.
    out.clear();
    match.Step(&out);
    ++r.fullstates;
    const std::string mine = rcss::ToText(match.BuildFullstate(ids["A1"]));
    if (mine == line.text) {
      ++r.exact;
      ++r.within_tolerance;
      continue;
    }
    const std::vector<double> a = Numbers(line.text), b = Numbers(mine);
    bool close = a.size() == b.size();
    for (size_t i = 0; close && i < a.size(); ++i) close = std::fabs(a[i] - b[i]) <= 1e-3;
    if (close) ++r.within_tolerance;
    if (r.first_mismatches.size() < 5)
      r.first_mismatches.push_back("rcss  " + line.text + "\nmimic " + mine);
  }
  return r;
}

class TraceReplay : public ::testing::TestWithParam<std::string> {};

TEST_P(TraceReplay, MatchesRcssserver19) {
  const Trace t = Load(kTraceDir / (GetParam() + ".trace"));
  ASSERT_FALSE(t.lines.empty()) << "missing trace " << GetParam();
  const ReplayResult r = Replay(t);
  std::string detail;
  for (const auto& m : r.first_mismatches) detail += m + "\n";
  EXPECT_GT(r.fullstates, 10);
  // Every fullstate line as rcssserver printed it, byte for byte (docs/SIMULATOR.md). The
  // tolerance count says how far off a regression is: numbers within 1e-3 or not.
  EXPECT_EQ(r.exact, r.fullstates)
      << r.within_tolerance << " of " << r.fullstates << " within 1e-3\n"
      << detail;
  EXPECT_EQ(r.trainer_replies_equal, r.trainer_replies) << detail;
  RecordProperty("exact_fullstates", r.exact);
  if (std::getenv("MIMIC_TRACE_DETAIL")) std::printf("%s", detail.c_str());
  std::printf("%s: %d/%d fullstates byte-identical, %d/%d within 1e-3, %d/%d trainer replies\n",
              t.name.c_str(), r.exact, r.fullstates, r.within_tolerance, r.fullstates,
              r.trainer_replies_equal, r.trainer_replies);
}

std::vector<std::string> TraceNames() {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(kTraceDir)) {
    if (e.path().extension() == ".trace") names.push_back(e.path().stem().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

INSTANTIATE_TEST_SUITE_P(Rcss19, TraceReplay, ::testing::ValuesIn(TraceNames()),
                         [](const auto& param_info) { return param_info.param; });

}  // namespace
}  // namespace mimic::protocol
