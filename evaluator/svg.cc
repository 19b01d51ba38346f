#include "evaluator/svg.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <functional>

namespace mimic::evaluator {
namespace {

std::string Escape(std::string_view text) {
  std::string out;
  for (char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

// A few round tick values covering [0, hi].
std::vector<double> Ticks(double hi) {
  if (!(hi > 0)) return {0.0};
  const double raw = hi / 4;
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  double step = magnitude;
  for (double m : {1.0, 2.0, 2.5, 5.0, 10.0}) {
    step = m * magnitude;
    if (step >= raw) break;
  }
  std::vector<double> ticks;
  for (double t = 0; t <= hi * 1.0001; t += step) ticks.push_back(t);
  return ticks;
}

// Tick labels a person reads at a glance: 480k and 1.2M rather than 4.8e+05 and 1.2e+06.
std::string Number(double v) {
  const double a = std::fabs(v);
  const auto trimmed = [](double x) { return fmt::format("{:g}", std::round(x * 100) / 100); };
  if (a >= 1e9) return trimmed(v / 1e9) + "G";
  if (a >= 1e6) return trimmed(v / 1e6) + "M";
  if (a >= 1e4) return trimmed(v / 1e3) + "k";
  if (v != 0 && a < 1e-2) return fmt::format("{:.2g}", v);
  return fmt::format("{:g}", std::round(v * 1000) / 1000);
}

// The 95% Wilson interval of a rate of k successes in n, in percent.
std::pair<double, double> WilsonPct(int k, int n) {
  if (n <= 0) return {0.0, 0.0};
  constexpr double z = 1.959963984540054;
  const double p = static_cast<double>(k) / n, nn = static_cast<double>(n);
  const double centre = (p + z * z / (2 * nn)) / (1 + z * z / nn);
  const double half = z * std::sqrt(p * (1 - p) / nn + z * z / (4 * nn * nn)) / (1 + z * z / nn);
  return {100.0 * std::max(0.0, centre - half), 100.0 * std::min(1.0, centre + half)};
}

std::string Header(double width, double height) {
  return fmt::format(
      "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
      "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{0}\" height=\"{1}\" "
      "viewBox=\"0 0 {0} {1}\" font-family=\"sans-serif\" font-size=\"12\">\n"
      "<rect width=\"{0}\" height=\"{1}\" fill=\"white\"/>\n",
      width, height);
}

std::string Text(double x, double y, std::string_view text, std::string_view extra = "") {
  return fmt::format("<text x=\"{:.1f}\" y=\"{:.1f}\"{}{}>{}</text>\n", x, y,
                     extra.empty() ? "" : " ", extra, Escape(text));
}

std::string Polyline(const std::vector<std::pair<double, double>>& points, std::string_view style) {
  std::string d;
  for (const auto& [x, y] : points) d += fmt::format("{:.1f},{:.1f} ", x, y);
  if (!d.empty()) d.pop_back();
  return fmt::format("<polyline points=\"{}\" fill=\"none\" {}/>\n", d, style);
}

// One panel of the learning curve: a frame, ticks, and one line per series.
struct Series {
  std::string label;
  std::string colour;
  bool dashed = false;  // train dashed, held-out solid
  std::function<std::optional<double>(const EvalRecord&)> value;
  std::string Stroke() const {
    return fmt::format("stroke=\"{}\" stroke-width=\"2\"{}", colour,
                       dashed ? " stroke-dasharray=\"6,4\"" : "");
  }
};

// A horizontal reference line across a panel (the teacher's rate, the paper's figure).
struct Reference {
  double value = 0;
  std::string label;
  std::string colour;
  std::string dash;
};

std::string Panel(
    const std::vector<EvalRecord>& records, double top, std::string_view title,
    const std::vector<Series>& series, std::optional<double> y_max, bool label_rounds = false,
    const std::function<std::optional<std::pair<double, double>>(const EvalRecord&)>& band = {},
    const std::vector<Reference>& references = {}) {
  constexpr double kLeft = 70, kWidth = 600, kHeight = 160;
  double x_hi = 0, y_hi = y_max.value_or(0);
  for (const EvalRecord& r : records) {
    x_hi = std::max(x_hi, static_cast<double>(r.samples_seen));
    if (!y_max) {
      for (const Series& s : series) {
        if (auto v = s.value(r); v && std::isfinite(*v)) y_hi = std::max(y_hi, *v * 1.1);
      }
    }
  }
  if (x_hi <= 0) x_hi = 1;
  if (y_hi <= 0) y_hi = 1;
  const auto px = [&](double x) { return kLeft + kWidth * x / x_hi; };
  const auto py = [&](double y) { return top + kHeight - kHeight * y / y_hi; };

  std::string out = fmt::format("<g class=\"panel\">\n");
  out += Text(kLeft, top - 8, title, "font-weight=\"bold\"");
  out += fmt::format(
      "<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"none\" stroke=\"#888\"/>\n",
      kLeft, top, kWidth, kHeight);
  for (double t : Ticks(y_hi)) {
    out += fmt::format("<line x1=\"{}\" y1=\"{:.1f}\" x2=\"{}\" y2=\"{:.1f}\" stroke=\"#eee\"/>\n",
                       kLeft, py(t), kLeft + kWidth, py(t));
    out += Text(kLeft - 6, py(t) + 4, Number(t), "text-anchor=\"end\"");
  }
  for (double t : Ticks(x_hi)) {
    out += Text(px(t), top + kHeight + 14, Number(t), "text-anchor=\"middle\"");
  }
  // The 95% interval of each point, as a shaded band under the line.
  if (band) {
    std::vector<std::pair<double, double>> upper, lower;
    for (const EvalRecord& r : records) {
      if (auto b = band(r)) {
        const double x = px(static_cast<double>(r.samples_seen));
        upper.push_back({x, py(b->second)});
        lower.push_back({x, py(b->first)});
      }
    }
    if (upper.size() == 1) {  // one point: an error bar
      out += fmt::format(
          "<line class=\"interval\" x1=\"{0:.1f}\" y1=\"{1:.1f}\" x2=\"{0:.1f}\" y2=\"{2:.1f}\" "
          "stroke=\"{3}\" stroke-opacity=\"0.5\" stroke-width=\"6\"/>\n",
          upper[0].first, upper[0].second, lower[0].second, series.front().colour);
    } else if (!upper.empty()) {
      std::string d;
      for (const auto& [x, y] : upper) d += fmt::format("{:.1f},{:.1f} ", x, y);
      for (auto it = lower.rbegin(); it != lower.rend(); ++it) {
        d += fmt::format("{:.1f},{:.1f} ", it->first, it->second);
      }
      d.pop_back();
      out += fmt::format(
          "<polygon class=\"interval\" points=\"{}\" fill=\"{}\" "
          "fill-opacity=\"0.18\" stroke=\"none\"/>\n",
          d, series.front().colour);
    }
  }
  for (const Reference& ref : references) {
    const double y = py(std::clamp(ref.value, 0.0, y_hi));
    out += fmt::format(
        "<line class=\"reference\" x1=\"{}\" y1=\"{:.1f}\" x2=\"{}\" y2=\"{:.1f}\" "
        "stroke=\"{}\" stroke-width=\"1.5\" stroke-dasharray=\"{}\"/>\n",
        kLeft, y, kLeft + kWidth, y, ref.colour, ref.dash);
    // Labelled outside the frame, right of it, so it never sits on the data.
    out += Text(kLeft + kWidth + 4, y + 4, ref.label,
                fmt::format("font-size=\"10\" fill=\"{}\"", ref.colour));
  }
  // DAgger: a dashed line at each round's snapshot, labelled in the top panel "R k" for the one
  // trained through round k (R0: behaviour cloning), as deploy/dagger_table.py's rows.
  uint32_t round = 0;
  for (const EvalRecord& r : records) {
    if (r.dagger_round <= round) continue;
    round = r.dagger_round;
    const double x = px(static_cast<double>(r.samples_seen));
    out += fmt::format(
        "<line class=\"round\" x1=\"{:.1f}\" y1=\"{}\" x2=\"{:.1f}\" y2=\"{}\" stroke=\"#999\" "
        "stroke-dasharray=\"3,3\"/>\n",
        x, top, x, top + kHeight);
    if (label_rounds) {
      // Left of the line at the right edge, so the label stays inside the panel.
      const bool at_edge = x > kLeft + kWidth - 24;
      out += Text(at_edge ? x - 2 : x + 2, top + kHeight - 4, fmt::format("R{}", round - 1),
                  at_edge ? "font-size=\"10\" fill=\"#666\" text-anchor=\"end\""
                          : "font-size=\"10\" fill=\"#666\"");
    }
  }
  // The legend sits above the frame, right-aligned on the title's line: clear of the data.
  double legend_x = kLeft + kWidth;
  for (auto it = series.rbegin(); it != series.rend(); ++it) {
    std::vector<std::pair<double, double>> points;
    for (const EvalRecord& r : records) {
      if (auto v = it->value(r); v && std::isfinite(*v)) {
        points.push_back({px(static_cast<double>(r.samples_seen)), py(*v)});
      }
    }
    if (points.size() == 1) {
      out += fmt::format("<circle cx=\"{:.1f}\" cy=\"{:.1f}\" r=\"3\" fill=\"{}\"/>\n",
                         points[0].first, points[0].second, it->colour);
    } else if (!points.empty()) {
      out += Polyline(points, it->Stroke());
    }
    out += Text(legend_x, top - 8, it->label, "text-anchor=\"end\"");
    const double line_end = legend_x - 7.0 * static_cast<double>(it->label.size()) - 6;
    out += fmt::format("<line x1=\"{:.1f}\" y1=\"{:.1f}\" x2=\"{:.1f}\" y2=\"{:.1f}\" {}/>\n",
                       line_end - 24, top - 12, line_end, top - 12, it->Stroke());
    legend_x = line_end - 40;
  }
  out += "</g>\n";
  return out;
}

// A colour per outcome; none of them green, the field is.
const char* OutcomeColour(world::TrialStatus s) {
  switch (s) {
    case world::TrialStatus::kGoal:
      return "#1f77b4";
    case world::TrialStatus::kCapturedByDefense:
      return "#d62728";
    case world::TrialStatus::kOutOfBounds:
      return "#f5c400";
    case world::TrialStatus::kOutOfTime:
      return "#9467bd";
    default:
      return "#ffffff";
  }
}

std::string_view Outcome(world::TrialStatus s) {
  switch (s) {
    case world::TrialStatus::kGoal: return "goal";
    case world::TrialStatus::kCapturedByDefense: return "captured";
    case world::TrialStatus::kOutOfBounds: return "out of bounds";
    case world::TrialStatus::kOutOfTime: return "out of time";
    default: return "unfinished";
  }
}

}  // namespace

std::string LearningCurveSvg(const std::vector<EvalRecord>& unsorted,
                             const CurveReferences& references) {
  std::vector<EvalRecord> records = unsorted;
  std::stable_sort(records.begin(), records.end(), [](const EvalRecord& a, const EvalRecord& b) {
    return a.samples_seen < b.samples_seen;
  });
  const auto loss = [](bool heldout, bool softmax) {
    return [=](const EvalRecord& r) -> std::optional<double> {
      const auto& l = heldout ? r.heldout : r.train;
      if (!l) return std::nullopt;
      return softmax ? l->softmax_loss : l->euclidean_loss;
    };
  };
  std::string out = Header(790, 660);
  out += Text(70, 24, "mimic: learning curve against training samples",
              "font-size=\"15\" font-weight=\"bold\"");
  if (records.empty()) out += Text(70, 44, "no evaluations yet");
  std::vector<Reference> lines;
  if (references.teacher_goal_pct) {
    lines.push_back(
        {*references.teacher_goal_pct,
         fmt::format("{} {:.1f}%", references.teacher_label, *references.teacher_goal_pct), "#555",
         "8,3"});
  }
  if (references.paper_goal_pct) {
    lines.push_back({*references.paper_goal_pct,
                     fmt::format("{} {:.1f}%", references.paper_label, *references.paper_goal_pct),
                     "#9467bd", "2,3"});
  }
  out += Panel(
      records, 60, "goal % (greedy mimic policy; band: 95% interval of each evaluation's trials)",
      {{"goal %", "#2ca02c", false,
        [](const EvalRecord& r) -> std::optional<double> { return r.summary.goal_pct(); }}},
      100.0, /*label_rounds=*/true,
      [](const EvalRecord& r) -> std::optional<std::pair<double, double>> {
        if (r.summary.trials <= 0) return std::nullopt;
        return WilsonPct(r.summary.goals, r.summary.trials);
      },
      lines);
  out += Panel(records, 260, "softmax loss (actions)",
               {{"held-out", "#1f77b4", false, loss(true, true)},
                {"train", "#1f77b4", true, loss(false, true)}},
               std::nullopt);
  out += Panel(records, 460, "euclidean loss (parameters)",
               {{"held-out", "#d62728", false, loss(true, false)},
                {"train", "#d62728", true, loss(false, false)}},
               std::nullopt);
  out += Text(370, 650, "training samples seen", "text-anchor=\"middle\"");
  out += "</svg>\n";
  return out;
}

void PathRecorder::OnStep(const world::WorldState& s) {
  if (count_ <= 0) return;
  current_.agent.push_back(s.self.pos);
  current_.ball.push_back(s.ball.pos);
  if (s.num_opponents > 0) current_.keeper.push_back(s.opponents[0].pos);
}

void PathRecorder::OnEnd(const world::WorldState& s, world::TrialStatus status, int steps) {
  const int trial = trials_++;
  if (count_ <= 0) return;
  OnStep(s);
  current_.status = status;
  current_.steps = steps;
  current_.trial = trial;
  auto& kept = by_outcome_[std::min<size_t>(static_cast<size_t>(status), by_outcome_.size() - 1)];
  if (static_cast<int>(kept.size()) < count_) kept.push_back(std::move(current_));
  current_ = TrialPath();
}

std::vector<TrialPath>& PathRecorder::paths() {
  // The first of each outcome, then the earliest of the rest, until count_; in the order played.
  std::vector<const TrialPath*> chosen;
  for (const auto& kept : by_outcome_) {
    if (!kept.empty() && static_cast<int>(chosen.size()) < count_) chosen.push_back(&kept.front());
  }
  std::vector<const TrialPath*> rest;
  for (const auto& kept : by_outcome_) {
    for (size_t i = 1; i < kept.size(); ++i) rest.push_back(&kept[i]);
  }
  std::sort(rest.begin(), rest.end(),
            [](const TrialPath* a, const TrialPath* b) { return a->trial < b->trial; });
  for (const TrialPath* t : rest) {
    if (static_cast<int>(chosen.size()) >= count_) break;
    chosen.push_back(t);
  }
  std::sort(chosen.begin(), chosen.end(),
            [](const TrialPath* a, const TrialPath* b) { return a->trial < b->trial; });
  sample_.clear();
  for (const TrialPath* t : chosen) sample_.push_back(*t);
  return sample_;
}

std::string TrialsSvg(const std::vector<TrialPath>& trials, std::string_view title) {
  // The attacking half, x in [-2, 57.5], y in [-36, 36]; 10 px per metre, y down as on the
  // soccer monitor.
  constexpr double kScale = 10, kX0 = -2, kY0 = -36, kTop = 40;
  const auto px = [](double x) { return (x - kX0) * kScale; };
  const auto py = [](double y) { return kTop + (y - kY0) * kScale; };
  const auto rect = [&](double x0, double y0, double x1, double y1, std::string_view style) {
    return fmt::format("<rect x=\"{:.1f}\" y=\"{:.1f}\" width=\"{:.1f}\" height=\"{:.1f}\" {}/>\n",
                       px(x0), py(y0), (x1 - x0) * kScale, (y1 - y0) * kScale, style);
  };
  const double width = px(57.5) + 270;  // room for the legend
  const double height = py(36) + 10;
  std::string out = Header(width, height);
  out += Text(10, 24, title, "font-size=\"15\" font-weight=\"bold\"");
  // The field: half-way line at x = 0, penalty and goal areas, the goal, the penalty spot.
  const std::string line = "fill=\"none\" stroke=\"white\" stroke-width=\"2\"";
  out += rect(kX0, kY0, 57.5, 36, "fill=\"#3a8f3a\"");
  out += rect(0, -34, 52.5, 34, line);
  out += rect(52.5 - 16.5, -20.16, 52.5, 20.16, line);
  out += rect(52.5 - 5.5, -9.16, 52.5, 9.16, line);
  out += rect(52.5, -7.01, 54.5, 7.01, "fill=\"#ddd\" stroke=\"white\" stroke-width=\"2\"");
  out += fmt::format("<circle cx=\"{:.1f}\" cy=\"{:.1f}\" r=\"2\" fill=\"white\"/>\n", px(41.5), py(0));
  out += fmt::format("<path d=\"M {:.1f} {:.1f} A {:.1f} {:.1f} 0 0 1 {:.1f} {:.1f}\" {}/>\n", px(0),
                     py(-9.15), 9.15 * kScale, 9.15 * kScale, px(0), py(9.15), line);

  const auto points = [&](const std::vector<Vec2>& path) {
    std::vector<std::pair<double, double>> p;
    for (const Vec2& v : path) p.push_back({px(v.x), py(v.y)});
    return p;
  };
  // Paths that leave the picture (a ball kicked out, an agent running off) are cut at its edge.
  out += fmt::format("<defs><clipPath id=\"field\">{}</clipPath></defs>\n",
                     rect(kX0, kY0, 57.5, 36, "fill=\"none\""));
  out += "<g clip-path=\"url(#field)\">\n";
  for (size_t i = 0; i < trials.size(); ++i) {
    const TrialPath& t = trials[i];
    const std::string colour = OutcomeColour(t.status);
    out += fmt::format("<g class=\"trial\" data-outcome=\"{}\">\n", Outcome(t.status));
    if (!t.keeper.empty()) {
      out += Polyline(points(t.keeper),
                      "stroke=\"" + colour + "\" stroke-width=\"1.5\" stroke-dasharray=\"1,3\"");
    }
    out += Polyline(points(t.ball), "stroke=\"" + colour + "\" stroke-width=\"1.5\" stroke-dasharray=\"5,3\"");
    out += Polyline(points(t.agent), "stroke=\"" + colour + "\" stroke-width=\"2\"");
    if (!t.agent.empty()) {
      out += fmt::format("<circle cx=\"{:.1f}\" cy=\"{:.1f}\" r=\"4\" fill=\"none\" stroke=\"{}\"/>\n",
                         px(t.agent.front().x), py(t.agent.front().y), colour);
    }
    if (!t.ball.empty()) {
      const double x = px(t.ball.back().x), y = py(t.ball.back().y);
      out += fmt::format(
          "<path d=\"M {:.1f} {:.1f} l 8 8 m 0 -8 l -8 8\" stroke=\"{}\" stroke-width=\"2.5\"/>\n",
          x - 4, y - 4, colour);
    }
    out += "</g>\n";
  }
  out += "</g>\n";
  const double legend_x = px(57.5) + 16;
  out += Text(legend_x, 60, "agent: solid, ball: dashed,");
  out += Text(legend_x, 76, "keeper: dotted; o start, x ball's end");
  // The outcomes, each in its colour: the sample shows every one that happened.
  double ly = 104;
  for (world::TrialStatus s : {world::TrialStatus::kGoal, world::TrialStatus::kCapturedByDefense,
                               world::TrialStatus::kOutOfBounds, world::TrialStatus::kOutOfTime}) {
    out += fmt::format(
        "<rect class=\"outcome\" x=\"{:.1f}\" y=\"{:.1f}\" width=\"20\" height=\"8\" "
        "fill=\"{}\"/>\n",
        legend_x, ly - 8, OutcomeColour(s));
    out += Text(legend_x + 26, ly, Outcome(s));
    ly += 18;
  }
  ly += 10;
  for (const TrialPath& t : trials) {
    out += fmt::format(
        "<line x1=\"{:.1f}\" y1=\"{:.1f}\" x2=\"{:.1f}\" y2=\"{:.1f}\" stroke=\"{}\" "
        "stroke-width=\"3\"/>\n",
        legend_x, ly - 4, legend_x + 20, ly - 4, OutcomeColour(t.status));
    out += Text(legend_x + 26, ly,
                fmt::format("trial {}: {} ({} steps)", t.trial + 1, Outcome(t.status), t.steps));
    ly += 20;
  }
  if (trials.empty()) out += Text(legend_x, ly, "no trials recorded");
  out += "</svg>\n";
  return out;
}

}  // namespace mimic::evaluator
