// SPDX-License-Identifier: MIT
// Is the simulated Kinect like a real one? Depth noise on a flat table against distance, measured
// the same way on the real mOSD tabletop clouds (../shared/fixtures/rgbd/mosd_*.pcd, table pixels
// by their ground-truth labels 1-9) and on a rendered bare table: local planes are fitted to
// 24x24-pixel patches (so table warp and calibration bend do not count as noise) and the RMS of
// the residuals along the patch normal is binned by the patch's mean depth. The table of both is
// written to test-output/session_noise_test/depth_noise.csv for the issue note.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>

#include "curio/core/rng.h"
#include "curio/perception3d/image.h"
#include "curio/perception3d/io.h"
#include "curio/session/world.h"

namespace curio::session {
namespace {

namespace fs = std::filesystem;

constexpr int kPatch = 24;
constexpr double kBin = 0.2;  // metres of depth per bin, from 0.6 m

struct Bins {
  std::map<int, std::pair<double, std::int64_t>> sum2;  // bin -> (sum of squares, count)
  void Add(double z, double r) {
    const int b = static_cast<int>(std::floor((z - 0.6) / kBin));
    if (b < 0) return;
    sum2[b].first += r * r;
    sum2[b].second += 1;
  }
  double Rms(int b) const {
    auto it = sum2.find(b);
    return it == sum2.end() || it->second.second == 0 ? 0.0
                                                      : std::sqrt(it->second.first / static_cast<double>(it->second.second));
  }
  std::int64_t Count(int b) const {
    auto it = sum2.find(b);
    return it == sum2.end() ? 0 : it->second.second;
  }
};

/// Residuals of points to the least-squares plane of their patch; `use(i)` selects table pixels.
template <typename Use>
void PatchResiduals(const perception3d::OrganizedCloud& c, Use use, Bins& bins) {
  for (int y0 = 0; y0 + kPatch <= c.height; y0 += kPatch)
    for (int x0 = 0; x0 + kPatch <= c.width; x0 += kPatch) {
      std::vector<Eigen::Vector3d> pts;
      for (int y = y0; y < y0 + kPatch; ++y)
        for (int x = x0; x < x0 + kPatch; ++x) {
          const std::size_t i = c.Index(x, y);
          if (c.IsValid(i) && use(i)) pts.push_back(c.points[i].cast<double>());
        }
      if (pts.size() < kPatch * kPatch * 3 / 4) continue;  // mostly table, mostly valid
      Eigen::Vector3d mean = Eigen::Vector3d::Zero();
      for (const auto& p : pts) mean += p;
      mean /= static_cast<double>(pts.size());
      Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
      for (const auto& p : pts) cov += (p - mean) * (p - mean).transpose();
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
      const Eigen::Vector3d n = es.eigenvectors().col(0);
      for (const auto& p : pts) bins.Add(mean.z(), (p - mean).dot(n));
    }
}

TEST(SensorNoise, SimulatedDepthNoiseIsCloseToTheRealKinectOnAFlatTable) {
  const fs::path dir = fs::path(CURIO_FIXTURES_DIR) / "rgbd";
  if (!fs::exists(dir / "mosd_test0.pcd")) GTEST_SKIP() << "fixtures not found: " << dir << " (CURIO_FIXTURES_DIR)";
  Bins real;
  int files = 0;
  for (const char* name : {"mosd_learn33.pcd", "mosd_test0.pcd", "mosd_test16.pcd", "mosd_test24.pcd",
                           "mosd_test31.pcd", "mosd_test45.pcd", "mosd_test50.pcd"}) {
    auto c = perception3d::ReadPcd((dir / name).string());
    ASSERT_TRUE(c.ok()) << c.status();
    ASSERT_TRUE(c->has_labels());
    PatchResiduals(*c, [&](std::size_t i) { return c->labels[i] >= 1 && c->labels[i] <= 9; }, real);
    ++files;
  }
  // The simulated table: a large bare table seen from a Kinect 0.75 m above it, at several tilts
  // so that the depths cover the real ones.
  Bins sim;
  Renderer renderer;
  Scene bare;
  bare.table.x_min = 0.0, bare.table.x_max = 4.0, bare.table.y_min = -2.0, bare.table.y_max = 2.0;
  Rng rng(3);
  for (double tilt : {0.9, 0.7, 0.55}) {
    Camera cam;
    cam.position.z() = 0.75;
    cam.view = {0.0, tilt};
    const RenderedFrame f = renderer.Render(bare, cam, rng);
    auto cloud = perception3d::BackProject(f.depth, cam.intrinsics, &f.color, "simulated");
    ASSERT_TRUE(cloud.ok()) << cloud.status();
    PatchResiduals(*cloud, [](std::size_t) { return true; }, sim);
  }

  const fs::path out = fs::path(CURIO_TEST_OUTPUT_DIR) / "depth_noise.csv";
  std::ofstream csv(out);
  csv << "z_from_m,z_to_m,real_rms_mm,real_points,sim_rms_mm,sim_points,ratio\n";
  int compared = 0;
  for (int b = 0; b < 8; ++b) {
    const double r = real.Rms(b), s = sim.Rms(b);
    csv << 0.6 + kBin * b << "," << 0.6 + kBin * (b + 1) << "," << 1e3 * r << "," << real.Count(b) << ","
        << 1e3 * s << "," << sim.Count(b) << "," << (r > 0 ? s / r : 0.0) << "\n";
    std::printf("z %.1f-%.1f m: real %.2f mm (%lld px)  simulated %.2f mm (%lld px)\n", 0.6 + kBin * b,
                0.6 + kBin * (b + 1), 1e3 * r, static_cast<long long>(real.Count(b)), 1e3 * s,
                static_cast<long long>(sim.Count(b)));
    if (real.Count(b) < 5000 || sim.Count(b) < 5000) continue;
    // Close: within 25 % either way in every depth bin both cover (measured: 0.88-1.01).
    EXPECT_GT(s / r, 1.0 / 1.25) << "z bin " << b;
    EXPECT_LT(s / r, 1.25) << "z bin " << b;
    ++compared;
  }
  EXPECT_GE(compared, 2) << "too few depth bins in common; see " << out;
  EXPECT_EQ(files, 7);
}

}  // namespace
}  // namespace curio::session
