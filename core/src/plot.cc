// SPDX-License-Identifier: MIT
#include "curio/core/plot.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace curio {
namespace {

// Colour-blind-safe palette (Okabe & Ito 2008), then greys.
constexpr const char* kPalette[] = {"#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00",
                                    "#56B4E9", "#F0E442", "#000000", "#777777", "#AAAAAA"};

std::string Escape(const std::string& s) {
  std::string out;
  out.reserve(s.size());
  for (char c : s) {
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

// Step of about (hi - lo) / target rounded to 1, 2 or 5 x 10^k.
double NiceStep(double range, int target) {
  const double raw = range / std::max(1, target);
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  const double f = raw / mag;
  const double nice = f < 1.5 ? 1.0 : (f < 3.0 ? 2.0 : (f < 7.0 ? 5.0 : 10.0));
  return nice * mag;
}

std::string Num(double v) {
  if (std::abs(v) < 1e-12) return "0";
  return fmt::format("{:.6g}", v);
}

}  // namespace

Status PlotOptions::Validate() const {
  if (width < 200) return InvalidArgument(fmt::format("PlotOptions::width = {}; must be >= 200", width));
  if (height < 150)
    return InvalidArgument(fmt::format("PlotOptions::height = {}; must be >= 150", height));
  if (y_min && y_max && !(*y_min < *y_max))
    return InvalidArgument(fmt::format("PlotOptions: y_min {} must be < y_max {}", *y_min, *y_max));
  if (max_legend < 0) return InvalidArgument("PlotOptions::max_legend must be >= 0");
  return Status::Ok();
}

std::vector<double> NiceTicks(double lo, double hi, int target) {
  std::vector<double> ticks;
  if (!std::isfinite(lo) || !std::isfinite(hi) || !(hi > lo)) return {lo};
  const double step = NiceStep(hi - lo, target);
  // Integer multiples of the step, so that ticks do not drift by accumulated rounding.
  const auto first = static_cast<long long>(std::ceil(lo / step - 1e-9));
  const auto last = static_cast<long long>(std::floor(hi / step + 1e-9));
  for (long long k = first; k <= last; ++k) ticks.push_back(static_cast<double>(k) * step);
  return ticks;
}

Result<std::string> LinePlotSvg(const PlotOptions& o, const std::vector<PlotSeries>& series) {
  CURIO_RETURN_IF_ERROR(o.Validate());
  double x0 = std::numeric_limits<double>::infinity(), x1 = -x0, y0 = x0, y1 = -x0;
  for (std::size_t s = 0; s < series.size(); ++s) {
    const PlotSeries& ps = series[s];
    if (ps.x.size() != ps.y.size())
      return InvalidArgument(fmt::format("plot series {} (\"{}\"): {} x values but {} y values", s,
                                         ps.name, ps.x.size(), ps.y.size()));
    for (std::size_t i = 0; i < ps.x.size(); ++i) {
      if (!std::isfinite(ps.x[i]) || !std::isfinite(ps.y[i])) continue;
      x0 = std::min(x0, ps.x[i]), x1 = std::max(x1, ps.x[i]);
      y0 = std::min(y0, ps.y[i]), y1 = std::max(y1, ps.y[i]);
    }
  }
  if (!std::isfinite(x0)) x0 = 0, x1 = 1, y0 = 0, y1 = 1;
  if (o.y_min) y0 = *o.y_min;
  if (o.y_max) y1 = *o.y_max;
  if (!(x1 > x0)) x0 -= 0.5, x1 += 0.5;
  if (!(y1 > y0)) y0 -= 0.5, y1 += 0.5;
  // Round the data range out to whole ticks unless the range is fixed.
  const double ys = NiceStep(y1 - y0, 5);
  if (!o.y_min) y0 = std::floor(y0 / ys) * ys;
  if (!o.y_max) y1 = std::ceil(y1 / ys) * ys;

  const double left = 70, right = 170, top = o.title.empty() ? 20 : 40, bottom = 55;
  const double pw = o.width - left - right, ph = o.height - top - bottom;
  auto px = [&](double x) { return left + (x - x0) / (x1 - x0) * pw; };
  auto py = [&](double y) { return top + (1.0 - (std::clamp(y, y0, y1) - y0) / (y1 - y0)) * ph; };

  std::string svg = fmt::format(
      "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
      "<svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\" width=\"{0}\" height=\"{1}\" "
      "viewBox=\"0 0 {0} {1}\" font-family=\"sans-serif\" font-size=\"12\">\n"
      "<rect width=\"{0}\" height=\"{1}\" fill=\"white\"/>\n",
      o.width, o.height);
  if (!o.title.empty())
    svg += fmt::format("<text x=\"{:.1f}\" y=\"22\" text-anchor=\"middle\" font-size=\"15\">{}</text>\n",
                       left + pw / 2, Escape(o.title));
  // Grid and ticks.
  for (double t : NiceTicks(x0, x1, 8)) {
    svg += fmt::format("<line x1=\"{0:.1f}\" y1=\"{1:.1f}\" x2=\"{0:.1f}\" y2=\"{2:.1f}\" stroke=\"#e5e5e5\"/>\n",
                       px(t), top, top + ph);
    svg += fmt::format("<text x=\"{:.1f}\" y=\"{:.1f}\" text-anchor=\"middle\">{}</text>\n", px(t),
                       top + ph + 16, Num(t));
  }
  for (double t : NiceTicks(y0, y1, 5)) {
    svg += fmt::format("<line x1=\"{0:.1f}\" y1=\"{1:.1f}\" x2=\"{2:.1f}\" y2=\"{1:.1f}\" stroke=\"#e5e5e5\"/>\n",
                       left, py(t), left + pw);
    svg += fmt::format("<text x=\"{:.1f}\" y=\"{:.1f}\" text-anchor=\"end\">{}</text>\n", left - 6,
                       py(t) + 4, Num(t));
  }
  svg += fmt::format("<rect x=\"{:.1f}\" y=\"{:.1f}\" width=\"{:.1f}\" height=\"{:.1f}\" fill=\"none\" stroke=\"#333\"/>\n",
                     left, top, pw, ph);
  svg += fmt::format("<text x=\"{:.1f}\" y=\"{:.1f}\" text-anchor=\"middle\">{}</text>\n", left + pw / 2,
                     static_cast<double>(o.height) - 14, Escape(o.x_label));
  svg += fmt::format(
      "<text x=\"16\" y=\"{0:.1f}\" text-anchor=\"middle\" transform=\"rotate(-90 16 {0:.1f})\">{1}</text>\n",
      top + ph / 2, Escape(o.y_label));
  // Series.
  int legend = 0;
  for (std::size_t s = 0; s < series.size(); ++s) {
    const PlotSeries& ps = series[s];
    const char* colour = kPalette[s % std::size(kPalette)];
    std::string path;
    bool pen_down = false;
    double last_y = 0;
    for (std::size_t i = 0; i < ps.x.size(); ++i) {
      if (!std::isfinite(ps.x[i]) || !std::isfinite(ps.y[i])) {
        pen_down = false;
        continue;
      }
      if (pen_down && o.steps) path += fmt::format(" L{:.1f},{:.1f}", px(ps.x[i]), py(last_y));
      path += fmt::format("{}{:.1f},{:.1f}", pen_down ? " L" : (path.empty() ? "M" : " M"), px(ps.x[i]),
                          py(ps.y[i]));
      pen_down = true;
      last_y = ps.y[i];
    }
    if (!path.empty())
      svg += fmt::format("<path d=\"{}\" fill=\"none\" stroke=\"{}\" stroke-width=\"1.8\"/>\n", path, colour);
    if (o.markers)
      for (std::size_t i = 0; i < ps.x.size(); ++i)
        if (std::isfinite(ps.x[i]) && std::isfinite(ps.y[i]))
          svg += fmt::format("<circle cx=\"{:.1f}\" cy=\"{:.1f}\" r=\"2.5\" fill=\"{}\"/>\n", px(ps.x[i]),
                             py(ps.y[i]), colour);
    if (!ps.name.empty() && legend < o.max_legend) {
      const double ly = top + 10 + 18.0 * legend;
      svg += fmt::format(
          "<line x1=\"{0:.1f}\" y1=\"{1:.1f}\" x2=\"{2:.1f}\" y2=\"{1:.1f}\" stroke=\"{3}\" stroke-width=\"3\"/>\n"
          "<text x=\"{4:.1f}\" y=\"{5:.1f}\">{6}</text>\n",
          left + pw + 10, ly, left + pw + 30, colour, left + pw + 36, ly + 4, Escape(ps.name));
      ++legend;
    }
  }
  svg += "</svg>\n";
  return svg;
}

}  // namespace curio
