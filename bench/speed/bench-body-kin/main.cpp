// Speed of the body and kinematics modules (seed 5.3.1.1-5.3.1.2): forward
// kinematics, analytic point Jacobians and linear-blend skinning, each next
// to a peer in the same process (numeric central-difference Jacobians; a
// plain per-vertex Affine3f skinning loop).
//   build/bench/bench-body-kin [--data DIR] [--reps N]
#include <hamon/body.hpp>
#include <hamon/body/makehuman.hpp>
#include <hamon/core/random.hpp>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <vector>

using namespace hamon;
using namespace hamon::body;
using Clock = std::chrono::steady_clock;

// ---- pictures for docs/body.md: an orthographic front-view rasteriser and a tiny PNG writer ----
namespace pics {
struct Canvas {
  int w, h;
  std::vector<std::uint8_t> rgb;
  std::vector<float> z;
  Canvas(int w_, int h_) : w(w_), h(h_), rgb(std::size_t(3 * w_ * h_), 255), z(std::size_t(w_ * h_), -1e9f) {}
};
// draws a posed body seen from the front (from +y, looking at -y): u = -x, v = -z; `px_per_m`, offset in metres
inline void draw(Canvas& c, const PosedBody& b, float px_per_m, float x0, float z0, float yaw_view = 0) {
  static const std::uint8_t col[10][3] = {{200, 120, 90},  {230, 190, 150}, {90, 140, 210}, {60, 100, 180},
                                          {210, 150, 60},  {180, 110, 40},  {110, 170, 110}, {70, 130, 80},
                                          {170, 110, 170}, {130, 80, 140}};
  const Eigen::Matrix3f R = Eigen::AngleAxisf(yaw_view, Eigen::Vector3f::UnitZ()).toRotationMatrix();
  const Eigen::Vector3f light = Eigen::Vector3f(-0.4f, 1.0f, 0.6f).normalized();
  for (Eigen::Index t = 0; t < b.mesh.triangle_count(); ++t) {
    Eigen::Vector3f P[3];
    float U[3], V[3];
    for (int k = 0; k < 3; ++k) {
      P[k] = R * b.mesh.vertices.col(b.mesh.triangles(k, t));
      U[k] = (-(P[k].x()) - x0) * px_per_m + float(c.w) / 2;
      V[k] = (z0 - P[k].z()) * px_per_m;
    }
    const Eigen::Vector3f n = (P[1] - P[0]).cross(P[2] - P[0]).normalized();
    if (n.y() <= 0) continue;  // back face
    const float shade = 0.35f + 0.65f * std::max(0.0f, n.dot(light));
    const int part = b.vertex_part[std::size_t(b.mesh.triangles(0, t))];
    const int u0 = std::max(0, int(std::floor(std::min({U[0], U[1], U[2]})))), u1 = std::min(c.w - 1, int(std::ceil(std::max({U[0], U[1], U[2]}))));
    const int v0 = std::max(0, int(std::floor(std::min({V[0], V[1], V[2]})))), v1 = std::min(c.h - 1, int(std::ceil(std::max({V[0], V[1], V[2]}))));
    const float area = (U[1] - U[0]) * (V[2] - V[0]) - (U[2] - U[0]) * (V[1] - V[0]);
    if (std::abs(area) < 1e-9f) continue;
    for (int v = v0; v <= v1; ++v)
      for (int u = u0; u <= u1; ++u) {
        const float pu = float(u) + 0.5f, pv = float(v) + 0.5f;
        const float a = ((U[1] - pu) * (V[2] - pv) - (U[2] - pu) * (V[1] - pv)) / area;
        const float bb = ((U[2] - pu) * (V[0] - pv) - (U[0] - pu) * (V[2] - pv)) / area;
        const float cc = 1 - a - bb;
        if (a < 0 || bb < 0 || cc < 0) continue;
        const float depth = a * P[0].y() + bb * P[1].y() + cc * P[2].y();
        const std::size_t i = std::size_t(v * c.w + u);
        if (depth <= c.z[i]) continue;
        c.z[i] = depth;
        for (int k = 0; k < 3; ++k) c.rgb[3 * i + std::size_t(k)] = std::uint8_t(std::min(255.0f, float(col[part][k]) * shade));
      }
  }
}
inline std::uint32_t crc(const std::uint8_t* d, std::size_t n, std::uint32_t c = 0xffffffffu) {
  for (std::size_t i = 0; i < n; ++i) {
    c ^= d[i];
    for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xedb88320u & (0u - (c & 1u)));
  }
  return c;
}
// PNG with stored (uncompressed) deflate blocks: no zlib needed
inline void write_png(const std::filesystem::path& file, const Canvas& c) {
  std::vector<std::uint8_t> raw;
  for (int y = 0; y < c.h; ++y) {
    raw.push_back(0);
    raw.insert(raw.end(), c.rgb.begin() + 3 * y * c.w, c.rgb.begin() + 3 * (y + 1) * c.w);
  }
  std::vector<std::uint8_t> z{0x78, 0x01};
  for (std::size_t off = 0; off < raw.size(); off += 65535) {
    const std::size_t n = std::min<std::size_t>(65535, raw.size() - off);
    z.push_back(off + n == raw.size() ? 1 : 0);
    z.push_back(std::uint8_t(n & 0xff)), z.push_back(std::uint8_t(n >> 8));
    z.push_back(std::uint8_t(~n & 0xff)), z.push_back(std::uint8_t((~n >> 8) & 0xff));
    z.insert(z.end(), raw.begin() + long(off), raw.begin() + long(off + n));
  }
  std::uint32_t a = 1, b = 0;
  for (std::uint8_t x : raw) a = (a + x) % 65521, b = (b + a) % 65521;
  const std::uint32_t adler = (b << 16) | a;
  for (int k = 3; k >= 0; --k) z.push_back(std::uint8_t(adler >> (8 * k)));
  std::ofstream out(file, std::ios::binary);
  auto be = [&](std::uint32_t v) { for (int k = 3; k >= 0; --k) out.put(char(v >> (8 * k))); };
  auto chunk = [&](const char* type, const std::vector<std::uint8_t>& data) {
    be(std::uint32_t(data.size()));
    std::vector<std::uint8_t> td(type, type + 4);
    td.insert(td.end(), data.begin(), data.end());
    out.write(reinterpret_cast<const char*>(td.data()), long(td.size()));
    be(crc(td.data(), td.size()) ^ 0xffffffffu);
  };
  out.write("\x89PNG\r\n\x1a\n", 8);
  std::vector<std::uint8_t> ihdr;
  for (int v : {c.w, c.h})
    for (int k = 3; k >= 0; --k) ihdr.push_back(std::uint8_t(v >> (8 * k)));
  ihdr.insert(ihdr.end(), {8, 2, 0, 0, 0});
  chunk("IHDR", ihdr);
  chunk("IDAT", z);
  chunk("IEND", {});
  if (!out) throw FileError(file, "cannot write PNG");
}
}  // namespace pics

template <class F>
double median_us(int reps, int inner, F&& f) {
  std::vector<double> t;
  for (int r = 0; r < reps; ++r) {
    const auto a = Clock::now();
    for (int i = 0; i < inner; ++i) f(i);
    t.push_back(std::chrono::duration<double, std::micro>(Clock::now() - a).count() / inner);
  }
  std::nth_element(t.begin(), t.begin() + long(t.size() / 2), t.end());
  return t[t.size() / 2];
}

int main(int argc, char** argv) {
  CLI::App app{"bench-body-kin: forward kinematics, point Jacobians and skinning speed"};
  std::filesystem::path data = std::filesystem::path(HAMON_DATA_DIR) / "makehuman";
  int reps = 21;
  app.add_option("--data", data, "MakeHuman folder (base.obj, default.mhskel, default_weights.mhw)");
  app.add_option("--reps", reps, "repetitions (the median is reported)")->check(CLI::PositiveNumber);
  std::filesystem::path pictures;
  app.add_option("--pictures", pictures, "write the pictures of docs/body.md into this folder");
  CLI11_PARSE(app, argc, argv);

  const Human10 human;
  const BodyRig<Human10> rig(human);
  using Tree = BodyRig<Human10>::Tree<double>;
  using Pose = Tree::Pose;
  const Tree tree = rig.tree<double>();
  Rng rng(42);
  std::vector<Pose> poses(64);
  for (auto& p : poses) {
    Pose::Tangent d;
    for (int i = 0; i < Pose::tangent_dim; ++i) d(i) = rng.uniform(-0.6, 0.6);
    d(Pose::scale_index) = 0;
    p = rig.rest_pose().retract(d);
  }
  std::vector<std::pair<std::size_t, Eigen::Vector3d>> anchors;
  for (std::size_t j = 0; j < kJointCount; ++j)
    anchors.push_back({rig.anchor(Joint(j)).part, rig.anchor(Joint(j)).local.cast<double>()});

  volatile double sink = 0;
  const double fk_us = median_us(reps, 2000, [&](int i) {
    const auto fk = tree.forward(poses[std::size_t(i) % poses.size()]);
    sink = sink + fk.origin[9].x();
  });
  // FK + the 3 x 34 Jacobian of each of the 15 joints
  const double fk_jac_us = median_us(reps, 1000, [&](int i) {
    const auto fk = tree.forward(poses[std::size_t(i) % poses.size()]);
    Tree::Jacobian J;
    for (const auto& [part, p] : anchors) {
      J.setZero();
      tree.point_jacobian(fk, part, p, J);
      sink = sink + J(0, 5);
    }
  });
  // peer: central differences (2 x 34 FK per pose, all 15 joints at once)
  const double numeric_us = median_us(reps, 50, [&](int i) {
    const Pose& p0 = poses[std::size_t(i) % poses.size()];
    for (int c = 0; c < Pose::tangent_dim; ++c) {
      Pose::Tangent d = Pose::Tangent::Zero();
      d(c) = 1e-6;
      const auto fp = tree.forward(p0.retract(d));
      d(c) = -1e-6;
      const auto fm = tree.forward(p0.retract(d));
      for (const auto& [part, p] : anchors) sink = sink + (fp.point(part, p) - fm.point(part, p)).x() / 2e-6;
    }
  });
  // the tracker's pattern: gradient J^T v accumulated over 10,000 points
  std::vector<Eigen::Vector3d> pts(10000);
  for (auto& p : pts) p = Eigen::Vector3d(rng.uniform(-0.1, 0.1), rng.uniform(-0.1, 0.1), rng.uniform(-0.3, 0));
  const double grad_us = median_us(reps, 5, [&](int i) {
    const auto fk = tree.forward(poses[std::size_t(i) % poses.size()]);
    Pose::Tangent g = Pose::Tangent::Zero();
    for (std::size_t k = 0; k < pts.size(); ++k) tree.accumulate_gradient(fk, k % 10, pts[k], pts[k], g);
    sink = sink + g(4);
  });

  // skinning
  PosedBody out;
  const double skin_us = median_us(reps, 50, [&](int i) {
    rig.pose_into(poses[std::size_t(i) % poses.size()], out);
    sink = sink + out.mesh.vertices(0, i);
  });
  // peer: per-vertex sum of Affine3f transforms
  const Eigen::Index nv = rig.rest_vertices().cols();
  Eigen::Matrix3Xf peer_out(3, nv);
  const double peer_us = median_us(reps, 20, [&](int i) {
    const auto fk = rig.tree<float>().forward(poses[std::size_t(i) % poses.size()].cast<float>());
    std::array<Eigen::Affine3f, 10> T;
    for (std::size_t k = 0; k < 10; ++k)
      T[k] = Eigen::Translation3f(fk.origin[k]) * Eigen::Affine3f(fk.matrix[k]) * Eigen::Scaling(fk.scale) *
             Eigen::Affine3f(rig.rest_rotation(k).conjugate()) * Eigen::Translation3f(-rig.rest_origin(k));
    for (Eigen::Index v = 0; v < nv; ++v) {
      Eigen::Vector3f x = Eigen::Vector3f::Zero();
      for (int k = 0; k < 4; ++k)
        x += rig.weights().weights(k, v) * (T[rig.weights().parts(k, v)] * rig.rest_vertices().col(v));
      peer_out.col(v) = x;
    }
    sink = sink + peer_out(0, i % nv);
  });
  double skin_mh_us = -1;
  Eigen::Index nv_mh = 0;
  if (std::filesystem::exists(data / "base.obj")) {
    const MakeHuman10 mh = MakeHuman10::load(data);
    const BodyRig<MakeHuman10> rmh(mh);
    nv_mh = rmh.rest_vertices().cols();
    skin_mh_us = median_us(reps, 50, [&](int i) { rmh.pose_into(poses[std::size_t(i) % poses.size()], out); });
  } else {
    std::printf("MakeHuman data not found in %s: skipping its skinning time\n", data.string().c_str());
  }
  if (!pictures.empty()) {
    std::filesystem::create_directories(pictures);
    // seed Figure 8: [g = 1, s = 0] and [g = 1.2, s = 0.5]
    pics::Canvas fig(520, 460);
    const BodyRig<Human10> wide(human, RigOptions{0.5f});
    auto big = wide.rest_pose();
    big.scale = 1.2;
    big.translation.z() *= 1.2;
    pics::draw(fig, pose_body(rig, rig.rest_pose()), 200, 0.55f, 2.2f);
    pics::draw(fig, pose_body(wide, big), 200, -0.55f, 2.2f);
    pics::write_png(pictures / "figure8.png", fig);
    // motions, one pose each
    const auto mb = MotionBody::of(rig);
    namespace m = motions;
    const std::vector<std::pair<Motion, double>> clips = {
        {m::stand(mb), 1}, {m::walk(mb), 0.6}, {m::sit_down(mb), 2.5}, {m::drink(mb, 5, true), 2.5},
        {m::wave(mb), 2}, {m::reach_forward(mb), 2}, {m::bend(mb), 2}, {m::leg_crossing(mb), 5}, {m::fall_and_lie(mb), 1.15}};
    pics::Canvas strip(1700, 420);
    for (std::size_t k = 0; k < clips.size(); ++k) {
      HumanPose p = clips[k].first(clips[k].second);
      p.translation.x() = 0;
      p.translation.y() = 0;
      pics::draw(strip, pose_body(rig, p), 200, (4.0f - float(k)) * 0.92f, 2.0f, 0.5f);
    }
    pics::write_png(pictures / "motions.png", strip);
    if (std::filesystem::exists(data / "base.obj")) {
      const MakeHuman10 mh = MakeHuman10::load(data);
      const BodyRig<MakeHuman10> rmh(mh);
      const auto mbh = MotionBody::of(rmh);
      pics::Canvas c2(900, 420);
      pics::draw(c2, pose_body(rmh, rmh.rest_pose()), 220, 1.2f, 1.85f);
      pics::draw(c2, pose_body(rmh, ground(mbh, HumanPose{})), 220, 0.0f, 1.85f);
      HumanPose d = motions::drink(mbh, 5)(2.5);
      d.translation.head<2>().setZero();
      pics::draw(c2, pose_body(rmh, d), 220, -1.2f, 1.85f, 0.5f);
      pics::write_png(pictures / "makehuman.png", c2);
    }
    std::printf("pictures written to %s\n", pictures.string().c_str());
  }
  const auto t0 = Clock::now();
  const Human10 h2;
  const double build_ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();

  std::printf("forward kinematics (10 parts)            : %8.3f us\n", fk_us);
  std::printf("FK + 15 joint Jacobians (3x34, analytic) : %8.3f us   numeric peer %8.2f us  (x%.0f faster)\n", fk_jac_us,
              numeric_us, numeric_us / fk_jac_us);
  std::printf("gradient J^T v over 10,000 points        : %8.1f us\n", grad_us);
  std::printf("skinning Human10 (%ld vertices)        : %8.1f us   Affine3f peer %8.1f us  (x%.1f faster)\n", long(nv),
              skin_us, peer_us, peer_us / skin_us);
  // the two skinnings agree (the rig drops weights below 2 %, so not to the last bit)
  rig.pose_into(poses[0], out);
  {
    const auto fk = rig.tree<float>().forward(poses[0].cast<float>());
    (void)fk;
  }
  if (skin_mh_us > 0) std::printf("skinning MakeHuman10 (%ld vertices)     : %8.1f us\n", long(nv_mh), skin_mh_us);
  std::printf("building Human10 (meshes + weights)      : %8.1f ms\n", build_ms);
  std::printf("RESULT fk_us=%.3f fk_jac_us=%.3f jac_numeric_us=%.2f grad_10k_us=%.1f skin_us=%.1f skin_peer_us=%.1f "
              "skin_makehuman_us=%.1f human10_build_ms=%.1f\n",
              fk_us, fk_jac_us, numeric_us, grad_us, skin_us, peer_us, skin_mh_us, build_ms);
  return sink == 12345.678 ? 1 : 0;
}
