// SPDX-License-Identifier: MIT
// Ray-casting RGB-D renderer with a Kinect-like sensor model (world.h).
#include <algorithm>
#include <cmath>
#include <limits>
#include <thread>

#include "curio/session/world.h"
#include "texture.h"

namespace curio::session {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kPi = 3.14159265358979323846;
constexpr double kFloorZ = -0.72;  // floor below the table top

struct Hit {
  double t = kInf;
  Eigen::Vector3d normal{0, 0, 1};  // base frame
  double s = 0.0, u = 0.0;          // surface parameters in [0, 1)
  int face = 0;                     // distinguishes caps / box faces for the label
};

/// Object prepared for ray casting: pose and bounding sphere.
struct Prepared {
  const ObjectModel* model = nullptr;
  Eigen::Vector3d origin;  // base centre on the table
  double c = 1.0, s = 0.0; // cos / sin of yaw
  Eigen::Vector3d centre;  // bounding sphere
  double radius = 0.0;
  int x0 = 0, x1 = -1, y0 = 0, y1 = -1;  // screen bounding box (inclusive)
};

inline Eigen::Vector3d ToLocal(const Prepared& p, const Eigen::Vector3d& v) {
  return {p.c * v.x() + p.s * v.y(), -p.s * v.x() + p.c * v.y(), v.z()};
}
inline Eigen::Vector3d ToWorld(const Prepared& p, const Eigen::Vector3d& v) {
  return {p.c * v.x() - p.s * v.y(), p.s * v.x() + p.c * v.y(), v.z()};
}

/// Slab test against an axis-aligned box [lo, hi] in local coordinates.
bool IntersectBox(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Eigen::Vector3d& lo,
                  const Eigen::Vector3d& hi, double tmin, Hit* hit) {
  double t0 = tmin, t1 = kInf;
  int axis = -1;
  double sign = 0.0;
  for (int a = 0; a < 3; ++a) {
    if (std::abs(d[a]) < 1e-12) {
      if (o[a] < lo[a] || o[a] > hi[a]) return false;
      continue;
    }
    double ta = (lo[a] - o[a]) / d[a];
    double tb = (hi[a] - o[a]) / d[a];
    double sg = -1.0;
    if (ta > tb) {
      std::swap(ta, tb);
      sg = 1.0;
    }
    if (ta > t0) {
      t0 = ta;
      axis = a;
      sign = sg;
    }
    t1 = std::min(t1, tb);
    if (t0 > t1) return false;
  }
  if (axis < 0) return false;  // ray starts inside
  hit->t = t0;
  hit->normal = Eigen::Vector3d::Zero();
  hit->normal[axis] = sign;
  const Eigen::Vector3d p = o + t0 * d;
  const int a1 = (axis + 1) % 3, a2 = (axis + 2) % 3;
  hit->s = (p[a1] - lo[a1]) / (hi[a1] - lo[a1]);
  hit->u = (p[a2] - lo[a2]) / (hi[a2] - lo[a2]);
  hit->face = axis * 2 + (sign > 0 ? 1 : 0);
  return true;
}

/// Infinite cylinder about local axis `ax` (0 = x, 2 = z) with radius r, clipped to [0, len]
/// along the axis (offset `centre` for the other two coordinates), with flat caps.
bool IntersectCylinder(const Eigen::Vector3d& o, const Eigen::Vector3d& d, int ax, double r,
                       double lo, double hi, const Eigen::Vector2d& centre, double tmin, Hit* hit) {
  const int a1 = ax == 2 ? 0 : 1, a2 = ax == 2 ? 1 : 2;
  const double ox = o[a1] - centre[0], oy = o[a2] - centre[1];
  const double dx = d[a1], dy = d[a2];
  double best = kInf;
  Hit h;
  const double A = dx * dx + dy * dy;
  if (A > 1e-14) {
    const double B = ox * dx + oy * dy;
    const double C = ox * ox + oy * oy - r * r;
    const double disc = B * B - A * C;
    if (disc >= 0.0) {
      const double t = (-B - std::sqrt(disc)) / A;
      if (t > tmin) {
        const double along = o[ax] + t * d[ax];
        if (along >= lo && along <= hi) {
          best = t;
          const double px = ox + t * dx, py = oy + t * dy;
          h.normal = Eigen::Vector3d::Zero();
          h.normal[a1] = px / r;
          h.normal[a2] = py / r;
          h.s = (std::atan2(py, px) + kPi) / (2.0 * kPi);
          h.u = (along - lo) / (hi - lo);
          h.face = 0;
        }
      }
    }
  }
  if (std::abs(d[ax]) > 1e-12) {
    for (int cap = 0; cap < 2; ++cap) {
      const double plane = cap == 0 ? lo : hi;
      const double t = (plane - o[ax]) / d[ax];
      if (t <= tmin || t >= best) continue;
      const double px = ox + t * dx, py = oy + t * dy;
      if (px * px + py * py > r * r) continue;
      best = t;
      h.normal = Eigen::Vector3d::Zero();
      h.normal[ax] = cap == 0 ? -1.0 : 1.0;
      h.s = 0.5 + 0.5 * px / r;
      h.u = 0.5 + 0.5 * py / r;
      h.face = 1 + cap;
    }
  }
  if (best == kInf) return false;
  h.t = best;
  *hit = h;
  return true;
}

bool IntersectObject(const Prepared& p, const Eigen::Vector3d& ro, const Eigen::Vector3d& rd,
                     double tmin, Hit* hit) {
  // Bounding sphere rejection.
  const Eigen::Vector3d oc = ro - p.centre;
  const double b = oc.dot(rd);
  const double cc = oc.squaredNorm() - p.radius * p.radius;
  const double dd = rd.squaredNorm();
  if (b * b - dd * cc < 0.0) return false;
  const Eigen::Vector3d o = ToLocal(p, ro - p.origin);
  const Eigen::Vector3d d = ToLocal(p, rd);
  const Eigen::Vector3d& sz = p.model->size;
  bool ok = false;
  switch (p.model->primitive) {
    case Primitive::kBox:
      ok = IntersectBox(o, d, {-sz.x() / 2, -sz.y() / 2, 0.0}, {sz.x() / 2, sz.y() / 2, sz.z()},
                        tmin, hit);
      break;
    case Primitive::kCylinder:
      ok = IntersectCylinder(o, d, 2, sz.x() / 2, 0.0, sz.z(), {0.0, 0.0}, tmin, hit);
      break;
    case Primitive::kLyingCylinder:
      ok = IntersectCylinder(o, d, 0, sz.y() / 2, -sz.x() / 2, sz.x() / 2, {0.0, sz.y() / 2},
                             tmin, hit);
      break;
    case Primitive::kSphere: {
      const double r = sz.x() / 2;
      const Eigen::Vector3d q = o - Eigen::Vector3d(0, 0, r);
      const double B = q.dot(d), A = d.squaredNorm(), C = q.squaredNorm() - r * r;
      const double disc = B * B - A * C;
      if (disc < 0.0) return false;
      const double t = (-B - std::sqrt(disc)) / A;
      if (t <= tmin) return false;
      const Eigen::Vector3d n = (q + t * d) / r;
      hit->t = t;
      hit->normal = n;
      hit->s = (std::atan2(n.y(), n.x()) + kPi) / (2.0 * kPi);
      hit->u = std::acos(std::clamp(n.z(), -1.0, 1.0)) / kPi;
      hit->face = 0;
      ok = true;
      break;
    }
  }
  if (ok) hit->normal = ToWorld(p, hit->normal);
  return ok;
}

inline std::uint32_t Hash(std::uint32_t a, std::uint32_t b, std::uint32_t c) {
  std::uint32_t h = a * 0x9E3779B1u ^ (b + 0x7F4A7C15u) * 0x85EBCA77u ^ (c + 0x165667B1u) * 0xC2B2AE3Du;
  h ^= h >> 15;
  h *= 0x2C1B3C6Du;
  h ^= h >> 12;
  h *= 0x297A2D39u;
  h ^= h >> 15;
  return h;
}

/// The lattice values of the value noise: 1024 x 1024 uniform values in [-1, 1] from the hash,
/// computed once (a table lookup per lattice corner instead of a hash: the noise was a third of
/// the render time). The lattice wraps every 1024 cells (17 m at the table's finest 60 cells/m).
const std::vector<float>& Lattice() {
  static const std::vector<float> table = [] {
    std::vector<float> t(1024u * 1024u);
    for (std::uint32_t y = 0; y < 1024; ++y)
      for (std::uint32_t x = 0; x < 1024; ++x)
        t[y * 1024u + x] = static_cast<float>(static_cast<double>(Hash(x, y, 0x5eedu) & 0xFFFF) / 32767.5 - 1.0);
    return t;
  }();
  return table;
}

/// Bilinear value noise in [-1, 1]; `seed` shifts the lattice so that textures differ.
double ValueNoise(double x, double y, std::uint32_t seed) {
  const double fx = std::floor(x), fy = std::floor(y);
  const std::uint32_t sx = Hash(seed, 1u, 2u), sy = Hash(seed, 3u, 4u);
  const auto ix = (static_cast<std::uint32_t>(static_cast<std::int64_t>(fx)) + sx) & 1023u;
  const auto iy = (static_cast<std::uint32_t>(static_cast<std::int64_t>(fy)) + sy) & 1023u;
  const std::uint32_t ix1 = (ix + 1) & 1023u, iy1 = (iy + 1) & 1023u;
  const double tx = x - fx, ty = y - fy;
  const float* t = Lattice().data();
  const double a = t[iy * 1024u + ix], b = t[iy * 1024u + ix1], c = t[iy1 * 1024u + ix],
               d = t[iy1 * 1024u + ix1];
  return (a * (1 - tx) + b * tx) * (1 - ty) + (c * (1 - tx) + d * tx) * ty;
}

/// Albedo (0..1 per channel) of object surface point: predominant colour with texture variation,
/// and a printed label (background + dark glyph blocks) on part of the surface.
Eigen::Vector3d ObjectAlbedo(const ObjectModel& m, std::uint32_t model_id, const Hit& h) {
  Eigen::Vector3d base(m.rgb[0], m.rgb[1], m.rgb[2]);
  base /= 255.0;
  const bool side = m.primitive == Primitive::kBox ? (h.face == 1 || h.face == 3)  // x/y faces
                                                   : h.face == 0;
  if (side && h.s < m.label_fraction && h.u > 0.3 && h.u < 0.7) {
    // Label: a grid of 10 x 4 glyph cells, each ink or background by a hash of (model, cell).
    const double ls = h.s / m.label_fraction;
    const double lu = (h.u - 0.3) / 0.4;
    const auto cs = static_cast<std::uint32_t>(ls * 10.0);
    const auto cu = static_cast<std::uint32_t>(lu * 4.0);
    const bool border = ls < 0.04 || ls > 0.96 || lu < 0.08 || lu > 0.92;
    const bool ink = !border && (Hash(model_id, cs, cu) & 3u) == 0u;
    if (ink) return Eigen::Vector3d(0.08, 0.08, 0.1);
    Eigen::Vector3d lab(m.label_rgb[0], m.label_rgb[1], m.label_rgb[2]);
    return lab / 255.0;
  }
  const double n = ValueNoise(h.s * 24.0, h.u * 12.0, model_id * 7919u + static_cast<std::uint32_t>(h.face));
  return (base * (1.0 + 0.07 * n)).cwiseMin(1.0);
}

Eigen::Vector3d TableAlbedo(const Eigen::Vector3d& p) {
  const double grain = ValueNoise(p.x() * 60.0, p.y() * 6.0, 17u);
  const double n = ValueNoise(p.x() * 20.0, p.y() * 20.0, 23u);
  const double k = 1.0 + 0.06 * grain + 0.03 * n;
  return Eigen::Vector3d(0.70, 0.58, 0.44) * k;
}

}  // namespace

Renderer::Renderer(SensorModel sensor, int threads)
    : sensor_(sensor), threads_(threads), normals_(1u << 16) {
  Rng table(0x6e6f697365ULL);  // fixed: the table is part of the sensor model, not of a run
  for (auto& v : normals_) v = static_cast<float>(table.Normal());
}

RenderedFrame Renderer::Render(const Scene& scene, const Camera& camera, Rng& rng,
                               bool ideal) const {
  const Intrinsics& K = camera.intrinsics;
  const int W = K.width, H = K.height;
  const std::size_t N = static_cast<std::size_t>(W) * static_cast<std::size_t>(H);
  RenderedFrame out;
  out.color = perception3d::ColorImage(W, H);
  out.depth = perception3d::DepthImage(W, H, 0.001);
  out.labels.assign(N, 0);
  std::vector<double> z(N, 0.0);           // ideal depth along the optical axis
  std::vector<Eigen::Vector3d> albedo(N);  // for shading after the geometry pass
  std::vector<double> shade(N, 0.0);

  Eigen::Vector3d R, D, F;
  camera.Axes(&R, &D, &F);
  const Eigen::Vector3d C = camera.position;
  const Eigen::Vector3d projector = C - sensor_.baseline * R;
  const Eigen::Vector3d light = Eigen::Vector3d(-0.3, 0.2, 1.0).normalized();

  std::vector<Prepared> objs;
  objs.reserve(scene.objects.size());
  out.objects.resize(scene.objects.size());
  for (std::size_t k = 0; k < scene.objects.size(); ++k) {
    const PlacedObject& o = scene.objects[k];
    out.objects[k].id = o.id;
    Prepared p;
    p.model = &Catalogue().at(o.model);
    p.origin = {o.xy.x(), o.xy.y(), 0.0};
    p.c = std::cos(o.yaw);
    p.s = std::sin(o.yaw);
    const Eigen::Vector3d& sz = p.model->size;
    p.centre = p.origin + Eigen::Vector3d(0, 0, sz.z() / 2);
    p.radius = 0.5 * sz.norm() + 1e-3;
    // Screen box from the projected bounding sphere's cube corners.
    double u0 = kInf, u1 = -kInf, v0 = kInf, v1 = -kInf;
    bool behind = false;
    for (int c = 0; c < 8; ++c) {
      const Eigen::Vector3d corner =
          p.centre + p.radius * Eigen::Vector3d(c & 1 ? 1 : -1, c & 2 ? 1 : -1, c & 4 ? 1 : -1);
      double u, v;
      if (!camera.Project(corner, &u, &v)) {
        behind = true;
        break;
      }
      u0 = std::min(u0, u), u1 = std::max(u1, u), v0 = std::min(v0, v), v1 = std::max(v1, v);
    }
    if (behind) {
      p.x0 = 0, p.x1 = W - 1, p.y0 = 0, p.y1 = H - 1;
    } else {
      p.x0 = static_cast<int>(std::max(0.0, std::floor(u0)));
      p.x1 = static_cast<int>(std::min(static_cast<double>(W - 1), std::ceil(u1)));
      p.y0 = static_cast<int>(std::max(0.0, std::floor(v0)));
      p.y1 = static_cast<int>(std::min(static_cast<double>(H - 1), std::ceil(v1)));
    }
    objs.push_back(p);
  }
  const Table& table = scene.table;
  // Rows are independent in both passes, so they are split into contiguous chunks rendered by
  // threads; counters are per chunk and summed in chunk order, and the sensor noise is a hash of
  // (frame seed, pixel) rather than a sequential stream, so the frame does not depend on the
  // number of threads.
  struct Chunk {
    std::vector<std::array<int, 4>> boxes;
    std::vector<int> visible, projected;
  };
  const int threads = std::clamp(threads_, 1, 16);
  std::vector<Chunk> chunks(static_cast<std::size_t>(threads));
  for (auto& c : chunks) {
    c.boxes.assign(objs.size(), {W, H, -1, -1});
    c.visible.assign(objs.size(), 0);
    c.projected.assign(objs.size(), 0);
  }
  auto geometry = [&](int v_begin, int v_end, Chunk& chunk) {
  std::vector<int> row_objs;
  for (int v = v_begin; v < v_end; ++v) {
    row_objs.clear();
    for (int k = 0; k < static_cast<int>(objs.size()); ++k)
      if (v >= objs[static_cast<std::size_t>(k)].y0 && v <= objs[static_cast<std::size_t>(k)].y1)
        row_objs.push_back(k);
    const Eigen::Vector3d row_dir = F + D * ((v - K.cy) / K.fy);
    for (int u = 0; u < W; ++u) {
      const std::size_t i = static_cast<std::size_t>(v) * static_cast<std::size_t>(W) +
                            static_cast<std::size_t>(u);
      const Eigen::Vector3d dir = row_dir + R * ((u - K.cx) / K.fx);  // forward component = 1
      Hit best;
      int best_obj = -1;
      for (int k : row_objs) {
        const Prepared& p = objs[static_cast<std::size_t>(k)];
        if (u < p.x0 || u > p.x1) continue;
        Hit h;
        if (IntersectObject(p, C, dir, 1e-6, &h)) {
          ++chunk.projected[static_cast<std::size_t>(k)];
          if (h.t < best.t) {
            best = h;
            best_obj = k;
          }
        }
      }
      Eigen::Vector3d a;
      Eigen::Vector3d normal;
      if (best_obj >= 0) {
        const Prepared& p = objs[static_cast<std::size_t>(best_obj)];
        const auto model_id = static_cast<std::uint32_t>(scene.objects[static_cast<std::size_t>(best_obj)].model);
        a = textured_ ? internal::PrintedAlbedo(*p.model, model_id, ToLocal(p, C + best.t * dir - p.origin))
                      : ObjectAlbedo(*p.model, model_id, best);
        normal = best.normal;
        out.labels[i] = static_cast<std::uint8_t>(best_obj + 1);
        auto& b = chunk.boxes[static_cast<std::size_t>(best_obj)];
        b[0] = std::min(b[0], u), b[1] = std::min(b[1], v), b[2] = std::max(b[2], u),
        b[3] = std::max(b[3], v);
        ++chunk.visible[static_cast<std::size_t>(best_obj)];
      } else if (dir.z() < 0.0) {
        double t = -C.z() / dir.z();
        Eigen::Vector3d pt = C + t * dir;
        if (pt.x() >= table.x_min && pt.x() <= table.x_max && pt.y() >= table.y_min &&
            pt.y() <= table.y_max) {
          a = TableAlbedo(pt);
        } else {
          t = (kFloorZ - C.z()) / dir.z();
          pt = C + t * dir;
          a = Eigen::Vector3d(0.33, 0.33, 0.35) *
              (1.0 + 0.05 * ValueNoise(pt.x() * 8.0, pt.y() * 8.0, 31u));
        }
        best.t = t;
        normal = {0, 0, 1};
      } else {
        continue;  // above the horizon: nothing within range, black and no depth
      }
      z[i] = best.t;
      albedo[i] = a;
      shade[i] = 0.45 + 0.6 * std::max(0.0, normal.dot(light));
      // Projector shadow (Kinect): depth is missing where the projector cannot see the point.
      if (sensor_.shadows && !ideal) {
        const Eigen::Vector3d pt = C + best.t * dir;
        const Eigen::Vector3d to_proj = projector - pt;
        bool shadowed = normal.dot(to_proj) <= 0.0;
        for (std::size_t k = 0; k < objs.size() && !shadowed; ++k) {
          Hit h;
          if (IntersectObject(objs[k], pt + 1e-4 * normal, to_proj, 1e-6, &h) && h.t < 1.0)
            shadowed = true;
        }
        if (shadowed) z[i] = -z[i];  // marked; colour is still seen
      }
    }
  }
  };
  auto parallel_rows = [&](const auto& fn) {
    std::vector<std::thread> pool;
    for (int t = 1; t < threads; ++t)
      pool.emplace_back([&, t] { fn(H * t / threads, H * (t + 1) / threads, chunks[static_cast<std::size_t>(t)]); });
    fn(0, H / threads, chunks[0]);
    for (auto& th : pool) th.join();
  };
  parallel_rows(geometry);

  std::vector<std::array<int, 4>> boxes(objs.size(), {W, H, -1, -1});
  for (const Chunk& c : chunks)
    for (std::size_t k = 0; k < objs.size(); ++k) {
      out.objects[k].visible_pixels += c.visible[k];
      out.objects[k].projected_pixels += c.projected[k];
      boxes[k][0] = std::min(boxes[k][0], c.boxes[k][0]);
      boxes[k][1] = std::min(boxes[k][1], c.boxes[k][1]);
      boxes[k][2] = std::max(boxes[k][2], c.boxes[k][2]);
      boxes[k][3] = std::max(boxes[k][3], c.boxes[k][3]);
    }
  for (std::size_t k = 0; k < objs.size(); ++k) {
    RenderedObject& ro = out.objects[k];
    if (ro.visible_pixels > 0) {
      ro.box = {boxes[k][0], boxes[k][1], boxes[k][2] + 1, boxes[k][3] + 1};
      ro.touches_border = ro.box[0] == 0 || ro.box[1] == 0 || ro.box[2] == W || ro.box[3] == H;
    }
  }

  // Sensor pass: colour noise + brightness shift, depth edges, axial noise, disparity quantisation.
  const double fb = sensor_.disparity_focal * sensor_.baseline;
  const double q = sensor_.disparity_subpixel;
  const float* normal_table = normals_.data();
  const std::uint64_t frame_seed = ideal ? 0 : rng.Next();
  auto sensor = [&](int v_begin, int v_end, Chunk&) {
  for (int v = v_begin; v < v_end; ++v) {
    for (int u = 0; u < W; ++u) {
      const std::size_t i = static_cast<std::size_t>(v) * static_cast<std::size_t>(W) +
                            static_cast<std::size_t>(u);
      // 64 random bits per pixel: SplitMix64 of (frame seed, pixel) — four 16-bit normal draws.
      std::uint64_t state = frame_seed ^ (0x9E3779B97F4A7C15ULL * (i + 1));
      const std::uint64_t bits = ideal ? 0 : SplitMix64(state);
      auto gauss = [&](int slot) {
        return static_cast<double>(normal_table[(bits >> (16 * slot)) & 0xFFFF]);
      };
      // Colour: P' = A + P (seeds/001 eq. 3.1) plus per-channel noise.
      const Eigen::Vector3d lin = albedo[i] * shade[i] * 255.0;
      double ch[3];
      for (int c = 0; c < 3; ++c) {
        double val = z[i] == 0.0 ? 0.0 : lin[c];
        if (!ideal) val += sensor_.brightness + sensor_.colour_noise * gauss(c);
        ch[c] = std::floor(std::clamp(val, 0.0, 255.0) + 0.5);  // round half up, >= 0
      }
      out.color.pixels[i] = {static_cast<std::uint8_t>(ch[0]), static_cast<std::uint8_t>(ch[1]),
                             static_cast<std::uint8_t>(ch[2])};
      double zi = z[i];
      if (zi <= 0.0) continue;  // no surface, or projector shadow
      if (!ideal) {
        // Depth edge: the far side of a jump loses its reading with probability edge_dropout.
        bool edge = false;
        const int du[4] = {-1, 1, 0, 0}, dv[4] = {0, 0, -1, 1};
        for (int n = 0; n < 4 && !edge; ++n) {
          const int uu = u + du[n], vv = v + dv[n];
          if (uu < 0 || vv < 0 || uu >= W || vv >= H) continue;
          const double zn = std::abs(z[static_cast<std::size_t>(vv) * static_cast<std::size_t>(W) +
                                       static_cast<std::size_t>(uu)]);
          if (zn > 0.0 && zi - zn > sensor_.edge_jump * zi) edge = true;
        }
        if (edge && static_cast<double>(SplitMix64(state) >> 11) * 0x1.0p-53 < sensor_.edge_dropout) continue;
        // Axial noise sigma(z) = a + b (z - 0.4)^2 (Nguyen et al. 2012).
        const double sigma = sensor_.noise_a + sensor_.noise_b * (zi - 0.4) * (zi - 0.4);
        zi += sigma * gauss(3);
        // Disparity quantisation: d = f b / z in 1/q pixel steps (Khoshelham & Elberink 2012).
        const double disp = std::floor(q * fb / zi + 0.5) / q;  // positive: round half up
        if (disp <= 0.0) continue;
        zi = fb / disp;
      }
      if (zi < sensor_.min_range || zi > sensor_.max_range) continue;
      out.depth.raw[i] = static_cast<std::uint16_t>(zi * 1000.0 + 0.5);  // zi > 0: round
    }
  }
  };
  parallel_rows(sensor);
  return out;
}

FrameTruth RenderedFrame::Truth(int frame_index) const {
  FrameTruth ft;
  ft.frame = frame_index;
  for (std::size_t k = 0; k < objects.size(); ++k) {
    const RenderedObject& ro = objects[k];
    if (ro.visible_pixels == 0) continue;
    ObjectInFrame of;
    of.object = ro.id;
    of.box = ro.box;
    of.visible_fraction =
        std::round(1e4 * static_cast<double>(ro.visible_pixels) / std::max(1, ro.projected_pixels)) / 1e4;
    of.touches_border = ro.touches_border;
    std::vector<std::uint8_t> mask(labels.size());
    for (std::size_t i = 0; i < labels.size(); ++i) mask[i] = labels[i] == k + 1 ? 1 : 0;
    of.mask_rle = EncodeMaskRle(mask);
    ft.objects.push_back(std::move(of));
  }
  return ft;
}

}  // namespace curio::session
