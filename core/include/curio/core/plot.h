// SPDX-License-Identifier: MIT
#pragma once

// Small, dependency-free SVG line plots for learning curves and gain rankings over time (STYLE.md:
// "people look before they read"). The output is deterministic text (fixed number formatting, no
// timestamps), so the same data gives byte-identical files, and it is valid standalone SVG 1.1.
// Axis ticks use the "nice numbers" of Heckbert (Graphics Gems, 1990): steps of 1, 2 or 5 x 10^k.

#include <optional>
#include <string>
#include <vector>

#include "curio/core/result.h"
#include "curio/core/status.h"

namespace curio {

struct PlotSeries {
  std::string name;           // legend entry; empty: not in the legend
  std::vector<double> x, y;   // same length; non-finite points break the line
};

struct PlotOptions {
  std::string title;
  std::string x_label;
  std::string y_label;
  int width = 760;            // pixels, >= 200
  int height = 440;           // pixels, >= 150
  std::optional<double> y_min, y_max;  // fixed y range (else from the data)
  bool steps = false;         // draw as a step function (value holds until the next x)
  bool markers = false;       // a dot on each point
  int max_legend = 12;        // series beyond this are drawn but not listed
  Status Validate() const;
};

/// Renders the series as an SVG document. InvalidArgument when options are invalid or a series
/// has x and y of different lengths. With no finite points the axes are drawn over [0, 1].
Result<std::string> LinePlotSvg(const PlotOptions& options, const std::vector<PlotSeries>& series);

/// Tick positions covering [lo, hi] with about `target` nice steps (Heckbert 1990).
std::vector<double> NiceTicks(double lo, double hi, int target = 6);

}  // namespace curio
