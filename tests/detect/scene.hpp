#pragma once
// An exact ray-cast scene of boxes, spheres and capsules (world z up, floor
// z = 0) for the detect tests: people built from capsules with a head, a neck
// and shoulders, furniture as boxes. Labels give ground-truth masks.
#include <Eigen/Geometry>
#include <hamon/core.hpp>
#include <vector>

namespace hamon::test {

/// The camera of the detection tests (Kinect QVGA).
inline const Intrinsics K = Intrinsics::kinect_qvga();

struct Prim {
  enum Kind { box, sphere, capsule } kind;
  Eigen::Vector3f a, b;  // box: min, max; sphere: centre; capsule: ends
  float r = 0;
  int label = 0;         // 0 = background, 1.. = person id, 100+ = furniture
};

struct Scene {
  std::vector<Prim> prims;
  bool floor = true;
  float wall_x = 6.0f;  // a wall facing the camera at world x = wall_x (0 = none)

  void add_box(Eigen::Vector3f lo, Eigen::Vector3f hi, int label = 100) { prims.push_back({Prim::box, lo, hi, 0, label}); }
  void add_capsule(Eigen::Vector3f a, Eigen::Vector3f b, float r, int label) {
    prims.push_back({Prim::capsule, a, b, r, label});
  }
  void add_sphere(Eigen::Vector3f c, float r, int label) { prims.push_back({Prim::sphere, c, c, r, label}); }

  // A standing adult of height ~1.75 m at (x, y) facing yaw; `scale` resizes.
  void add_standing(float x, float y, float yaw, int label, float scale = 1.0f, float arm_out = 0.0f) {
    const Eigen::Vector2f f(std::cos(yaw), std::sin(yaw)), s(-std::sin(yaw), std::cos(yaw));
    auto P = [&](float side, float fwd, float z) {
      const Eigen::Vector2f q = Eigen::Vector2f(x, y) + scale * (side * s + fwd * f);
      return Eigen::Vector3f(q.x(), q.y(), scale * z);
    };
    add_sphere(P(0, 0, 1.64f), 0.105f * scale, label);
    add_capsule(P(0, 0, 1.48f), P(0, 0, 1.55f), 0.055f * scale, label);          // neck
    add_capsule(P(-0.17f, 0, 1.42f), P(0.17f, 0, 1.42f), 0.06f * scale, label);  // shoulders
    add_capsule(P(-0.08f, 0, 1.05f), P(-0.08f, 0, 1.38f), 0.11f * scale, label); // torso
    add_capsule(P(0.08f, 0, 1.05f), P(0.08f, 0, 1.38f), 0.11f * scale, label);
    add_capsule(P(-0.22f, 0, 1.40f), P(-0.24f - arm_out, 0, 0.82f + arm_out * 0.5f), 0.045f * scale, label);  // arms
    add_capsule(P(0.22f, 0, 1.40f), P(0.24f + arm_out, 0, 0.82f + arm_out * 0.5f), 0.045f * scale, label);
    add_capsule(P(-0.09f, 0, 0.08f), P(-0.09f, 0, 1.0f), 0.07f * scale, label);   // legs
    add_capsule(P(0.09f, 0, 0.08f), P(0.09f, 0, 1.0f), 0.07f * scale, label);
  }
  // A person sitting on a seat of height 0.45 m.
  void add_sitting(float x, float y, float yaw, int label) {
    const Eigen::Vector2f f(std::cos(yaw), std::sin(yaw)), s(-std::sin(yaw), std::cos(yaw));
    auto P = [&](float side, float fwd, float z) {
      const Eigen::Vector2f q = Eigen::Vector2f(x, y) + side * s + fwd * f;
      return Eigen::Vector3f(q.x(), q.y(), z);
    };
    add_sphere(P(0, 0, 1.22f), 0.105f, label);
    add_capsule(P(0, 0, 1.06f), P(0, 0, 1.13f), 0.055f, label);
    add_capsule(P(-0.17f, 0, 1.0f), P(0.17f, 0, 1.0f), 0.06f, label);
    add_capsule(P(-0.08f, 0, 0.6f), P(-0.08f, 0, 0.96f), 0.11f, label);
    add_capsule(P(0.08f, 0, 0.6f), P(0.08f, 0, 0.96f), 0.11f, label);
    add_capsule(P(-0.22f, 0, 0.98f), P(-0.22f, 0.3f, 0.7f), 0.045f, label);
    add_capsule(P(0.22f, 0, 0.98f), P(0.22f, 0.3f, 0.7f), 0.045f, label);
    add_capsule(P(-0.09f, 0, 0.5f), P(-0.09f, 0.45f, 0.5f), 0.07f, label);  // thighs
    add_capsule(P(0.09f, 0, 0.5f), P(0.09f, 0.45f, 0.5f), 0.07f, label);
    add_capsule(P(-0.09f, 0.45f, 0.08f), P(-0.09f, 0.45f, 0.45f), 0.06f, label);  // shins
    add_capsule(P(0.09f, 0.45f, 0.08f), P(0.09f, 0.45f, 0.45f), 0.06f, label);
    add_box(P(-0.25f, -0.25f, 0.0f).cwiseMin(P(0.25f, 0.25f, 0.42f)), P(-0.25f, -0.25f, 0.0f).cwiseMax(P(0.25f, 0.25f, 0.42f)), 101);  // seat
  }
  // A person bent forward from the hips (picking something up) at (x, y),
  // facing yaw: legs upright, torso pitched `bend_rad` down from vertical.
  void add_bending(float x, float y, float yaw, int label, float bend_rad = 1.2f) {
    const Eigen::Vector2f f(std::cos(yaw), std::sin(yaw)), s(-std::sin(yaw), std::cos(yaw));
    auto P = [&](float side, float fwd, float z) {
      const Eigen::Vector2f q = Eigen::Vector2f(x, y) + side * s + fwd * f;
      return Eigen::Vector3f(q.x(), q.y(), z);
    };
    const float hip = 0.98f, c = std::cos(bend_rad), sn = std::sin(bend_rad);
    auto T = [&](float side, float along) { return P(side, -0.1f + along * sn, hip + along * c); };  // along the torso
    add_capsule(P(-0.09f, -0.1f, 0.08f), P(-0.09f, -0.1f, hip), 0.07f, label);  // legs
    add_capsule(P(0.09f, -0.1f, 0.08f), P(0.09f, -0.1f, hip), 0.07f, label);
    add_capsule(T(-0.08f, 0.05f), T(-0.08f, 0.38f), 0.11f, label);  // torso
    add_capsule(T(0.08f, 0.05f), T(0.08f, 0.38f), 0.11f, label);
    add_capsule(T(-0.17f, 0.44f), T(0.17f, 0.44f), 0.06f, label);   // shoulders
    add_sphere(T(0, 0.64f), 0.105f, label);                         // head
    const Eigen::Vector3f ls = T(-0.22f, 0.44f), rs = T(0.22f, 0.44f);
    add_capsule(ls, ls - Eigen::Vector3f(0, 0, 0.55f), 0.045f, label);  // arms hanging
    add_capsule(rs, rs - Eigen::Vector3f(0, 0, 0.55f), 0.045f, label);
  }
  // A person lying on the floor along yaw.
  void add_lying(float x, float y, float yaw, int label) {
    const Eigen::Vector2f f(std::cos(yaw), std::sin(yaw)), s(-std::sin(yaw), std::cos(yaw));
    auto P = [&](float along, float side, float z) {
      const Eigen::Vector2f q = Eigen::Vector2f(x, y) + along * f + side * s;
      return Eigen::Vector3f(q.x(), q.y(), z);
    };
    add_sphere(P(0.80f, 0, 0.11f), 0.105f, label);
    add_capsule(P(0.05f, -0.08f, 0.12f), P(0.55f, -0.08f, 0.12f), 0.11f, label);
    add_capsule(P(0.05f, 0.08f, 0.12f), P(0.55f, 0.08f, 0.12f), 0.11f, label);
    add_capsule(P(0.60f, -0.2f, 0.07f), P(0.1f, -0.3f, 0.05f), 0.045f, label);
    add_capsule(P(0.60f, 0.2f, 0.07f), P(0.1f, 0.3f, 0.05f), 0.045f, label);
    add_capsule(P(0.0f, -0.09f, 0.07f), P(-0.85f, -0.12f, 0.07f), 0.07f, label);
    add_capsule(P(0.0f, 0.09f, 0.07f), P(-0.85f, 0.12f, 0.07f), 0.07f, label);
  }

  struct Render {
    DepthImageMm depth;
    Image<std::int32_t> labels;
    Mask mask(int label) const {
      Mask m(labels.width(), labels.height(), 0);
      for (std::size_t i = 0; i < m.size(); ++i) m.pixels()[i] = labels.pixels()[i] == label ? 255 : 0;
      return m;
    }
  };

  // Renders depth (mm, noise-free or with Gaussian noise ~ z^2) and labels.
  Render render(const Intrinsics& K, const Transformf& world_T_camera, float noise_mm_at_1m = 0, std::uint64_t seed = 1) const {
    Render out{DepthImageMm(K.width, K.height, 0), Image<std::int32_t>(K.width, K.height, 0)};
    const Eigen::Matrix3f R = world_T_camera.rotation.toRotationMatrix();
    const Eigen::Vector3f o = world_T_camera.translation;
    Rng rng(seed);
    for (int v = 0; v < K.height; ++v)
      for (int u = 0; u < K.width; ++u) {
        const Eigen::Vector3f d = R * Eigen::Vector3f(float((u - K.cx) / K.fx), float((v - K.cy) / K.fy), 1.0f);
        float best = 1e9f;
        int lab = 0;
        auto take = [&](float t, int l) {
          if (t > 0.05f && t < best) {
            best = t;
            lab = l;
          }
        };
        if (floor && d.z() < -1e-6f) take(-o.z() / d.z(), 0);
        if (wall_x > 0 && d.x() > 1e-6f) take((wall_x - o.x()) / d.x(), 0);
        for (const auto& p : prims) {
          if (p.kind == Prim::box) take(ray_box(o, d, p.a, p.b), p.label);
          else if (p.kind == Prim::sphere) take(ray_sphere(o, d, p.a, p.r), p.label);
          else take(ray_capsule(o, d, p.a, p.b, p.r), p.label);
        }
        if (best < 8.0f) {
          const float noise = noise_mm_at_1m > 0 ? float(rng.normal()) * noise_mm_at_1m * best * best : 0.0f;
          out.depth(u, v) = std::uint16_t(std::clamp(best * 1000.0f + noise, 1.0f, 65535.0f));
          out.labels(u, v) = lab;
        }
      }
    return out;
  }

  static float ray_sphere(const Eigen::Vector3f& o, const Eigen::Vector3f& d, const Eigen::Vector3f& c, float r) {
    const Eigen::Vector3f oc = o - c;
    const float a = d.squaredNorm(), b = oc.dot(d), cc = oc.squaredNorm() - r * r;
    const float disc = b * b - a * cc;
    if (disc < 0) return -1;
    return (-b - std::sqrt(disc)) / a;
  }
  static float ray_capsule(const Eigen::Vector3f& o, const Eigen::Vector3f& d, const Eigen::Vector3f& pa,
                           const Eigen::Vector3f& pb, float r) {
    // Inigo Quilez's closed-form capsule intersection.
    const Eigen::Vector3f ba = pb - pa, oa = o - pa;
    const float baba = ba.dot(ba), bard = ba.dot(d), baoa = ba.dot(oa), rdoa = d.dot(oa), oaoa = oa.dot(oa);
    const float dd = d.dot(d);
    const float a = baba * dd - bard * bard, b = baba * rdoa - baoa * bard, c = baba * oaoa - baoa * baoa - r * r * baba;
    float h = b * b - a * c;
    if (h >= 0 && a > 1e-12f) {
      const float t = (-b - std::sqrt(h)) / a;
      const float y = baoa + t * bard;
      if (y > 0 && y < baba) return t;
      const Eigen::Vector3f oc = (y <= 0) ? oa : Eigen::Vector3f(o - pb);
      const float b2 = d.dot(oc), c2 = oc.dot(oc) - r * r;
      h = b2 * b2 - dd * c2;
      if (h > 0) return (-b2 - std::sqrt(h)) / dd;
    }
    return std::min(ray_sphere(o, d, pa, r) < 0 ? 1e9f : ray_sphere(o, d, pa, r),
                    ray_sphere(o, d, pb, r) < 0 ? 1e9f : ray_sphere(o, d, pb, r));
  }
  static float ray_box(const Eigen::Vector3f& o, const Eigen::Vector3f& d, const Eigen::Vector3f& lo,
                       const Eigen::Vector3f& hi) {
    float t0 = -1e9f, t1 = 1e9f;
    for (int i = 0; i < 3; ++i) {
      if (std::abs(d[i]) < 1e-9f) {
        if (o[i] < lo[i] || o[i] > hi[i]) return -1;
        continue;
      }
      float a = (lo[i] - o[i]) / d[i], b = (hi[i] - o[i]) / d[i];
      if (a > b) std::swap(a, b);
      t0 = std::max(t0, a);
      t1 = std::min(t1, b);
    }
    return (t0 <= t1 && t0 > 0) ? t0 : -1;
  }
};

// A robot camera at (0, 0, height) looking along world +x, pitched down by tilt.
inline Transformf robot_camera(float height = 1.3f, float tilt_rad = 0.15f, float yaw = 0.0f) {
  // camera axes in the world: z forward, x right, y down
  const Eigen::Vector3f fwd(std::cos(tilt_rad) * std::cos(yaw), std::cos(tilt_rad) * std::sin(yaw), -std::sin(tilt_rad));
  const Eigen::Vector3f right(std::sin(yaw), -std::cos(yaw), 0.0f);
  const Eigen::Vector3f down = fwd.cross(right);
  Eigen::Matrix3f R;
  R << right, down, fwd;
  return {Eigen::Quaternionf(R), Eigen::Vector3f(0, 0, height)};
}

// Mask accuracy of the seed (8.3): |overlap| / max(|gt|, |rec|).
inline double mask_accuracy(const Mask& gt, const Mask& rec) {
  std::size_t o = 0, g = 0, r = 0;
  for (std::size_t i = 0; i < gt.size(); ++i) {
    o += gt.pixels()[i] && rec.pixels()[i];
    g += gt.pixels()[i] != 0;
    r += rec.pixels()[i] != 0;
  }
  return std::max(g, r) ? double(o) / double(std::max(g, r)) : 0.0;
}

}  // namespace hamon::test
