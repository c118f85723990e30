// SPDX-License-Identifier: MIT
// Printed-package solid textures (texture.h).
#include "texture.h"

#include <algorithm>
#include <array>
#include <cmath>

#include "curio/core/rng.h"

namespace curio::session::internal {
namespace {

constexpr double kCell = 0.012;  // metres

// A hash of four words through core's SplitMix64 finaliser.
std::uint32_t Mix(std::uint32_t a, std::uint32_t b, std::uint32_t c, std::uint32_t d) {
  std::uint64_t state = (std::uint64_t{a} << 32) | b;
  state = SplitMix64(state) ^ ((std::uint64_t{c} << 32) | d);
  return static_cast<std::uint32_t>(SplitMix64(state) >> 32);
}

double Unit(std::uint32_t h) { return static_cast<double>(h & 0xFFFFFFu) / static_cast<double>(0x1000000u); }

}  // namespace

Eigen::Vector3d PrintedAlbedo(const ObjectModel& m, std::uint32_t model_id, const Eigen::Vector3d& local) {
  const Eigen::Vector3d q = local / kCell;
  const std::array<double, 3> f = {std::floor(q.x()), std::floor(q.y()), std::floor(q.z())};
  double best = 1e30;
  std::uint32_t best_hash = 0;
  for (int dz = -1; dz <= 1; ++dz) {
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        const auto cx = static_cast<std::uint32_t>(static_cast<std::int32_t>(f[0]) + dx);
        const auto cy = static_cast<std::uint32_t>(static_cast<std::int32_t>(f[1]) + dy);
        const auto cz = static_cast<std::uint32_t>(static_cast<std::int32_t>(f[2]) + dz);
        const std::uint32_t h = Mix(model_id, cx, cy, cz);
        const Eigen::Vector3d site(f[0] + dx + Unit(h), f[1] + dy + Unit(Mix(h, 1u, 2u, 3u)),
                                   f[2] + dz + Unit(Mix(h, 4u, 5u, 6u)));
        const double d = (site - q).squaredNorm();
        if (d < best) {
          best = d;
          best_hash = h;
        }
      }
    }
  }
  const Eigen::Vector3d base = Eigen::Vector3d(m.rgb[0], m.rgb[1], m.rgb[2]) / 255.0;
  static const std::array<Eigen::Vector3d, 4> kPrint = {
      Eigen::Vector3d(0.08, 0.08, 0.10), Eigen::Vector3d(0.95, 0.95, 0.92),
      Eigen::Vector3d(0.10, 0.25, 0.65), Eigen::Vector3d(0.85, 0.15, 0.12)};
  const std::uint32_t kind = Mix(best_hash, 7u, 8u, 9u) % 8u;
  // Half the cells keep the predominant colour, so colour learning still sees it.
  if (kind < 4u) return base;
  if (kind == 4u) return (base * 0.55).eval();
  if (kind == 5u) return (base + 0.5 * (Eigen::Vector3d::Ones() - base)).cwiseMin(1.0);
  return kPrint[Mix(best_hash, 10u, 11u, 12u) % kPrint.size()];
}

}  // namespace curio::session::internal
