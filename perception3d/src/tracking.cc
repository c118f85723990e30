// SPDX-License-Identifier: MIT
#include "curio/perception3d/tracking.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <tuple>

#include "colour.h"

namespace curio::perception3d {

Status TrackOptions::Validate() const {
  auto bad = [](const char* f, double v, const char* rule) {
    return InvalidArgument(fmt::format("TrackOptions::{} = {}; must be {}", f, v, rule));
  };
  if (!(max_distance_m > 0)) return bad("max_distance_m", max_distance_m, "> 0");
  if (!(diameter_fraction >= 0)) return bad("diameter_fraction", diameter_fraction, ">= 0");
  if (!(min_size_ratio > 0 && min_size_ratio <= 1)) return bad("min_size_ratio", min_size_ratio, "in (0, 1]");
  if (!(max_histogram_distance > 0 && max_histogram_distance <= 1))
    return bad("max_histogram_distance", max_histogram_distance, "in (0, 1]");
  if (stable_after < 1) return bad("stable_after", stable_after, ">= 1");
  if (lost_after < 1) return bad("lost_after", lost_after, ">= 1");
  if (!(smoothing >= 0 && smoothing < 1)) return bad("smoothing", smoothing, "in [0, 1)");
  return Status::Ok();
}

SoiDescriptor DescribeSoi(const OrganizedCloud& cloud, const Soi& soi) {
  SoiDescriptor d;
  d.centroid = soi.centroid;
  d.size = soi.box.size;
  if (!cloud.has_color()) return d;
  constexpr int kHue = 16, kSat = 8;
  d.hs_histogram.assign(kHue * kSat, 0.0f);
  double total = 0;
  for (int i : soi.pixels) {
    const Eigen::Vector3f hsl = internal::RgbToHsl(cloud.colors[static_cast<std::size_t>(i)]);
    if (hsl[1] <= 0.15f || hsl[2] <= 0.1f || hsl[2] >= 0.9f) continue;
    const int hb = std::min(kHue - 1, static_cast<int>(hsl[0] / 360.0f * kHue));
    const int sb = std::min(kSat - 1, static_cast<int>(hsl[1] * kSat));
    d.hs_histogram[static_cast<std::size_t>(hb * kSat + sb)] += 1.0f;
    total += 1;
  }
  if (total > 0)
    for (float& v : d.hs_histogram) v = static_cast<float>(v / total);
  else
    d.hs_histogram.clear();
  return d;
}

double BhattacharyyaDistance(const std::vector<float>& p, const std::vector<float>& q) {
  if (p.empty() || q.empty() || p.size() != q.size()) return 1.0;
  double bc = 0;
  for (std::size_t i = 0; i < p.size(); ++i) bc += std::sqrt(static_cast<double>(p[i]) * q[i]);
  return std::sqrt(std::max(0.0, 1.0 - bc));
}

SoiTracker::SoiTracker(TrackOptions options) : options_(options) {}

std::vector<int> SoiTracker::StableIds() const {
  std::vector<int> ids;
  for (const auto& t : tracks_)
    if (t.state == TrackState::kStable) ids.push_back(t.id);
  return ids;
}

Result<std::vector<int>> SoiTracker::Update(const OrganizedCloud& cloud, const std::vector<Soi>& sois) {
  CURIO_RETURN_IF_ERROR(options_.Validate());
  const TrackOptions& o = options_;
  std::vector<SoiDescriptor> desc;
  for (const auto& s : sois) desc.push_back(DescribeSoi(cloud, s));
  // Candidate pairs passing all gates, with a cost summing the normalised terms.
  std::vector<std::tuple<double, std::size_t, std::size_t>> pairs;
  auto ratio_ok = [&](double a, double b) {
    if (a <= 0 || b <= 0) return a == b;
    const double r = a / b;
    return r >= o.min_size_ratio && r <= 1 / o.min_size_ratio;
  };
  for (std::size_t t = 0; t < tracks_.size(); ++t) {
    const SoiDescriptor& td = tracks_[t].descriptor;
    for (std::size_t s = 0; s < desc.size(); ++s) {
      const SoiDescriptor& sd = desc[s];
      const double diameter = std::hypot(sd.size.x(), sd.size.y());
      const double gate = std::max(o.max_distance_m, o.diameter_fraction * diameter);
      const double dist = (td.centroid - sd.centroid).norm();
      if (dist >= gate) continue;
      const double vol_t = static_cast<double>(td.size.prod()), vol_s = static_cast<double>(sd.size.prod());
      if (!ratio_ok(vol_t, vol_s) || !ratio_ok(td.size.z(), sd.size.z())) continue;
      const bool colour = !td.hs_histogram.empty() && !sd.hs_histogram.empty();
      const double hd = colour ? BhattacharyyaDistance(td.hs_histogram, sd.hs_histogram) : 0.0;
      if (hd >= o.max_histogram_distance) continue;
      const double size_term = std::abs(std::log(std::max(vol_t, 1e-9) / std::max(vol_s, 1e-9))) /
                               std::abs(std::log(o.min_size_ratio * o.min_size_ratio * o.min_size_ratio) + 1e-12);
      pairs.emplace_back(dist / gate + size_term + hd / o.max_histogram_distance, t, s);
    }
  }
  std::sort(pairs.begin(), pairs.end());
  std::vector<int> ids(sois.size(), -1);
  std::vector<bool> track_used(tracks_.size(), false);
  for (const auto& [cost, t, s] : pairs) {
    if (track_used[t] || ids[s] >= 0) continue;
    track_used[t] = true;
    Track& tr = tracks_[t];
    ids[s] = tr.id;
    ++tr.hits;
    ++tr.frames_seen;
    tr.misses = 0;
    if (tr.hits >= o.stable_after) tr.state = TrackState::kStable;
    else if (tr.state == TrackState::kLost) tr.state = TrackState::kNew;
    const float a = static_cast<float>(o.smoothing);
    tr.descriptor.centroid = a * tr.descriptor.centroid + (1 - a) * desc[s].centroid;
    tr.descriptor.size = a * tr.descriptor.size + (1 - a) * desc[s].size;
    if (tr.descriptor.hs_histogram.size() == desc[s].hs_histogram.size())
      for (std::size_t k = 0; k < desc[s].hs_histogram.size(); ++k)
        tr.descriptor.hs_histogram[k] = a * tr.descriptor.hs_histogram[k] + (1 - a) * desc[s].hs_histogram[k];
  }
  for (std::size_t t = 0; t < tracks_.size(); ++t) {
    if (track_used[t]) continue;
    Track& tr = tracks_[t];
    tr.hits = 0;
    if (++tr.misses >= o.lost_after) tr.state = TrackState::kLost;
  }
  tracks_.erase(std::remove_if(tracks_.begin(), tracks_.end(),
                               [&](const Track& tr) { return tr.misses > o.lost_after; }),
                tracks_.end());
  for (std::size_t s = 0; s < sois.size(); ++s) {
    if (ids[s] >= 0) continue;
    Track tr;
    tr.id = next_id_++;
    tr.hits = 1;
    tr.frames_seen = 1;
    tr.state = o.stable_after <= 1 ? TrackState::kStable : TrackState::kNew;
    tr.descriptor = desc[s];
    ids[s] = tr.id;
    tracks_.push_back(std::move(tr));
  }
  return ids;
}

}  // namespace curio::perception3d
