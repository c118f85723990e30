// SPDX-License-Identifier: MIT
#include "curio/agent/learning.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <set>
#include <utility>

#include "curio/core/plot.h"

namespace curio::agent {
namespace {

constexpr std::array<std::pair<TeachingMode, std::string_view>, 3> kModes{{
    {TeachingMode::kTutorDriven, "tutor_driven"},
    {TeachingMode::kTutorAssisted, "tutor_assisted"},
    {TeachingMode::kAutonomous, "autonomous"},
}};

Spread SpreadOf(std::vector<double> v) {
  Spread s;
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  s.median = n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
  double sum = 0.0;
  for (double x : v) sum += x;
  s.mean = sum / static_cast<double>(n);
  return s;
}

std::string Label(TeachingMode m) {
  std::string s(TeachingModeName(m));
  std::replace(s.begin(), s.end(), '_', '-');
  return s;
}

std::set<std::string> ConceptsOf(const std::vector<ModeSummary>& summary) {
  std::set<std::string> out;
  for (const auto& m : summary)
    for (const auto& p : m.points)
      for (const auto& [c, s] : p.by_concept) out.insert(c);
  return out;
}

}  // namespace

std::string_view TeachingModeName(TeachingMode m) {
  for (const auto& [k, n] : kModes)
    if (k == m) return n;
  return "unknown";
}

Result<TeachingMode> ParseTeachingMode(std::string_view name) {
  for (const auto& [k, n] : kModes)
    if (n == name) return k;
  return InvalidArgument(fmt::format(
      "unknown teaching mode \"{}\" (tutor_driven | tutor_assisted | autonomous)", name));
}

Result<std::map<std::string, double>> RecognitionAccuracy(ConceptModels& models,
                                                          const std::vector<LabelledView>& views) {
  if (views.empty()) return InvalidArgument("RecognitionAccuracy: no held-out views");
  std::map<std::string, int> correct, total;
  for (std::size_t i = 0; i < views.size(); ++i) {
    const LabelledView& v = views[i];
    for (const auto& [c, truth] : v.truth) {
      auto f = v.features.find(c);
      if (f == v.features.end())
        return InvalidArgument(
            fmt::format("held-out view {}: no features for concept \"{}\"", i, c));
      ++total[c];
      correct[c] += 0;
      CURIO_ASSIGN_OR_RETURN(Recognition r, models.Recognise(c, f->second));
      const auto [top, p] = r.Top();
      if (!top.empty() && top == truth && p > r.unknown) ++correct[c];
    }
  }
  std::map<std::string, double> out;
  for (const auto& [c, n] : total) out[c] = static_cast<double>(correct[c]) / n;
  return out;
}

int WordCount(std::string_view text) {
  int n = 0;
  bool in_word = false;
  for (char ch : text) {
    const auto u = static_cast<unsigned char>(ch);
    const bool w = std::isalnum(u) != 0 || ch == '\'';
    if (w && !in_word) ++n;
    in_word = w;
  }
  return n;
}

double CurvePoint::MeanAccuracy() const {
  if (accuracy.empty()) return 0.0;
  double s = 0.0;
  for (const auto& [c, a] : accuracy) s += a;
  return s / static_cast<double>(accuracy.size());
}

Result<std::vector<ModeSummary>> SummariseCurves(const std::vector<CurveRun>& runs) {
  std::vector<ModeSummary> out;
  for (const auto& [mode, name] : kModes) {
    std::vector<const CurveRun*> of;
    for (const auto& r : runs)
      if (r.mode == mode) of.push_back(&r);
    if (of.empty()) continue;
    const std::size_t n = of.front()->points.size();
    for (const CurveRun* r : of) {
      if (r->points.size() != n)
        return InvalidArgument(fmt::format("{} run {}: {} points, run {} has {}",
                                           name, r->run, r->points.size(), of.front()->run, n));
      for (std::size_t k = 0; k < n; ++k)
        if (r->points[k].objects != of.front()->points[k].objects)
          return InvalidArgument(fmt::format("{} run {}: point {} is after {} objects, not {}",
                                             name, r->run, k, r->points[k].objects,
                                             of.front()->points[k].objects));
    }
    ModeSummary s;
    s.mode = mode;
    s.runs = static_cast<int>(of.size());
    for (std::size_t k = 0; k < n; ++k) {
      SummaryPoint p;
      p.objects = of.front()->points[k].objects;
      std::vector<double> u, w, a;
      std::map<std::string, std::vector<double>> byc;
      for (const CurveRun* r : of) {
        const CurvePoint& q = r->points[k];
        u.push_back(static_cast<double>(q.utterances));
        w.push_back(static_cast<double>(q.words));
        a.push_back(q.MeanAccuracy());
        for (const auto& [c, acc] : q.accuracy) byc[c].push_back(acc);
      }
      p.utterances = SpreadOf(std::move(u));
      p.words = SpreadOf(std::move(w));
      p.accuracy = SpreadOf(std::move(a));
      for (auto& [c, v] : byc) p.by_concept[c] = SpreadOf(std::move(v));
      s.points.push_back(std::move(p));
    }
    out.push_back(std::move(s));
  }
  return out;
}

std::vector<EffortToReach> EffortToReachTarget(const std::vector<ModeSummary>& summary,
                                               TeachingMode reference,
                                               double fraction) {
  std::vector<EffortToReach> out;
  const ModeSummary* ref = nullptr;
  for (const auto& m : summary)
    if (m.mode == reference) ref = &m;
  if (ref == nullptr || ref->points.empty()) return out;
  const double target = fraction * ref->points.back().accuracy.median;
  for (const auto& m : summary) {
    EffortToReach e;
    e.mode = m.mode;
    e.fraction = fraction;
    e.target = target;
    for (const auto& p : m.points) {
      if (p.accuracy.median + 1e-12 >= target) {
        e.objects = p.objects;
        e.utterances = p.utterances.median;
        e.words = p.words.median;
        break;
      }
    }
    out.push_back(e);
  }
  std::optional<double> ref_u;
  for (const auto& e : out)
    if (e.mode == reference) ref_u = e.utterances;
  for (auto& e : out)
    if (e.utterances && ref_u && *ref_u > 0.0) e.ratio = *e.utterances / *ref_u;
  return out;
}

std::string CurvesCsv(const std::vector<ModeSummary>& summary) {
  const std::set<std::string> concepts = ConceptsOf(summary);
  std::string s =
      "mode,objects,runs,utterances_median,utterances_mean,words_median,words_mean,"
      "accuracy_median,accuracy_mean";
  for (const auto& c : concepts) s += fmt::format(",{0}_median,{0}_mean", c);
  s += "\n";
  for (const auto& m : summary) {
    for (const auto& p : m.points) {
      s += fmt::format("{},{},{},{:.1f},{:.2f},{:.1f},{:.2f},{:.4f},{:.4f}",
                       TeachingModeName(m.mode), p.objects, m.runs, p.utterances.median,
                       p.utterances.mean, p.words.median, p.words.mean, p.accuracy.median,
                       p.accuracy.mean);
      for (const auto& c : concepts) {
        auto it = p.by_concept.find(c);
        const Spread sp = it == p.by_concept.end() ? Spread{} : it->second;
        s += fmt::format(",{:.4f},{:.4f}", sp.median, sp.mean);
      }
      s += "\n";
    }
  }
  return s;
}

Result<std::string> CurvesSvg(const std::vector<ModeSummary>& summary, const std::string& title) {
  PlotOptions o;
  o.title = title;
  o.x_label = "tutor utterances (cumulative, median over runs)";
  o.y_label = "recognition accuracy on held-out views (median)";
  o.y_min = 0.0;
  o.y_max = 1.0;
  o.markers = true;
  std::vector<PlotSeries> series;
  for (const auto& m : summary) {
    PlotSeries s;
    s.name = Label(m.mode);
    for (const auto& p : m.points) {
      s.x.push_back(p.utterances.median);
      s.y.push_back(p.accuracy.median);
    }
    series.push_back(std::move(s));
  }
  return LinePlotSvg(o, series);
}

json::OrderedJson ToJson(const std::vector<ModeSummary>& summary) {
  json::OrderedJson j = json::OrderedJson::array();
  for (const auto& m : summary) {
    const SummaryPoint* last = m.points.empty() ? nullptr : &m.points.back();
    json::OrderedJson e = {{"mode", TeachingModeName(m.mode)}, {"runs", m.runs}};
    e["points"] = static_cast<int>(m.points.size());
    if (last != nullptr) {
      e["final"] = {{"objects", last->objects},
                    {"utterances_median", last->utterances.median},
                    {"words_median", last->words.median},
                    {"accuracy_median", last->accuracy.median},
                    {"accuracy_mean", last->accuracy.mean}};
      for (const auto& [c, sp] : last->by_concept) e["final"]["accuracy_" + c] = sp.median;
    }
    j.push_back(e);
  }
  return j;
}

json::OrderedJson ToJson(const EffortToReach& e) {
  auto opt = [](const auto& v) -> json::OrderedJson {
    return v ? json::OrderedJson(*v) : json::OrderedJson(nullptr);
  };
  return {{"mode", TeachingModeName(e.mode)}, {"fraction", e.fraction}, {"target", e.target},
          {"objects", opt(e.objects)},        {"utterances", opt(e.utterances)},
          {"words", opt(e.words)},            {"ratio", opt(e.ratio)}};
}

}  // namespace curio::agent
