// SPDX-License-Identifier: MIT
// View-based object models: feature extraction (OpenCV SIFT, PCL SHOT), RANSAC alignment,
// recognition and bundle adjustment (Ceres). The self-knowledge measures are in
// object_knowledge.cc and persistence in object_model_io.cc; see object_model.h.
// GCC 12 at -O3 reports a false "iteration 2^62 invokes undefined behavior" inside Eigen's
// row-major GEMV kernel (BlasUtil.h) for this file's descriptor products; the pragma must precede
// the Eigen includes because the diagnostic is located in them.
#pragma GCC diagnostic ignored "-Waggressive-loop-optimizations"
#include "curio/perception3d/object_model.h"

#include <ceres/ceres.h>
#include <ceres/rotation.h>
#include <flann/flann.hpp>
#include <fmt/format.h>
#include <pcl/features/shot_omp.h>
#include <pcl/filters/uniform_sampling.h>
#include <pcl/console/print.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <functional>
#include <map>
#include <unordered_map>
#include <cmath>
#include <iterator>
#include <limits>
#include <numeric>
#include <optional>
#include <opencv2/core.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>

#include "curio/core/log.h"
#include "curio/core/rng.h"
#include "curio/core/timer.h"
#include "object_features.h"

namespace curio::perception3d {

double Logistic::operator()(double x) const { return 1.0 / (1.0 + std::exp(-(a * x + b))); }

Eigen::Vector3d ObjectView::ViewDirection() const {
  Eigen::Vector3d t = model_T_camera.translation();
  const double n = t.norm();
  return n > 0.0 ? Eigen::Vector3d(t / n) : Eigen::Vector3d(0.0, 0.0, -1.0);
}

Status ObjectModelOptions::Validate() const {
  auto bad = [](const char* field, double v, const char* rule) {
    return InvalidArgument(fmt::format("ObjectModelOptions::{} = {}; must be {}", field, v, rule));
  };
  if (sift_features < 0) return bad("sift_features", sift_features, ">= 0");
  if (!(sift_ratio > 0.0 && sift_ratio <= 1.0)) return bad("sift_ratio", sift_ratio, "in (0, 1]");
  if (!(shot_keypoint_m > 0.0)) return bad("shot_keypoint_m", shot_keypoint_m, "> 0");
  if (!(shot_scene_keypoint_m > 0.0)) return bad("shot_scene_keypoint_m", shot_scene_keypoint_m, "> 0");
  if (!(shot_radius_m > 0.0)) return bad("shot_radius_m", shot_radius_m, "> 0");
  if (!(normal_radius_m > 0.0)) return bad("normal_radius_m", normal_radius_m, "> 0");
  if (!(shot_max_distance > 0.0)) return bad("shot_max_distance", shot_max_distance, "> 0");
  if (!(surface_leaf_m > 0.0)) return bad("surface_leaf_m", surface_leaf_m, "> 0");
  if (!(shot_surface_leaf_m > 0.0)) return bad("shot_surface_leaf_m", shot_surface_leaf_m, "> 0");
  if (ransac_iterations < 1) return bad("ransac_iterations", ransac_iterations, ">= 1");
  if (!(inlier_threshold_m > 0.0)) return bad("inlier_threshold_m", inlier_threshold_m, "> 0");
  if (min_inliers < 3) return bad("min_inliers", min_inliers, ">= 3");
  if (ba_max_iterations < 1) return bad("ba_max_iterations", ba_max_iterations, ">= 1");
  if (!(ba_track_radius_m > 0.0)) return bad("ba_track_radius_m", ba_track_radius_m, "> 0");
  if (calibration_axes < 1) return bad("calibration_axes", calibration_axes, ">= 1");
  return Status::Ok();
}

namespace internal {
namespace {

constexpr int kDefaultWidth = 640;
constexpr int kDefaultHeight = 480;

using PointT = pcl::PointXYZRGB;

// The observation as a grid: organized clouds are used as they are, unorganized ones (segmented
// models) are rendered into a virtual image with the given intrinsics.
// `rendered` holds the virtual image when one is needed; the returned grid is either it or the
// observation's own cloud (not copied: a frame is 5 MB).
const OrganizedCloud& ToGrid(const ObjectObservation& obs, std::vector<std::uint8_t>& mask,
                             OrganizedCloud& rendered) {
  const OrganizedCloud& c = *obs.cloud;
  if (c.is_organized()) {
    mask = obs.mask;
    if (mask.empty()) {
      mask.assign(c.size(), 0);
      for (std::size_t i = 0; i < c.size(); ++i) mask[i] = c.IsValid(i) ? 1 : 0;
    }
    return c;
  }
  std::vector<Eigen::Vector3f> pts;
  std::vector<Rgb8> cols;
  for (std::size_t i = 0; i < c.size(); ++i) {
    if (!c.IsValid(i)) continue;
    if (!obs.mask.empty() && obs.mask[i] == 0) continue;
    pts.push_back(c.points[i]);
    cols.push_back(c.has_color() ? c.colors[i] : Rgb8{128, 128, 128});
  }
  const int w = obs.intrinsics.width > 0 ? obs.intrinsics.width : kDefaultWidth;
  const int h = obs.intrinsics.height > 0 ? obs.intrinsics.height : kDefaultHeight;
  rendered = RenderPoints(pts, cols, Eigen::Isometry3d::Identity(), obs.intrinsics, w, h);
  mask.assign(rendered.size(), 0);
  for (std::size_t i = 0; i < rendered.size(); ++i) mask[i] = rendered.IsValid(i) ? 1 : 0;
  return rendered;
}

// 3D point at a (sub)pixel: the nearest valid grid point within a 3x3 window.
bool PointAt(const OrganizedCloud& grid, const std::vector<std::uint8_t>& mask, float u, float v,
             Eigen::Vector3f& out) {
  const int x0 = static_cast<int>(std::lround(u));
  const int y0 = static_cast<int>(std::lround(v));
  for (int r = 0; r <= 1; ++r) {
    for (int dy = -r; dy <= r; ++dy) {
      for (int dx = -r; dx <= r; ++dx) {
        const int x = x0 + dx, y = y0 + dy;
        if (x < 0 || y < 0 || x >= grid.width || y >= grid.height) continue;
        const std::size_t i = grid.Index(x, y);
        if (mask[i] != 0 && grid.IsValid(i)) {
          out = grid.points[i];
          return true;
        }
      }
    }
  }
  return false;
}

// Uniform sampling on a voxel grid of `leaf` metres: per voxel the masked pixel whose point is
// nearest the voxel centre (PCL's UniformSampling rule), returned in pixel order.
std::vector<std::size_t> UniformSample(const OrganizedCloud& grid, const std::vector<std::uint8_t>& mask,
                                       double leaf) {
  struct Best {
    std::size_t pixel;
    float d2;
  };
  std::unordered_map<std::uint64_t, Best> voxels;
  const auto inv = static_cast<float>(1.0 / leaf);
  for (std::size_t i = 0; i < grid.size(); ++i) {
    if (mask[i] == 0 || !grid.IsValid(i)) continue;
    const Eigen::Vector3f q = grid.points[i] * inv;
    const Eigen::Vector3f cell(std::floor(q.x()), std::floor(q.y()), std::floor(q.z()));
    const float d2 = (q - cell - Eigen::Vector3f::Constant(0.5f)).squaredNorm();
    auto key = [](float v) { return static_cast<std::uint64_t>(static_cast<std::int64_t>(v) + (1 << 20)) & 0x1FFFFF; };
    const std::uint64_t k = key(cell.x()) | key(cell.y()) << 21 | key(cell.z()) << 42;
    auto [it, inserted] = voxels.try_emplace(k, Best{i, d2});
    if (!inserted && d2 < it->second.d2) it->second = Best{i, d2};
  }
  std::vector<std::size_t> out;
  out.reserve(voxels.size());
  for (const auto& [k, b] : voxels) out.push_back(b.pixel);
  std::sort(out.begin(), out.end());
  return out;
}

// Surface normal at grid pixel i: PCA of the masked points within `radius` of it (a pixel window
// of radius * fx / z, stepped so that about 9 x 9 points are looked at), oriented towards the
// camera, with PCL's curvature λ0 / (λ0 + λ1 + λ2). False with fewer than 5 neighbours.
bool GridNormal(const OrganizedCloud& grid, const std::vector<std::uint8_t>& mask,
                const CameraIntrinsics& k, std::size_t i, double radius, pcl::Normal& out) {
  const Eigen::Vector3f p = grid.points[i];
  const int x0 = static_cast<int>(i % static_cast<std::size_t>(grid.width));
  const int y0 = static_cast<int>(i / static_cast<std::size_t>(grid.width));
  const int r = std::clamp(static_cast<int>(std::ceil(radius * k.fx / p.z())), 1, 40);
  const int step = std::max(1, r / 4);
  const auto r2 = static_cast<float>(radius * radius);
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  Eigen::Matrix3d outer = Eigen::Matrix3d::Zero();
  int n = 0;
  for (int y = std::max(0, y0 - r); y <= std::min(grid.height - 1, y0 + r); y += step) {
    for (int x = std::max(0, x0 - r); x <= std::min(grid.width - 1, x0 + r); x += step) {
      const std::size_t j = grid.Index(x, y);
      if (mask[j] == 0 || !grid.IsValid(j) || (grid.points[j] - p).squaredNorm() > r2) continue;
      const Eigen::Vector3d q = (grid.points[j] - p).cast<double>();
      sum += q;
      outer += q * q.transpose();
      ++n;
    }
  }
  if (n < 5) return false;
  const Eigen::Vector3d mean = sum / n;
  const Eigen::Matrix3d cov = outer / n - mean * mean.transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
  es.computeDirect(cov);  // closed form for 3 x 3 (Eigen's Smith 1961 method)
  Eigen::Vector3d normal = es.eigenvectors().col(0);
  if (normal.dot(p.cast<double>()) > 0.0) normal = -normal;  // towards the camera at the origin
  const Eigen::Vector3d ev = es.eigenvalues();
  const double total = ev.sum();
  out.normal_x = static_cast<float>(normal.x());
  out.normal_y = static_cast<float>(normal.y());
  out.normal_z = static_cast<float>(normal.z());
  out.curvature = total > 0.0 ? static_cast<float>(ev(0) / total) : 0.0f;
  return true;
}

}  // namespace

Result<ViewFeatures> ExtractFeatures(const ObjectModelOptions& options,
                                     const ObjectObservation& obs, double shot_leaf_m,
                                     bool keep_surface) {
  if (obs.cloud == nullptr || obs.cloud->empty()) {
    return InvalidData("observation has an empty cloud");
  }
  if (!obs.mask.empty() && obs.mask.size() != obs.cloud->size()) {
    return InvalidData(fmt::format("mask has {} entries, the cloud {} points", obs.mask.size(),
                                   obs.cloud->size()));
  }
  std::vector<std::uint8_t> mask;
  OrganizedCloud rendered;
  const OrganizedCloud& grid = ToGrid(obs, mask, rendered);
  const std::size_t masked =
      static_cast<std::size_t>(std::count_if(mask.begin(), mask.end(), [](auto m) { return m != 0; }));
  if (masked == 0) return InvalidData("observation mask selects no valid point");

  // PCL prints a line per point without a valid reference frame; its console level is
  // process-wide, so lower it for this call only.
  const pcl::console::VERBOSITY_LEVEL pcl_level = pcl::console::getVerbosityLevel();
  pcl::console::setVerbosityLevel(pcl::console::L_ERROR);
  struct RestoreLevel {
    pcl::console::VERBOSITY_LEVEL level;
    ~RestoreLevel() { pcl::console::setVerbosityLevel(level); }
  } restore{pcl_level};

  ViewFeatures f;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  std::size_t valid = 0;
  for (std::size_t i = 0; i < grid.size(); ++i) {
    if (mask[i] == 0 || !grid.IsValid(i)) continue;
    sum += grid.points[i].cast<double>();
    ++valid;
  }
  if (valid == 0) return InvalidData("observation mask selects no valid point");
  f.centroid = (sum / static_cast<double>(valid)).cast<float>();

  // SIFT on the grey image inside the mask (Lowe 2004), lifted to 3D through the grid. Only the
  // mask's bounding box (plus a margin for the blur and the descriptor window) is searched: an
  // SOI covers a few percent of a frame, and SIFT's cost is proportional to the image area.
  if (options.sift_features > 0 && grid.has_color()) {
    int x0 = grid.width, y0 = grid.height, x1 = -1, y1 = -1;
    for (int y = 0; y < grid.height; ++y) {
      for (int x = 0; x < grid.width; ++x) {
        if (mask[grid.Index(x, y)] == 0) continue;
        x0 = std::min(x0, x), x1 = std::max(x1, x), y0 = std::min(y0, y), y1 = std::max(y1, y);
      }
    }
    constexpr int kMargin = 16;
    x0 = std::max(0, x0 - kMargin), y0 = std::max(0, y0 - kMargin);
    x1 = std::min(grid.width - 1, x1 + kMargin), y1 = std::min(grid.height - 1, y1 + kMargin);
    const int cw = x1 - x0 + 1, ch = y1 - y0 + 1;
    cv::Mat grey(ch, cw, CV_8UC1);
    cv::Mat cvmask(ch, cw, CV_8UC1);
    for (int y = 0; y < ch; ++y) {
      for (int x = 0; x < cw; ++x) {
        const std::size_t i = grid.Index(x0 + x, y0 + y);
        const Rgb8 c = grid.colors[i];
        grey.at<std::uint8_t>(y, x) =
            static_cast<std::uint8_t>((299 * c.r + 587 * c.g + 114 * c.b) / 1000);
        cvmask.at<std::uint8_t>(y, x) = mask[i] != 0 ? 255 : 0;
      }
    }
    try {
      cv::Ptr<cv::SIFT> sift = cv::SIFT::create(options.sift_features);
      std::vector<cv::KeyPoint> kps;
      cv::Mat desc;
      sift->detectAndCompute(grey, cvmask, kps, desc);
      for (std::size_t k = 0; k < kps.size(); ++k) {
        const float u = kps[k].pt.x + static_cast<float>(x0);
        const float v = kps[k].pt.y + static_cast<float>(y0);
        Eigen::Vector3f p;
        if (!PointAt(grid, mask, u, v, p)) continue;
        f.sift_pixels.emplace_back(u, v);
        f.sift_points.push_back(p);
        f.sift_rows.push_back(static_cast<int>(k));
      }
      f.sift.resize(static_cast<Eigen::Index>(f.sift_rows.size()), kSiftDims);
      for (std::size_t r = 0; r < f.sift_rows.size(); ++r) {
        const float* row = desc.ptr<float>(f.sift_rows[r]);
        for (int d = 0; d < kSiftDims; ++d) f.sift(static_cast<Eigen::Index>(r), d) = row[d];
      }
    } catch (const cv::Exception& e) {
      return Internal(fmt::format("OpenCV SIFT failed: {}", e.what()));
    }
  }

  // Normals and SHOT work on the surface subsampled to shot_surface_leaf_m: a full Kinect frame
  // has ~250k points, and the support radii are an order of magnitude above the leaf. The normals
  // come from the organized grid (PCA of the masked points within normal_radius_m, found in a
  // pixel window instead of a k-d tree: 20x faster than PCL's radius search on an SOI).
  const std::vector<std::size_t> sampled_pixels = UniformSample(grid, mask, options.shot_surface_leaf_m);
  pcl::PointCloud<PointT>::Ptr sampled(new pcl::PointCloud<PointT>);
  pcl::PointCloud<pcl::Normal>::Ptr normals(new pcl::PointCloud<pcl::Normal>);
  for (std::size_t i : sampled_pixels) {
    pcl::Normal n;
    if (!GridNormal(grid, mask, obs.intrinsics, i, options.normal_radius_m, n)) continue;
    PointT p;
    p.x = grid.points[i].x();
    p.y = grid.points[i].y();
    p.z = grid.points[i].z();
    const Rgb8 c = grid.has_color() ? grid.colors[i] : Rgb8{128, 128, 128};
    p.r = c.r;
    p.g = c.g;
    p.b = c.b;
    sampled->push_back(p);
    normals->push_back(n);
  }
  // Colour SHOT (CSHOT, Salti et al. 2014 §5: shape and CIELab texture histograms) on uniformly
  // sampled keypoints, as in PCL's correspondence-grouping pipeline; one thread keeps results
  // independent of scheduling.
  if (sampled->size() >= 10) {
    pcl::PointCloud<PointT>::Ptr keypoints(new pcl::PointCloud<PointT>);
    pcl::UniformSampling<PointT> us;
    us.setInputCloud(sampled);
    us.setRadiusSearch(shot_leaf_m);
    us.filter(*keypoints);
    if (!keypoints->empty()) {
      pcl::PointCloud<pcl::SHOT1344> shots;
      pcl::SHOTColorEstimationOMP<PointT, pcl::Normal, pcl::SHOT1344> est;
      est.setNumberOfThreads(1);
      est.setRadiusSearch(options.shot_radius_m);
      est.setInputCloud(keypoints);
      est.setInputNormals(normals);
      est.setSearchSurface(sampled);
      est.compute(shots);
      std::vector<int> keep;
      for (std::size_t k = 0; k < shots.size(); ++k) {
        bool finite = std::isfinite(shots[k].descriptor[0]);
        for (int d = 0; finite && d < kShotDims; ++d) finite = std::isfinite(shots[k].descriptor[d]);
        if (finite) keep.push_back(static_cast<int>(k));
      }
      f.shot.resize(static_cast<Eigen::Index>(keep.size()), kShotDims);
      for (std::size_t r = 0; r < keep.size(); ++r) {
        const auto& s = shots[static_cast<std::size_t>(keep[r])];
        for (int d = 0; d < kShotDims; ++d) f.shot(static_cast<Eigen::Index>(r), d) = s.descriptor[d];
        const auto& kp = (*keypoints)[static_cast<std::size_t>(keep[r])];
        f.shot_points.emplace_back(kp.x, kp.y, kp.z);
      }
    }
  }

  // The surface kept for virtual rendering (views only), denser than SHOT's.
  if (keep_surface) {
    for (std::size_t i : UniformSample(grid, mask, options.surface_leaf_m)) {
      f.surface.push_back(grid.points[i]);
      f.surface_colors.push_back(grid.has_color() ? grid.colors[i] : Rgb8{128, 128, 128});
    }
  }
  return f;
}

namespace {

// The two nearest train rows of every query row, as squared L2 distances (second = +inf when
// the train set has one row). Brute force computes all distances at once as
// |q|^2 + |t|^2 - 2 q t^T, one matrix product (Eigen's blocked GEMM); the k-d tree is FLANN's exact
// single-tree index (Muja & Lowe 2009), the one PCL's correspondence-grouping tutorial uses for
// SHOT. Both are exact, so they give the same matches (up to ties); the bench compares speeds.
struct Nearest2 {
  int index;
  float d1, d2;
};

template <typename Descriptors>
std::vector<Nearest2> NearestTwo(const Descriptors& q, const Descriptors& t, DescriptorMatcher how) {
  std::vector<Nearest2> out(static_cast<std::size_t>(q.rows()),
                            {-1, std::numeric_limits<float>::infinity(),
                             std::numeric_limits<float>::infinity()});
  if (q.rows() == 0 || t.rows() == 0) return out;
  const int k = t.rows() >= 2 ? 2 : 1;
  if (how == DescriptorMatcher::kKdTree) {
    flann::Matrix<float> data(const_cast<float*>(t.data()), static_cast<std::size_t>(t.rows()),
                              static_cast<std::size_t>(t.cols()));
    flann::Index<flann::L2<float>> index(data, flann::KDTreeSingleIndexParams(15));
    index.buildIndex();
    std::vector<int> idx(static_cast<std::size_t>(q.rows()) * 2);
    std::vector<float> dist(idx.size());
    flann::Matrix<int> mi(idx.data(), static_cast<std::size_t>(q.rows()), static_cast<std::size_t>(k));
    flann::Matrix<float> md(dist.data(), static_cast<std::size_t>(q.rows()), static_cast<std::size_t>(k));
    flann::Matrix<float> mq(const_cast<float*>(q.data()), static_cast<std::size_t>(q.rows()),
                            static_cast<std::size_t>(q.cols()));
    flann::SearchParams sp(flann::FLANN_CHECKS_UNLIMITED);
    index.knnSearch(mq, mi, md, static_cast<std::size_t>(k), sp);
    for (std::size_t r = 0; r < out.size(); ++r) {
      out[r].index = mi[r][0];
      out[r].d1 = md[r][0];
      if (k == 2) out[r].d2 = md[r][1];
    }
    return out;
  }
  const Eigen::VectorXf qn = q.rowwise().squaredNorm();
  const Eigen::VectorXf tn = t.rowwise().squaredNorm();
  const Eigen::MatrixXf dot = q * t.transpose();
  for (Eigen::Index r = 0; r < q.rows(); ++r) {
    Nearest2& n = out[static_cast<std::size_t>(r)];
    for (Eigen::Index c = 0; c < t.rows(); ++c) {
      const float d = std::max(0.0f, qn(r) + tn(c) - 2.0f * dot(r, c));
      if (d < n.d1) {
        n.d2 = n.d1;
        n.d1 = d;
        n.index = static_cast<int>(c);
      } else if (d < n.d2) {
        n.d2 = d;
      }
    }
  }
  return out;
}

}  // namespace

std::vector<Match> MatchSift(const SiftDescriptors& a, const SiftDescriptors& b, double ratio,
                             DescriptorMatcher how) {
  std::vector<Match> out;
  if (a.rows() == 0 || b.rows() < 2) return out;
  const auto nn = NearestTwo(a, b, how);
  const auto r2 = static_cast<float>(ratio * ratio);
  for (std::size_t r = 0; r < nn.size(); ++r) {
    if (nn[r].index >= 0 && nn[r].d1 < r2 * nn[r].d2) {
      out.push_back({static_cast<int>(r), nn[r].index, std::sqrt(nn[r].d1)});
    }
  }
  return out;
}

std::vector<Match> MatchShot(const ShotDescriptors& a, const ShotDescriptors& b,
                             double max_sq_distance, DescriptorMatcher how) {
  std::vector<Match> out;
  if (a.rows() == 0 || b.rows() == 0) return out;
  // Keypoints on flat or uniformly curved regions all have nearly the same descriptor and would
  // match each other under any pose; a ratio test (nearest clearly closer than the second) keeps
  // only distinctive ones, as Lowe's test does for SIFT.
  constexpr float kRatioSq = 0.9f * 0.9f;
  const auto nn = NearestTwo(a, b, how);
  for (std::size_t r = 0; r < nn.size(); ++r) {
    if (nn[r].index < 0 || !(nn[r].d1 < max_sq_distance)) continue;
    if (nn[r].d1 > kRatioSq * nn[r].d2) continue;
    out.push_back({static_cast<int>(r), nn[r].index, nn[r].d1});
  }
  return out;
}

RigidFit RansacRigid(const std::vector<Eigen::Vector3f>& from, const std::vector<Eigen::Vector3f>& to,
                     int iterations, double threshold_m, std::uint64_t seed,
                     const std::vector<double>& weights) {
  RigidFit best;
  const std::size_t n = from.size();
  auto weight = [&](std::size_t i) { return weights.empty() ? 1.0 : weights[i]; };
  if (n < 3) return best;
  Rng rng(seed);
  const double thr2 = threshold_m * threshold_m;
  auto count = [&](const Eigen::Isometry3d& T, std::vector<int>* inl) {
    double c = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      if ((T * from[i].cast<double>() - to[i].cast<double>()).squaredNorm() < thr2) {
        c += weight(i);
        if (inl != nullptr) inl->push_back(static_cast<int>(i));
      }
    }
    return c;
  };
  auto fit = [&](const std::vector<int>& idx) {
    Eigen::Matrix3Xd src(3, static_cast<Eigen::Index>(idx.size()));
    Eigen::Matrix3Xd dst(3, static_cast<Eigen::Index>(idx.size()));
    for (std::size_t k = 0; k < idx.size(); ++k) {
      src.col(static_cast<Eigen::Index>(k)) = from[static_cast<std::size_t>(idx[k])].cast<double>();
      dst.col(static_cast<Eigen::Index>(k)) = to[static_cast<std::size_t>(idx[k])].cast<double>();
    }
    // Umeyama 1991 without scale: the least-squares rigid transform.
    Eigen::Matrix4d m = Eigen::umeyama(src, dst, false);
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.matrix() = m;
    return T;
  };
  double best_count = 0.0;
  Eigen::Isometry3d best_T = Eigen::Isometry3d::Identity();
  double total_weight = 0.0;
  for (std::size_t i = 0; i < n; ++i) total_weight += weight(i);
  constexpr int kMinRansacIterations = 100;
  int needed = iterations;
  for (int it = 0; it < iterations; ++it) {
    int i = static_cast<int>(rng.UniformInt(static_cast<std::uint64_t>(n)));
    int j = static_cast<int>(rng.UniformInt(static_cast<std::uint64_t>(n)));
    int k = static_cast<int>(rng.UniformInt(static_cast<std::uint64_t>(n)));
    if (i == j || j == k || i == k) continue;
    const Eigen::Vector3f a = from[static_cast<std::size_t>(i)], b = from[static_cast<std::size_t>(j)],
                          c = from[static_cast<std::size_t>(k)];
    // Reject degenerate (nearly collinear or tiny) samples, and samples whose pairwise distances
    // disagree between the two sides (a rigid motion preserves them).
    if (((b - a).cross(c - a)).norm() < 1e-6f) continue;
    const Eigen::Vector3f A = to[static_cast<std::size_t>(i)], B = to[static_cast<std::size_t>(j)],
                          C = to[static_cast<std::size_t>(k)];
    const float tol = static_cast<float>(2.0 * threshold_m);
    if (std::abs((b - a).norm() - (B - A).norm()) > tol || std::abs((c - a).norm() - (C - A).norm()) > tol ||
        std::abs((c - b).norm() - (C - B).norm()) > tol) {
      continue;
    }
    Eigen::Isometry3d T = fit({i, j, k});
    const double c3 = count(T, nullptr);
    if (c3 > best_count) {
      best_count = c3;
      best_T = T;
      // Adaptive stopping (Hartley & Zisserman 2004 §4.7.1): enough samples that one of them is
      // all inliers with probability 0.999, given the best inlier share so far.
      const double w = std::min(1.0, best_count / total_weight);
      const double all_in = w * w * w;
      needed = all_in >= 1.0 ? kMinRansacIterations
                             : std::max(kMinRansacIterations,
                                        static_cast<int>(std::ceil(std::log(1e-3) / std::log1p(-all_in))));
    }
    if (it + 1 >= needed) break;
  }
  if (best_count <= 0.0) return best;
  // Refine on the inliers twice (the inlier set can grow after the first refit).
  for (int round = 0; round < 2; ++round) {
    std::vector<int> inl;
    count(best_T, &inl);
    if (inl.size() < 3) break;
    best_T = fit(inl);
  }
  best.inliers.clear();
  count(best_T, &best.inliers);
  best.T = best_T;
  double ss = 0.0;
  for (int i : best.inliers) {
    ss += (best_T * from[static_cast<std::size_t>(i)].cast<double>() -
           to[static_cast<std::size_t>(i)].cast<double>()).squaredNorm();
  }
  best.rms_m = best.inliers.empty() ? 0.0 : std::sqrt(ss / static_cast<double>(best.inliers.size()));
  best.ok = best.inliers.size() >= 3;
  return best;
}

}  // namespace internal

OrganizedCloud RenderPoints(const std::vector<Eigen::Vector3f>& points,
                            const std::vector<Rgb8>& colors, const Eigen::Isometry3d& camera_T_points,
                            const CameraIntrinsics& k, int width, int height,
                            double point_spacing_m) {
  OrganizedCloud out(width, height, true);
  std::vector<float> zbuf(out.size(), std::numeric_limits<float>::infinity());
  const Eigen::Matrix3d R = camera_T_points.linear();
  const Eigen::Vector3d t = camera_T_points.translation();
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector3d p = R * points[i].cast<double>() + t;
    if (!(p.z() > 1e-3)) continue;
    const double fu = k.fx * p.x() / p.z() + k.cx;
    const double fv = k.fy * p.y() / p.z() + k.cy;
    const int size = std::max(1, static_cast<int>(std::ceil(point_spacing_m * k.fx / p.z())));
    const int u0 = static_cast<int>(std::floor(fu - 0.5 * (size - 1) + 0.5));
    const int v0 = static_cast<int>(std::floor(fv - 0.5 * (size - 1) + 0.5));
    const auto z = static_cast<float>(p.z());
    const Rgb8 colour = i < colors.size() ? colors[i] : Rgb8{128, 128, 128};
    for (int v = v0; v < v0 + size; ++v) {
      for (int u = u0; u < u0 + size; ++u) {
        if (u < 0 || v < 0 || u >= width || v >= height) continue;
        const std::size_t idx = out.Index(u, v);
        if (z < zbuf[idx]) {
          zbuf[idx] = z;
          // The pixel's own ray at the splat's depth, so the cloud stays a valid organized cloud.
          out.points[idx] = Eigen::Vector3f(static_cast<float>((u - k.cx) * p.z() / k.fx),
                                            static_cast<float>((v - k.cy) * p.z() / k.fy), z);
          out.colors[idx] = colour;
        }
      }
    }
  }
  // One hole-filling pass: an empty pixel with >= 5 filled 8-neighbours takes the nearest of
  // them (the splats of a sampled surface leave pinholes that would create false SIFT blobs).
  OrganizedCloud filled = out;
  for (int y = 1; y + 1 < height; ++y) {
    for (int x = 1; x + 1 < width; ++x) {
      const std::size_t idx = out.Index(x, y);
      if (out.IsValid(idx)) continue;
      int n = 0;
      std::size_t nearest = idx;
      float zmin = std::numeric_limits<float>::infinity();
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
          const std::size_t j = out.Index(x + dx, y + dy);
          if ((dx != 0 || dy != 0) && out.IsValid(j)) {
            ++n;
            if (zbuf[j] < zmin) {
              zmin = zbuf[j];
              nearest = j;
            }
          }
        }
      }
      if (n >= 5) {
        // Back-project the pixel at the neighbour's depth so the point lies on its ray.
        const double z = out.points[nearest].z();
        filled.points[idx] = Eigen::Vector3f(static_cast<float>((x - k.cx) * z / k.fx),
                                             static_cast<float>((y - k.cy) * z / k.fy),
                                             static_cast<float>(z));
        filled.colors[idx] = out.colors[nearest];
      }
    }
  }
  return filled;
}

namespace {

using internal::Match;
using internal::ViewFeatures;

ObjectView MakeView(const ViewFeatures& f, const Eigen::Isometry3d& model_T_camera) {
  ObjectView v;
  v.model_T_camera = model_T_camera;
  v.sift_pixels = f.sift_pixels;
  v.sift = f.sift;
  v.shot = f.shot;
  v.surface_colors = f.surface_colors;
  auto tr = [&](const std::vector<Eigen::Vector3f>& in) {
    std::vector<Eigen::Vector3f> out;
    out.reserve(in.size());
    for (const auto& p : in) out.push_back((model_T_camera * p.cast<double>()).cast<float>());
    return out;
  };
  v.sift_points = tr(f.sift_points);
  v.shot_points = tr(f.shot_points);
  v.surface = tr(f.surface);
  return v;
}

// Correspondences between a view's features (model frame) and an observation's features (camera
// frame), kept apart by kind: SIFT by ratio test, SHOT by nearest descriptor.
struct Correspondences {
  std::vector<Eigen::Vector3f> sift_model, sift_obs, shot_model, shot_obs;
  int size() const { return static_cast<int>(sift_model.size() + shot_model.size()); }
};

void Correspond(const ObjectModelOptions& o, const ObjectView& view, const ViewFeatures& obs,
                Correspondences& c) {
  for (const Match& m : internal::MatchSift(obs.sift, view.sift, o.sift_ratio, o.matcher)) {
    c.sift_obs.push_back(obs.sift_points[static_cast<std::size_t>(m.query)]);
    c.sift_model.push_back(view.sift_points[static_cast<std::size_t>(m.train)]);
  }
  for (const Match& m : internal::MatchShot(obs.shot, view.shot, o.shot_max_distance, o.matcher)) {
    c.shot_obs.push_back(obs.shot_points[static_cast<std::size_t>(m.query)]);
    c.shot_model.push_back(view.shot_points[static_cast<std::size_t>(m.train)]);
  }
}

// Pose from correspondences, texture first. SHOT describes local shape, and a symmetric object
// (box, can) produces the same depth image from symmetric viewpoints, so its SHOT matches support
// the symmetric poses as strongly as the true one, colour SHOT included. SIFT matches are
// distinctive: when at least kMinSiftInliers of them agree on a pose, that pose is taken and
// the SHOT matches only add their inliers; otherwise (plain, shape-defined objects such as mugs)
// SHOT alone decides, unless `texture_required` (registration of a textured view, see AddView).
// Seed 002 §2.4 combines both cues for exactly these two kinds of object.
constexpr int kMinSiftInliers = 8;
// Registration (RegisterView) is stricter than recognition: its hypothesis must come from one
// view with kMinSiftInliersPerView SIFT inliers, below which chance consensus among a dozen
// ratio-test matches is common, and kMinSiftInliersRegistration matches over all views must agree
// (a box turned by 180° gathered 8 chance SIFT inliers in ObjectModelSynthetic; true ones: 8–30).
constexpr int kMinSiftInliersPerView = 5;
constexpr int kMinSiftInliersRegistration = 10;

struct AlignFit {
  internal::RigidFit fit;
  int sift_inliers = 0;  // SIFT matches that agree with fit.T
  bool by_texture = false;
};

AlignFit Align(const ObjectModelOptions& o, const Correspondences& c, bool model_to_obs,
               std::uint64_t seed, bool texture_required = false) {
  const auto& sf = model_to_obs ? c.sift_model : c.sift_obs;
  const auto& st = model_to_obs ? c.sift_obs : c.sift_model;
  const auto& hf = model_to_obs ? c.shot_model : c.shot_obs;
  const auto& ht = model_to_obs ? c.shot_obs : c.shot_model;
  AlignFit out;
  internal::RigidFit& fit = out.fit;
  fit = internal::RansacRigid(sf, st, o.ransac_iterations, o.inlier_threshold_m, seed);
  out.by_texture = fit.ok && static_cast<int>(fit.inliers.size()) >= kMinSiftInliers;
  if (out.by_texture) {
    out.sift_inliers = static_cast<int>(fit.inliers.size());
  } else {
    out.sift_inliers = fit.ok ? static_cast<int>(fit.inliers.size()) : 0;
    if (texture_required) {
      fit.ok = false;
      return out;
    }
    fit = internal::RansacRigid(hf, ht, o.ransac_iterations, o.inlier_threshold_m, seed + 1);
    if (!fit.ok) return out;
  }
  // Add the inliers of the other cue under the chosen pose (indices past the first cue's).
  const bool texture = out.by_texture;
  const auto& of = texture ? hf : sf;
  const auto& ot = texture ? ht : st;
  const int base = static_cast<int>(texture ? sf.size() : hf.size());
  const double thr2 = o.inlier_threshold_m * o.inlier_threshold_m;
  double ss = fit.rms_m * fit.rms_m * static_cast<double>(fit.inliers.size());
  int other = 0;
  for (std::size_t i = 0; i < of.size(); ++i) {
    const double d2 = (fit.T * of[i].cast<double>() - ot[i].cast<double>()).squaredNorm();
    if (d2 < thr2) {
      ss += d2;
      fit.inliers.push_back(base + static_cast<int>(i));
      ++other;
    }
  }
  if (!texture) out.sift_inliers = other;
  fit.rms_m = fit.inliers.empty() ? 0.0 : std::sqrt(ss / static_cast<double>(fit.inliers.size()));
  return out;
}

// A view is textured when it has at least this many SIFT keypoints per surface sample (one per
// surface_leaf_m² voxel). Measured on the simulated catalogue at 0.9 m: printed objects 12–27 per
// 1000 samples, the same objects plain 1.6–6.6 (SIFT then fires only on the silhouette).
constexpr double kTexturedSiftPerSurfacePoint = 9e-3;

bool Textured(std::size_t sift, std::size_t surface) {
  return static_cast<double>(sift) >= kTexturedSiftPerSurfacePoint * static_cast<double>(surface);
}

// Registration of a new view against the model's registered views. Stricter than recognition:
// a wrong pose here is stacked into the model for good (and bundle adjustment then pulls other
// views onto it), while a missed registration only waits for a view in between. So a textured
// view must be placed by its print (kMinSiftInliers SIFT matches agreeing); on a rotationally
// symmetric shape a SHOT-only consensus is as strong for a wrong turn as for the right one.
struct Registration {
  bool ok = false;
  Eigen::Isometry3d model_T_camera = Eigen::Isometry3d::Identity();
  int inliers = 0;
  int sift_inliers = 0;
  std::string refusal;
};

Registration RegisterView(const ObjectModelOptions& o, const ObjectModel& model,
                          const ViewFeatures& f, std::uint64_t seed) {
  const bool textured = Textured(f.sift_points.size(), f.surface.size());
  Correspondences c;
  AlignFit a;
  if (textured) {
    // Hypotheses from one registered view at a time, verified on the matches of all views. A
    // hypothesis from every view's ratio-test matches at once lets the views that do not overlap
    // the new one add chance matches, and with a repetitive print 8 of them agree on a wrong turn
    // once a model has many views (seen on the mug: views placed 45–104° off); one view alone
    // misses the inliers its neighbour adds (a box side seen from 30° and 60°).
    std::vector<Correspondences> per_view(model.views.size());
    for (std::size_t v = 0; v < model.views.size(); ++v) {
      Correspond(o, model.views[v], f, per_view[v]);
      c.sift_obs.insert(c.sift_obs.end(), per_view[v].sift_obs.begin(), per_view[v].sift_obs.end());
      c.sift_model.insert(c.sift_model.end(), per_view[v].sift_model.begin(), per_view[v].sift_model.end());
      c.shot_obs.insert(c.shot_obs.end(), per_view[v].shot_obs.begin(), per_view[v].shot_obs.end());
      c.shot_model.insert(c.shot_model.end(), per_view[v].shot_model.begin(), per_view[v].shot_model.end());
    }
    const double thr2 = o.inlier_threshold_m * o.inlier_threshold_m;
    auto sift_inliers = [&](const Eigen::Isometry3d& T) {
      std::vector<int> in;
      for (std::size_t i = 0; i < c.sift_obs.size(); ++i) {
        if ((T * c.sift_obs[i].cast<double>() - c.sift_model[i].cast<double>()).squaredNorm() < thr2) {
          in.push_back(static_cast<int>(i));
        }
      }
      return in;
    };
    std::vector<int> best_in;
    for (std::size_t v = 0; v < model.views.size(); ++v) {
      const internal::RigidFit h = internal::RansacRigid(per_view[v].sift_obs, per_view[v].sift_model,
                                                         o.ransac_iterations, o.inlier_threshold_m, seed + v);
      if (!h.ok || static_cast<int>(h.inliers.size()) < kMinSiftInliersPerView) continue;
      std::vector<int> in = sift_inliers(h.T);
      if (in.size() > best_in.size()) best_in = std::move(in);
    }
    // The pose from all agreeing SIFT matches (a RANSAC on them alone refits and re-verifies).
    Correspondences agreed;
    for (int i : best_in) {
      agreed.sift_obs.push_back(c.sift_obs[static_cast<std::size_t>(i)]);
      agreed.sift_model.push_back(c.sift_model[static_cast<std::size_t>(i)]);
    }
    agreed.shot_obs = c.shot_obs;
    agreed.shot_model = c.shot_model;
    a = Align(o, agreed, /*model_to_obs=*/false, seed, /*texture_required=*/true);
    if (a.by_texture) {
      // The agreement over all matches under the final pose decides.
      a.sift_inliers = static_cast<int>(sift_inliers(a.fit.T).size());
      a.by_texture = a.sift_inliers >= kMinSiftInliersRegistration;
    }
  } else {
    for (const ObjectView& v : model.views) Correspond(o, v, f, c);
    a = Align(o, c, /*model_to_obs=*/false, seed);
  }
  Registration r;
  r.sift_inliers = a.sift_inliers;
  r.inliers = a.fit.ok ? static_cast<int>(a.fit.inliers.size()) : 0;
  if (textured && !a.by_texture) {
    r.refusal = fmt::format(
        "the print does not place the view: {} of {} SIFT matches agree on a pose (need {}); "
        "shape matches alone cannot tell the turns of a symmetric object apart",
        a.sift_inliers, c.sift_model.size(), kMinSiftInliersRegistration);
    return r;
  }
  if (!a.fit.ok || r.inliers < o.min_inliers) {
    r.refusal = fmt::format("{} consistent matches of {} (need {})", r.inliers, c.size(), o.min_inliers);
    return r;
  }
  r.ok = true;
  r.model_T_camera = a.fit.T;
  log::Debug("perception3d", "view {} of '{}': {} SIFT + {} SHOT matches, {} inliers ({} SIFT)",
             model.views.size(), model.label, c.sift_model.size(), c.shot_model.size(), r.inliers,
             r.sift_inliers);
  return r;
}

// The features of an unregistered view (stored in its camera frame) for another registration try.
ViewFeatures FeaturesOf(const ObjectView& v) {
  ViewFeatures f;
  f.sift_pixels = v.sift_pixels;
  f.sift_points = v.sift_points;
  f.sift = v.sift;
  f.shot_points = v.shot_points;
  f.shot = v.shot;
  f.surface = v.surface;
  f.surface_colors = v.surface_colors;
  return f;
}

// Reprojection residual of landmark X in a view with pose camera_T_model (angle-axis + t), with
// the view's intrinsics (Triggs et al. 2000 bundle adjustment, pinhole projection).
struct ReprojectionError {
  ReprojectionError(double u, double v, const CameraIntrinsics& k) : u_(u), v_(v), k_(k) {}
  template <typename T>
  bool operator()(const T* pose, const T* X, T* r) const {
    T p[3];
    ceres::AngleAxisRotatePoint(pose, X, p);
    p[0] += pose[3];
    p[1] += pose[4];
    p[2] += pose[5];
    if (p[2] <= T(1e-6)) return false;
    r[0] = T(k_.fx) * p[0] / p[2] + T(k_.cx) - T(u_);
    r[1] = T(k_.fy) * p[1] / p[2] + T(k_.cy) - T(v_);
    return true;
  }
  double u_, v_;
  CameraIntrinsics k_;
};

// Depth term of RGB-D bundle adjustment: the landmark seen in the camera should lie at the
// measured 3D point, weighted by the Kinect depth noise sigma(z) = 1.5e-3 z^2 (Khoshelham &
// Elberink 2012): the residual is in units of sigma(z), so the shared Huber scale treats one
// sigma of depth like one pixel.
struct DepthError {
  DepthError(const Eigen::Vector3d& measured, double scale) : m_(measured), s_(scale) {}
  template <typename T>
  bool operator()(const T* pose, const T* X, T* r) const {
    T p[3];
    ceres::AngleAxisRotatePoint(pose, X, p);
    r[0] = (p[2] + pose[5] - T(m_.z())) * T(s_);
    return true;
  }
  Eigen::Vector3d m_;
  double s_;
};

}  // namespace

// Huber scale of both BA terms (pixels / sigma(z)), and the multiple of it beyond which an
// observation counts as an outlier after the first solve (2 x 2 = 4 px, COLMAP's default
// maximum reprojection error).
constexpr double kBaHuberScale = 2.0;
constexpr double kBaOutlierScale = 2.0;

BundleAdjustmentSummary BundleAdjust(const ObjectModelOptions& o, ObjectModel& model) {
  BundleAdjustmentSummary s;
  Timer timer;
  const int nv = static_cast<int>(model.views.size());
  s.views = nv;
  if (nv < 2) {
    s.termination = "fewer than two views";
    return s;
  }
  // Tracks: union-find over all SIFT keypoints of all views, joined by SIFT matches that agree in
  // the model frame under the current poses. Wrong joins are prevented, not only dropped after the
  // first solve: a repetitive print (and on a cylinder the print near the silhouette) offers
  // look-alike keypoints a centimetre or two apart, and 4.4 % of the observations were such
  // outliers with a 2 cm radius. So a join needs
  //   - a mutual ratio-test match (each keypoint the other's nearest, both passing Lowe's test),
  //   - the two keypoints within ba_track_radius_m in the model frame, and
  //   - a track that keeps at most one keypoint per view (a surface point is seen once in a view;
  //     a second one means a wrong match chained two tracks: the track-consistency rule of
  //     multi-view matching, e.g. Moulon & Monasse 2012).
  // Measured on the 12-view catalogue study: the radius does most of the work (outliers 4.4 % ->
  // 0.05 % at 5 mm alone), the mutual match the rest (0.02 %; the ice tea bottle's worst view
  // 11.5° -> 9.7° off); the one-per-view rule refuses only a couple of joins there.
  std::vector<int> offset(static_cast<std::size_t>(nv) + 1, 0);
  for (int v = 0; v < nv; ++v) {
    offset[static_cast<std::size_t>(v) + 1] =
        offset[static_cast<std::size_t>(v)] + static_cast<int>(model.views[static_cast<std::size_t>(v)].sift_points.size());
  }
  std::vector<int> parent(static_cast<std::size_t>(offset.back()));
  std::iota(parent.begin(), parent.end(), 0);
  std::function<int(int)> find = [&](int x) {
    while (parent[static_cast<std::size_t>(x)] != x) {
      parent[static_cast<std::size_t>(x)] = parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(x)])];
      x = parent[static_cast<std::size_t>(x)];
    }
    return x;
  };
  const double radius2 = o.ba_track_radius_m * o.ba_track_radius_m;
  struct Join {
    int x, y;  // keypoints, global indices (offset[view] + keypoint)
  };
  std::vector<Join> joins;
  for (int a = 0; a < nv; ++a) {
    for (int b = a + 1; b < nv; ++b) {
      const ObjectView& va = model.views[static_cast<std::size_t>(a)];
      const ObjectView& vb = model.views[static_cast<std::size_t>(b)];
      std::vector<int> back(static_cast<std::size_t>(vb.sift.rows()), -1);
      for (const Match& m : internal::MatchSift(vb.sift, va.sift, o.sift_ratio, o.matcher)) {
        back[static_cast<std::size_t>(m.query)] = m.train;
      }
      for (const Match& m : internal::MatchSift(va.sift, vb.sift, o.sift_ratio, o.matcher)) {
        if (back[static_cast<std::size_t>(m.train)] != m.query) continue;
        if ((va.sift_points[static_cast<std::size_t>(m.query)] -
             vb.sift_points[static_cast<std::size_t>(m.train)]).squaredNorm() > radius2) {
          continue;
        }
        joins.push_back({offset[static_cast<std::size_t>(a)] + m.query,
                         offset[static_cast<std::size_t>(b)] + m.train});
      }
    }
  }
  // The views each track is seen in, sorted, kept at its root.
  auto view_of = [&](int k) {
    return static_cast<int>(std::upper_bound(offset.begin(), offset.end(), k) - offset.begin()) - 1;
  };
  std::vector<std::vector<int>> views_in(parent.size());
  for (std::size_t k = 0; k < parent.size(); ++k) views_in[k] = {view_of(static_cast<int>(k))};
  for (const Join& j : joins) {
    const int x = find(j.x);
    const int y = find(j.y);
    if (x == y) continue;
    std::vector<int>& vx = views_in[static_cast<std::size_t>(x)];
    std::vector<int>& vy = views_in[static_cast<std::size_t>(y)];
    std::vector<int> merged;
    std::merge(vx.begin(), vx.end(), vy.begin(), vy.end(), std::back_inserter(merged));
    if (std::adjacent_find(merged.begin(), merged.end()) != merged.end()) continue;  // a view twice
    const int root = std::min(x, y), child = std::max(x, y);
    parent[static_cast<std::size_t>(child)] = root;
    views_in[static_cast<std::size_t>(root)] = std::move(merged);
    views_in[static_cast<std::size_t>(child)].clear();
  }
  struct Obs {
    int view;
    int kp;
  };
  std::map<int, std::vector<Obs>> tracks;
  for (int v = 0; v < nv; ++v) {
    const int n = offset[static_cast<std::size_t>(v) + 1] - offset[static_cast<std::size_t>(v)];
    for (int k = 0; k < n; ++k) tracks[find(offset[static_cast<std::size_t>(v)] + k)].push_back({v, k});
  }
  // Pose parameters camera_T_model as angle-axis + translation.
  std::vector<std::array<double, 6>> poses(static_cast<std::size_t>(nv));
  for (int v = 0; v < nv; ++v) {
    const Eigen::Isometry3d cTm = model.views[static_cast<std::size_t>(v)].model_T_camera.inverse();
    Eigen::AngleAxisd aa(cTm.linear());
    Eigen::Vector3d w = aa.angle() * aa.axis();
    auto& P = poses[static_cast<std::size_t>(v)];
    P = {w.x(), w.y(), w.z(), cTm.translation().x(), cTm.translation().y(), cTm.translation().z()};
  }
  // One entry per observation of a track seen in two views or more; both RMS figures (all
  // observations, and the ones kept after outlier removal) are over these same entries before
  // and after, so before/after compare the same sets.
  struct Ref {
    int view;
    int kp;
    std::size_t landmark;
    ceres::ResidualBlockId reprojection = nullptr;
    ceres::ResidualBlockId depth = nullptr;
    Eigen::Vector3d camera_point;  // the measured 3D point in the camera (depth term)
    double depth_scale = 0.0;      // 1 / sigma(z)
    bool kept = true;
  };
  std::vector<Ref> refs;
  std::vector<std::array<double, 3>> landmarks;
  for (const auto& [root, obs] : tracks) {
    if (obs.size() < 2) continue;
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (const Obs& ob : obs) {
      const auto& v = model.views[static_cast<std::size_t>(ob.view)];
      const Eigen::Vector3d p = v.sift_points[static_cast<std::size_t>(ob.kp)].cast<double>();
      mean += p;
      const Eigen::Vector3d cam = v.model_T_camera.inverse() * p;
      const double sigma = 1.5e-3 * cam.z() * cam.z();
      refs.push_back({ob.view, ob.kp, landmarks.size(), nullptr, nullptr, cam, 1.0 / std::max(sigma, 1e-4), true});
    }
    mean /= static_cast<double>(obs.size());
    landmarks.push_back({mean.x(), mean.y(), mean.z()});
  }
  s.landmarks = static_cast<int>(landmarks.size());
  s.observations = static_cast<int>(refs.size());
  if (landmarks.empty()) {
    s.termination = "no feature seen in two views";
    s.time_s = timer.ElapsedSeconds();
    return s;
  }
  // Plain (unweighted, no loss) reprojection error of one observation under the given poses and
  // landmarks, and its depth residual in units of sigma(z); nullopt when behind the camera.
  using Poses = std::vector<std::array<double, 6>>;
  using Landmarks = std::vector<std::array<double, 3>>;
  auto reprojection = [&](const Ref& f, const Poses& P, const Landmarks& L) -> std::optional<double> {
    const Eigen::Vector2f px = model.views[static_cast<std::size_t>(f.view)].sift_pixels[static_cast<std::size_t>(f.kp)];
    ReprojectionError e(px.x(), px.y(), model.intrinsics);
    double r[2];
    if (!e(P[static_cast<std::size_t>(f.view)].data(), L[f.landmark].data(), r)) return std::nullopt;
    return std::hypot(r[0], r[1]);
  };
  auto depth_residual = [&](const Ref& f) {
    DepthError e(f.camera_point, f.depth_scale);
    double r = 0.0;
    e(poses[static_cast<std::size_t>(f.view)].data(), landmarks[f.landmark].data(), &r);
    return std::abs(r);
  };
  auto rms = [&](bool kept_only, const Poses& P, const Landmarks& L) {
    double ss = 0.0;
    int n = 0;
    for (const Ref& f : refs) {
      if (kept_only && !f.kept) continue;
      if (const auto e = reprojection(f, P, L)) {
        ss += *e * *e;
        ++n;
      }
    }
    return n > 0 ? std::sqrt(ss / n) : 0.0;
  };
  const Poses poses_before = poses;
  const Landmarks landmarks_before = landmarks;
  ceres::Problem::Options po;
  po.enable_fast_removal = true;  // outlier blocks are removed before the second solve
  ceres::Problem problem(po);
  for (Ref& f : refs) {
    const Eigen::Vector2f px = model.views[static_cast<std::size_t>(f.view)].sift_pixels[static_cast<std::size_t>(f.kp)];
    double* pose = poses[static_cast<std::size_t>(f.view)].data();
    f.reprojection = problem.AddResidualBlock(
        new ceres::AutoDiffCostFunction<ReprojectionError, 2, 6, 3>(
            new ReprojectionError(px.x(), px.y(), model.intrinsics)),
        new ceres::HuberLoss(kBaHuberScale), pose, landmarks[f.landmark].data());
    f.depth = problem.AddResidualBlock(
        new ceres::AutoDiffCostFunction<DepthError, 1, 6, 3>(new DepthError(f.camera_point, f.depth_scale)),
        new ceres::HuberLoss(kBaHuberScale), pose, landmarks[f.landmark].data());
  }
  problem.SetParameterBlockConstant(poses[0].data());  // gauge: the first view is the model frame.
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::SPARSE_SCHUR;
  so.max_num_iterations = o.ba_max_iterations;
  so.num_threads = 1;
  so.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  s.iterations = static_cast<int>(summary.iterations.size());
  s.cost_before = summary.initial_cost;
  s.cost_after = summary.final_cost;
  s.termination = summary.message;
  s.usable = summary.IsSolutionUsable();
  if (s.usable) {
    // Outlier rejection (standard practice, e.g. COLMAP's filtering after BA: Schonberger & Frahm
    // 2016): observations whose reprojection or depth residual after the first solve is beyond
    // kBaOutlierScale x the Huber scale are wrong track joins or mismatches the robust loss only
    // down-weighted; drop them (and tracks left with fewer than two views) and solve once more.
    std::vector<int> kept_per_landmark(landmarks.size(), 0);
    for (Ref& f : refs) {
      const auto e = reprojection(f, poses, landmarks);
      f.kept = e && *e <= kBaOutlierScale * kBaHuberScale && depth_residual(f) <= kBaOutlierScale * kBaHuberScale;
      if (f.kept) ++kept_per_landmark[f.landmark];
    }
    for (Ref& f : refs) {
      if (f.kept && kept_per_landmark[f.landmark] < 2) f.kept = false;
      if (!f.kept) {
        problem.RemoveResidualBlock(f.reprojection);
        problem.RemoveResidualBlock(f.depth);
        ++s.outlier_observations;
      }
    }
    if (s.outlier_observations > 0 && s.outlier_observations < s.observations) {
      ceres::Solver::Summary second;
      ceres::Solve(so, &problem, &second);
      s.iterations += static_cast<int>(second.iterations.size());
      s.termination = summary.message + "; after dropping outliers: " + second.message;
      if (!second.IsSolutionUsable()) s.usable = false;
    }
  }
  s.rms_before_px = rms(false, poses_before, landmarks_before);
  s.rms_inliers_before_px = rms(true, poses_before, landmarks_before);
  if (!s.usable) {
    s.rms_after_px = s.rms_before_px;
    s.rms_inliers_after_px = s.rms_inliers_before_px;
    s.time_s = timer.ElapsedSeconds();
    return s;
  }
  s.rms_after_px = rms(false, poses, landmarks);
  s.rms_inliers_after_px = rms(true, poses, landmarks);
  // Move every view's features to the refined model frame.
  for (int v = 0; v < nv; ++v) {
    auto& view = model.views[static_cast<std::size_t>(v)];
    const auto& P = poses[static_cast<std::size_t>(v)];
    Eigen::Vector3d w(P[0], P[1], P[2]);
    Eigen::Isometry3d cTm = Eigen::Isometry3d::Identity();
    if (w.norm() > 0) cTm.linear() = Eigen::AngleAxisd(w.norm(), w / w.norm()).toRotationMatrix();
    cTm.translation() = Eigen::Vector3d(P[3], P[4], P[5]);
    const Eigen::Isometry3d delta = cTm.inverse() * view.model_T_camera.inverse();
    auto move = [&](std::vector<Eigen::Vector3f>& pts) {
      for (auto& p : pts) p = (delta * p.cast<double>()).cast<float>();
    };
    move(view.sift_points);
    move(view.shot_points);
    move(view.surface);
    view.model_T_camera = cTm.inverse();
  }
  s.time_s = timer.ElapsedSeconds();
  return s;
}

Result<AddViewResult> AddView(const ObjectModelOptions& o, const ObjectObservation& obs,
                              ObjectModel& model) {
  CURIO_RETURN_IF_ERROR(o.Validate());
  CURIO_RETURN_IF_ERROR(obs.intrinsics.Validate());
  Timer timer;
  CURIO_ASSIGN_OR_RETURN(ViewFeatures f, internal::ExtractFeatures(o, obs, o.shot_keypoint_m, /*keep_surface=*/true));
  if (f.sift.rows() + f.shot.rows() < o.min_inliers) {
    return InvalidData(fmt::format("view has too few features ({} SIFT, {} SHOT; need {})",
                                   f.sift.rows(), f.shot.rows(), o.min_inliers));
  }
  AddViewResult r;
  r.sift_features = static_cast<int>(f.sift.rows());
  r.shot_features = static_cast<int>(f.shot.rows());
  Eigen::Isometry3d model_T_camera = Eigen::Isometry3d::Identity();
  if (model.views.empty()) {
    model.intrinsics = obs.intrinsics;
    model_T_camera.translation() = -f.centroid.cast<double>();
  } else {
    const Registration reg = RegisterView(o, model, f, o.seed + model.views.size());
    r.alignment_inliers = reg.inliers;
    r.sift_inliers = reg.sift_inliers;
    if (!reg.ok) {
      // Kept, not stacked: a later view between this one and the model may place it.
      model.unregistered.push_back(MakeView(f, Eigen::Isometry3d::Identity()));
      r.why_unregistered = fmt::format("cannot register the new view to model '{}': {}; kept unregistered",
                                       model.label, reg.refusal);
      r.view_index = static_cast<int>(model.unregistered.size()) - 1;
      r.time_s = timer.ElapsedSeconds();
      return r;
    }
    model_T_camera = reg.model_T_camera;
  }
  model.views.push_back(MakeView(f, model_T_camera));
  r.registered = true;
  r.view_index = static_cast<int>(model.views.size()) - 1;
  // The new view may bridge the gap to views refused before: retry them until none places.
  std::vector<int> pending(model.unregistered.size());
  std::iota(pending.begin(), pending.end(), 0);
  for (bool placed = true; placed;) {
    placed = false;
    for (std::size_t i = 0; i < pending.size(); ++i) {
      const ViewFeatures pf = FeaturesOf(model.unregistered[i]);
      const Registration reg = RegisterView(o, model, pf, o.seed + model.views.size());
      if (!reg.ok) continue;
      model.views.push_back(MakeView(pf, reg.model_T_camera));
      r.registered_from_pending.push_back(pending[i]);
      model.unregistered.erase(model.unregistered.begin() + static_cast<std::ptrdiff_t>(i));
      pending.erase(pending.begin() + static_cast<std::ptrdiff_t>(i));
      placed = true;
      break;
    }
  }
  if (o.bundle_adjust && model.views.size() >= 2) r.bundle_adjustment = BundleAdjust(o, model);
  model.calibrated = false;  // the self-knowledge must be relearned for the new view set.
  r.time_s = timer.ElapsedSeconds();
  return r;
}

namespace internal {

Detection DetectOne(const ObjectModelOptions& o, const ObjectModel& model, const ViewFeatures& scene) {
  // Raw confidence: saturating in the inlier count (chance consensus among random matches stays
  // at a few inliers) and scaled by how tight the fit is relative to the threshold.
  auto score = [&](Detection& d) {
    d.inlier_ratio = d.correspondences > 0 ? static_cast<double>(d.inliers) / d.correspondences : 0.0;
    const double count_term = 1.0 - std::exp(-std::max(0, d.inliers - 3) / 12.0);
    const double fit_term = d.inliers > 0 ? std::max(0.0, 1.0 - d.residual_m / o.inlier_threshold_m) : 0.0;
    d.confidence = count_term * (0.5 + 0.5 * fit_term);
    d.probability = model.calibrated ? model.confidence_calibration(d.confidence) : d.confidence;
    d.found = d.inliers >= o.min_inliers && d.probability >= 0.5;
  };
  // The best-supported view of `list` replaces the detection when it has more inliers (RANSAC
  // seeds continue from `seed_base`).
  Detection best;
  best.label = model.label;
  auto search = [&](const std::vector<ObjectView>& list, bool registered, std::uint64_t seed_base) {
    for (std::size_t v = 0; v < list.size(); ++v) {
      Correspondences c;
      Correspond(o, list[v], scene, c);
      const RigidFit fit = Align(o, c, /*model_to_obs=*/true, o.seed + seed_base + v).fit;
      const int inl = fit.ok ? static_cast<int>(fit.inliers.size()) : 0;
      if (inl <= best.inliers) continue;
      best.inliers = inl;
      best.correspondences = c.size();
      best.best_view = static_cast<int>(v);
      best.registered = registered;
      best.camera_T_model = fit.T;
      best.residual_m = fit.rms_m;
    }
  };
  // View-based recognition (§2.4) matches each stored view on its own, so a view that waits for
  // registration still recognises the object; only its pose is in its own frame.
  search(model.views, /*registered=*/true, 0);
  score(best);
  const bool found_registered = best.found;
  search(model.unregistered, /*registered=*/false, model.views.size());
  score(best);
  best.found_registered = found_registered;
  return best;
}

}  // namespace internal

Result<RecognitionResult> Recognise(const ObjectModelOptions& o,
                                    const std::vector<const ObjectModel*>& models,
                                    const ObjectObservation& scene) {
  CURIO_RETURN_IF_ERROR(o.Validate());
  CURIO_RETURN_IF_ERROR(scene.intrinsics.Validate());
  Timer timer;
  CURIO_ASSIGN_OR_RETURN(ViewFeatures f, internal::ExtractFeatures(o, scene, o.shot_scene_keypoint_m, /*keep_surface=*/false));
  RecognitionResult r;
  for (const ObjectModel* m : models) {
    CURIO_CHECK(m != nullptr) << "null model";
    if (m->views.empty()) {
      return InvalidData(fmt::format("model '{}' has no views", m->label));
    }
    r.detections.push_back(internal::DetectOne(o, *m, f));
  }
  std::stable_sort(r.detections.begin(), r.detections.end(),
                   [](const Detection& a, const Detection& b) { return a.probability > b.probability; });
  r.time_s = timer.ElapsedSeconds();
  return r;
}

}  // namespace curio::perception3d
