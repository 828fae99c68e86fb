// bench-body: speed of the body models of issue 3 (seed 5.3.1.1-5.3.1.2), all
// on the procedural body::Human10 in one program:
//   * forward kinematics + analytic Jacobians of the 15 joint points per pose
//     (median over random poses), next to central differences (peer);
//     J^T v over 10,000 points; linear-blend skinning next to a plain
//     per-vertex Affine3f loop (peer), and MakeHuman10's skinning;
//   * the SDF grids of the 10 parts (sdf::mesh_to_sdf of rig.part_mesh(i),
//     5 mm voxels, 10 cm padding): build time, value+gradient lookups/s at
//     random points in and around the parts;
//   * render time per QVGA frame of a walking Human10 in the living room
//     (render::Renderer), the Kinect sensor model, a whole SyntheticSequence
//     frame, and the capsule StickFigure of earlier measurements for reference.
// Times are thread CPU times (the machine is shared: other processes' time
// slices are not counted), medians.
//   build/bench/bench-body [--data DIR] [--poses N] [--lookups N] [--frames N] [--pictures DIR]
// Ends with: RESULT fk_jac_us=... sdf_mlookups_per_s=... render_ms=... sdf_build_s=...
#include <hamon/body.hpp>
#include <hamon/body/makehuman.hpp>
#include <hamon/core/random.hpp>
#include <hamon/render.hpp>
#include <hamon/sdf.hpp>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <thread>
#include <vector>

using namespace hamon;
using namespace hamon::body;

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

namespace {

// Thread CPU time in microseconds.
double cpu_us() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return double(ts.tv_sec) * 1e6 + double(ts.tv_nsec) * 1e-3;
}

// The CPU's name, for the report (Linux; "unknown CPU" elsewhere).
std::string cpu_model() {
  std::ifstream in("/proc/cpuinfo");
  for (std::string line; std::getline(in, line);)
    if (line.rfind("model name", 0) == 0 && line.find(':') != std::string::npos) return line.substr(line.find(':') + 2);
  return "unknown CPU";
}

double median(std::vector<double> v) {
  if (v.empty()) return -1;
  std::nth_element(v.begin(), v.begin() + long(v.size() / 2), v.end());
  return v[v.size() / 2];
}

// Median over `reps` runs of the mean time of f(i), i = 0..inner-1, microseconds.
template <class F>
double median_us(int reps, int inner, F&& f) {
  std::vector<double> t;
  for (int r = 0; r < reps; ++r) {
    const double a = cpu_us();
    for (int i = 0; i < inner; ++i) f(i);
    t.push_back((cpu_us() - a) / inner);
  }
  return median(t);
}

// Render time of `frames` frames of `motion`, median ms; posing is not part of rendering.
double bench_render(const render::Motion& motion, const std::vector<render::ClothingRole>& roles, int frames,
                    const render::Renderer& r, const Transformd& world_T_camera, long& pixels_out) {
  render::RenderScene scene;
  scene.scene = render::make_living_room();
  scene.persons.push_back({motion(0), render::PartPalette::from_outfit(roles, render::Outfit{})});
  render::RenderResult out;
  std::vector<double> t;
  long pixels = 0;
  for (int i = 0; i < frames + 5; ++i) {
    scene.persons[0].body = motion(i / 30.0);
    const double t0 = cpu_us();
    r.render(scene, world_T_camera, out);
    if (i >= 5) t.push_back((cpu_us() - t0) * 1e-3);  // the first frames allocate
    pixels += std::count(out.mask.pixels().begin(), out.mask.pixels().end(), std::uint8_t(255));
  }
  pixels_out = pixels / (frames + 5);
  return median(t);
}

// Back and forth across the room in front of the camera: walk 3 s, turn, walk 3 s, turn.
Motion across_the_room(const MotionBody& mb) {
  namespace m = motions;
  MotionSequence seq;
  seq.then(m::walk(mb, 3, 0.9)).then(m::turn_around(mb)).then(m::walk(mb, 3, 0.9)).then(m::turn_around(mb));
  Motion out{seq.duration(), [seq](double t) { return seq(t); }};
  return placed(out, 2.6, -1.3, 0.0);
}

template <class B>
render::Motion as_render(std::shared_ptr<const BodyRig<B>> rig, Motion m) {
  return [rig, m](double t) { return pose_body(*rig, m(std::fmod(t, m.duration))); };
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"bench-body: Human10 kinematics + Jacobians, skinning, part SDFs and QVGA rendering speed (one core)"};
  std::filesystem::path data = std::filesystem::path(HAMON_DATA_DIR) / "makehuman";
  std::filesystem::path pictures;
  int reps = 21, poses_n = 2000, lookups = 2'000'000, frames = 300, sdf_reps = 3;
  std::uint64_t seed = 42;
  app.add_option("--data", data, "MakeHuman folder (base.obj, default.mhskel, default_weights.mhw); skipped when absent");
  app.add_option("--reps", reps, "repetitions of the loop timings (the median is reported)")->check(CLI::PositiveNumber);
  app.add_option("--poses", poses_n, "random poses for FK + Jacobians (median over poses)")->check(CLI::PositiveNumber);
  app.add_option("--lookups", lookups, "SDF lookups per run (points in and around the 10 parts)")->check(CLI::PositiveNumber);
  app.add_option("--sdf-reps", sdf_reps, "builds of the 10 part SDFs (median)")->check(CLI::PositiveNumber);
  app.add_option("--frames", frames, "frames to time per render measurement")->check(CLI::PositiveNumber);
  app.add_option("--seed", seed, "seed of the random poses, points and sensor noise");
  app.add_option("--pictures", pictures, "write the pictures of docs/body.md into this folder");
  CLI11_PARSE(app, argc, argv);

  try {
  Rng rng(seed);
  volatile double sink = 0;

  // ---------------- body: building the template ----------------
  const double t_h0 = cpu_us();
  const Human10 human;
  const double build_ms = (cpu_us() - t_h0) * 1e-3;
  const auto rig = std::make_shared<const BodyRig<Human10>>(human);
  using Tree = BodyRig<Human10>::Tree<double>;
  using Pose = Tree::Pose;
  const Tree tree = rig->tree<double>();

  // ---------------- kinematics ----------------
  std::vector<Pose> poses(static_cast<std::size_t>(poses_n));
  for (auto& p : poses) {
    Pose::Tangent d;
    for (int i = 0; i < Pose::tangent_dim; ++i) d(i) = rng.uniform(-0.6, 0.6);
    d(Pose::scale_index) = rng.uniform(-0.1, 0.1);
    p = rig->rest_pose().retract(d);
  }
  std::vector<std::pair<std::size_t, Eigen::Vector3d>> anchors;
  for (std::size_t j = 0; j < kJointCount; ++j)
    anchors.push_back({rig->anchor(Joint(j)).part, rig->anchor(Joint(j)).local.cast<double>()});

  // Per pose: the mean of `inner` calls (one call is below a microsecond); median over poses.
  auto per_pose_median = [&](std::size_t n, int inner, auto&& f) {
    std::vector<double> t;
    for (std::size_t k = 0; k < n; ++k) {
      const double a = cpu_us();
      for (int i = 0; i < inner; ++i) f(poses[k]);
      t.push_back((cpu_us() - a) / inner);
    }
    return median(t);
  };
  const double fk_us = per_pose_median(poses.size(), 100, [&](const Pose& p) {
    const auto fk = tree.forward(p);
    sink = sink + fk.origin[9].x();
  });
  // FK + the 3 x 34 Jacobian of each of the 15 joints
  const double fk_jac_us = per_pose_median(poses.size(), 50, [&](const Pose& p) {
    const auto fk = tree.forward(p);
    Tree::Jacobian J;
    for (const auto& [part, x] : anchors) {
      J.setZero();
      tree.point_jacobian(fk, part, x, J);
      sink = sink + J(0, 5);
    }
  });
  // peer: central differences (2 x 34 FK per pose, all 15 joints at once)
  const double numeric_us = per_pose_median(std::min<std::size_t>(poses.size(), 200), 5, [&](const Pose& p0) {
    for (int c = 0; c < Pose::tangent_dim; ++c) {
      Pose::Tangent d = Pose::Tangent::Zero();
      d(c) = 1e-6;
      const auto fp = tree.forward(p0.retract(d));
      d(c) = -1e-6;
      const auto fm = tree.forward(p0.retract(d));
      for (const auto& [part, x] : anchors) sink = sink + (fp.point(part, x) - fm.point(part, x)).x() / 2e-6;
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

  // ---------------- skinning ----------------
  PosedBody out;
  const double skin_us = median_us(reps, 50, [&](int i) {
    rig->pose_into(poses[std::size_t(i) % poses.size()], out);
    sink = sink + out.mesh.vertices(0, i);
  });
  // peer: per-vertex sum of Affine3f transforms
  const Eigen::Index nv = rig->rest_vertices().cols();
  Eigen::Matrix3Xf peer_out(3, nv);
  const auto tree_f = rig->tree<float>();
  auto peer_skin = [&](const Pose& pose) {
    const auto fk = tree_f.forward(pose.cast<float>());
    std::array<Eigen::Affine3f, 10> T;
    for (std::size_t k = 0; k < 10; ++k)
      T[k] = Eigen::Translation3f(fk.origin[k]) * Eigen::Affine3f(fk.matrix[k]) * Eigen::Scaling(fk.scale) *
             Eigen::Affine3f(rig->rest_rotation(k).conjugate()) * Eigen::Translation3f(-rig->rest_origin(k));
    for (Eigen::Index v = 0; v < nv; ++v) {
      Eigen::Vector3f x = Eigen::Vector3f::Zero();
      for (int k = 0; k < 4; ++k)
        x += rig->weights().weights(k, v) * (T[rig->weights().parts(k, v)] * rig->rest_vertices().col(v));
      peer_out.col(v) = x;
    }
  };
  const double peer_us = median_us(reps, 20, [&](int i) {
    peer_skin(poses[std::size_t(i) % poses.size()]);
    sink = sink + peer_out(0, i % nv);
  });
  // the two agree up to the weights under 2 % that the rig drops
  peer_skin(poses[0]);
  rig->pose_into(poses[0], out);
  const double skin_vs_peer_mm = 1e3 * double((out.mesh.vertices - peer_out).colwise().norm().maxCoeff());

  std::shared_ptr<const BodyRig<MakeHuman10>> rmh;
  std::unique_ptr<MakeHuman10> mh;
  double skin_mh_us = -1;
  if (std::filesystem::exists(data / "base.obj")) {
    mh = std::make_unique<MakeHuman10>(MakeHuman10::load(data));
    rmh = std::make_shared<const BodyRig<MakeHuman10>>(*mh);
    skin_mh_us = median_us(reps, 50, [&](int i) { rmh->pose_into(poses[std::size_t(i) % poses.size()], out); });
  } else {
    std::printf("MakeHuman data not found in %s: skipping its skinning and render times\n", data.string().c_str());
  }

  std::printf("machine: %s, %u hardware threads; one thread, thread CPU time, medians\n\n", cpu_model().c_str(),
              std::thread::hardware_concurrency());
  std::printf("kinematics (Human10, 10 parts, 34 tangent coordinates; median over %d random poses):\n", poses_n);
  std::printf("  forward kinematics                       : %8.3f us\n", fk_us);
  std::printf("  FK + 15 joint Jacobians (3x34, analytic) : %8.3f us   central-difference peer %8.2f us (x%.0f faster)\n",
              fk_jac_us, numeric_us, numeric_us / fk_jac_us);
  std::printf("  gradient J^T v over 10,000 points        : %8.1f us\n", grad_us);
  std::printf("skinning (median of %d):\n", reps);
  std::printf("  Human10 (%ld vertices)                 : %8.1f us   Affine3f peer %8.1f us (x%.1f faster, agree to %.1f mm)\n",
              long(nv), skin_us, peer_us, peer_us / skin_us, skin_vs_peer_mm);
  if (rmh)
    std::printf("  MakeHuman10 (%ld vertices)             : %8.1f us\n", long(rmh->rest_vertices().cols()), skin_mh_us);
  std::printf("  building Human10 (meshes + weights)      : %8.1f ms\n\n", build_ms);
  std::fflush(stdout);

  // ---------------- SDFs of the 10 parts ----------------
  const sdf::MeshSdfOptions sdf_opt;  // 5 mm voxels, 10 cm padding
  std::vector<sdf::SdfGridf> grids;
  std::vector<double> tb;
  for (int r = 0; r < sdf_reps; ++r) {
    grids.clear();
    const double t0 = cpu_us();
    for (std::size_t i = 0; i < 10; ++i) grids.push_back(sdf::mesh_to_sdf<float>(rig->part_mesh(i), sdf_opt));
    tb.push_back((cpu_us() - t0) * 1e-6);
  }
  const double sdf_build_s = median(tb);
  long tris = 0, voxels = 0;
  for (std::size_t i = 0; i < 10; ++i) {
    tris += long(rig->part_mesh(i).triangle_count());
    voxels += long(grids[i].values().size());
  }
  // Points in and around each part: uniform in the part mesh's bounding box
  // grown by 5 cm, in the part frame; one part per point, chosen at random,
  // weighted by the box volume.
  std::vector<Eigen::Vector3f> lo(10), hi(10);
  std::vector<double> cum;
  double vol = 0;
  for (std::size_t i = 0; i < 10; ++i) {
    lo[i] = rig->part_mesh(i).vertices.rowwise().minCoeff().array() - 0.05f;
    hi[i] = rig->part_mesh(i).vertices.rowwise().maxCoeff().array() + 0.05f;
    cum.push_back(vol += double((hi[i] - lo[i]).prod()));
  }
  std::vector<std::uint8_t> part_of(static_cast<std::size_t>(lookups));
  Eigen::Matrix3Xf q(3, lookups);
  for (int k = 0; k < lookups; ++k) {
    const auto i = std::size_t(std::lower_bound(cum.begin(), cum.end(), rng.uniform(0, vol)) - cum.begin());
    part_of[std::size_t(k)] = std::uint8_t(std::min<std::size_t>(i, 9));
    for (int c = 0; c < 3; ++c) q(c, k) = float(rng.uniform(lo[i](c), hi[i](c)));
  }
  // Grouped by part (the tracker transforms a point batch into one part's frame
  // at a time), random order within a part.
  std::vector<int> order(static_cast<std::size_t>(lookups));
  for (int k = 0; k < lookups; ++k) order[std::size_t(k)] = k;
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return part_of[std::size_t(a)] < part_of[std::size_t(b)]; });
  Eigen::Matrix3Xf qg(3, lookups);
  std::vector<std::uint8_t> pg(static_cast<std::size_t>(lookups));
  for (int k = 0; k < lookups; ++k) qg.col(k) = q.col(order[std::size_t(k)]), pg[std::size_t(k)] = part_of[std::size_t(order[std::size_t(k)])];
  long inside = 0;
  const int lookup_reps = std::max(3, reps / 3);
  const double t_grouped = median_us(lookup_reps, 1, [&](int) {
    float acc = 0;
    Eigen::Vector3f g;
    long in = 0;
    for (int k = 0; k < lookups; ++k) {
      const float v = grids[pg[std::size_t(k)]].value_and_gradient(qg.col(k), g);
      acc += v + g.x();
      in += v < 0;
    }
    inside = in;
    sink = sink + acc;
  });
  const double t_mixed = median_us(lookup_reps, 1, [&](int) {
    float acc = 0;
    Eigen::Vector3f g;
    for (int k = 0; k < lookups; ++k) {
      acc += grids[part_of[std::size_t(k)]].value_and_gradient(q.col(k), g);
      acc += g.x();
    }
    sink = sink + acc;
  });
  // every point into all 10 grids (the tracker's closest-part search)
  const int n10 = std::max(1, lookups / 10);
  const double t_all10 = median_us(lookup_reps, 1, [&](int) {
    float acc = 0;
    Eigen::Vector3f g;
    for (int k = 0; k < n10; ++k)
      for (const auto& s : grids) {
        acc += s.value_and_gradient(q.col(k), g);
        acc += g.y();
      }
    sink = sink + acc;
  });
  const double mlps = double(lookups) / t_grouped;  // per microsecond = millions per second
  std::printf("SDFs of the 10 Human10 parts (rig.part_mesh, 5 mm voxels, 10 cm padding):\n");
  std::printf("  build, all 10 parts                      : %8.3f s  (%ld triangles, %ld voxels, %.0f MB; median of %d)\n",
              sdf_build_s, tris, voxels, double(voxels) * 4e-6, sdf_reps);
  std::printf("  value+gradient, grouped by part          : %8.1f M/s (%.1f ns each; %.0f %% of the points inside)\n", mlps,
              t_grouped * 1e3 / lookups, 100.0 * double(inside) / lookups);
  std::printf("  value+gradient, random part per point    : %8.1f M/s\n", double(lookups) / t_mixed);
  std::printf("  value+gradient, each point in all 10     : %8.1f M/s\n\n", double(n10) * 10 / t_all10);
  std::fflush(stdout);

  // ---------------- rendering ----------------
  render::CameraPlacement cam;
  cam.height_m = 1.3;
  cam.tilt_rad = 0.26;
  const Transformd T = cam.world_T_camera();
  const render::Renderer renderer;  // Kinect QVGA
  const auto room_tris = render::make_living_room().triangle_count();
  const auto roles = render::StickFigure::roles();  // the seed's 10-part order = Human10's Part10
  const auto mb = MotionBody::of(*rig);
  const render::Motion walk_h10 = as_render(rig, across_the_room(mb));
  long px = 0;
  const double render_ms = bench_render(walk_h10, roles, frames, renderer, T, px);
  std::printf("rendering, QVGA 320x240 (depth, labels, person, mask, colour, normals), living room of %ld triangles,\n"
              "camera 1.3 m high tilted 15 degrees, median of %d frames:\n", long(room_tris), frames);
  std::printf("  Human10 walking (%ld vertices, %ld triangles): %6.3f ms (person ~%ld px)\n", long(nv),
              long(rig->triangles().cols()), render_ms, px);
  double render_mh_ms = -1;
  if (rmh) {
    render_mh_ms = bench_render(as_render(rmh, across_the_room(MotionBody::of(*rmh))), roles, frames, renderer, T, px);
    std::printf("  MakeHuman10 walking (%ld vertices, %ld triangles): %6.3f ms (person ~%ld px)\n",
                long(rmh->rest_vertices().cols()), long(rmh->triangles().cols()), render_mh_ms, px);
  }
  // the capsule StickFigure at the sizes of the earlier bench-render, for reference
  std::vector<double> stick_ms;
  for (auto [segments, rings] : {std::pair{25, 10}, std::pair{36, 14}, std::pair{50, 22}}) {
    render::StickFigureOptions o;
    o.segments = segments;
    o.rings = rings;
    const render::StickFigure fig(o);
    stick_ms.push_back(bench_render(render::stick_walk_circle(fig, {2.4, 0.0}, 0.9, 0.8), roles, frames, renderer, T, px));
    std::printf("  StickFigure (%ld vertices, %ld triangles)  : %6.3f ms\n", long(fig.pose({}).mesh.vertex_count()),
                long(fig.triangle_count()), stick_ms.back());
  }
  double pose_us = median_us(reps, 20, [&](int i) { sink = sink + walk_h10(i / 30.0).mesh.vertices(0, 0); });
  std::printf("  posing Human10 for a frame (motion + skinning): %.1f us\n", pose_us);

  // sensor model on a rendered frame (depth + normals)
  render::RenderScene scene;
  scene.scene = render::make_living_room();
  scene.persons.push_back({walk_h10(1.0), render::PartPalette::from_outfit(roles, render::Outfit{})});
  const auto rr = renderer.render(scene, T);
  const render::SensorModel sensor;
  std::vector<double> ts, tc;
  long valid = 0;
  for (int i = 0; i < frames; ++i) {
    double t0 = cpu_us();
    const auto d = sensor.apply(rr.depth_m, rr.normals, rr.intrinsics, seed + std::uint64_t(i));
    ts.push_back((cpu_us() - t0) * 1e-3);
    valid += std::count_if(d.pixels().begin(), d.pixels().end(), [](auto x) { return x != 0; });
    ColorImage c = rr.color;
    t0 = cpu_us();
    sensor.apply_color(c, seed + std::uint64_t(i));
    tc.push_back((cpu_us() - t0) * 1e-3);
  }
  const double sensor_ms = median(ts), color_ms = median(tc);
  std::printf("  sensor model, depth                      : %6.3f ms (%.1f %% of the pixels read)\n", sensor_ms,
              100.0 * double(valid) / double(frames) / double(rr.depth_m.size()));
  std::printf("  sensor model, colour noise               : %6.3f ms\n", color_ms);
  // a whole SyntheticSequence frame: posing, rendering, sensor, copies
  render::SequenceOptions so;
  so.frames = frames;
  so.seed = seed;
  so.camera = cam;
  const render::SyntheticSequence seq(walk_h10, so);
  std::vector<double> tf;
  for (int i = 0; i < std::min(frames, 200); ++i) {
    const double t0 = cpu_us();
    const auto f = seq.frame(std::size_t(i));
    tf.push_back((cpu_us() - t0) * 1e-3);
    if (f.depth_mm.empty()) return 1;
  }
  const double frame_ms = median(tf);
  std::printf("  SyntheticSequence::frame (Human10)       : %6.3f ms = %.0f frames/s\n", frame_ms, 1000.0 / frame_ms);
  std::printf("  real-time budget at 30 fps: render + sensor use %.1f %% of a frame\n\n",
              100.0 * (render_ms + sensor_ms) / (1000.0 / 30));

  if (!pictures.empty()) {
    std::filesystem::create_directories(pictures);
    // seed Figure 8: [g = 1, s = 0] and [g = 1.2, s = 0.5]
    pics::Canvas fig(520, 460);
    const BodyRig<Human10> wide(human, RigOptions{0.5f});
    auto big = wide.rest_pose();
    big.scale = 1.2;
    big.translation.z() *= 1.2;
    pics::draw(fig, pose_body(*rig, rig->rest_pose()), 200, 0.55f, 2.2f);
    pics::draw(fig, pose_body(wide, big), 200, -0.55f, 2.2f);
    pics::write_png(pictures / "figure8.png", fig);
    namespace m = motions;
    // motions, one pose each
    const std::vector<std::pair<Motion, double>> clips = {
        {m::stand(mb), 1}, {m::walk(mb), 0.6}, {m::sit_down(mb), 2.5}, {m::drink(mb, 5, true), 2.5},
        {m::wave(mb), 2}, {m::reach_forward(mb), 2}, {m::bend(mb), 2}, {m::leg_crossing(mb), 5}, {m::fall_and_lie(mb), 1.15}};
    pics::Canvas strip(1700, 420);
    for (std::size_t k = 0; k < clips.size(); ++k) {
      HumanPose p = clips[k].first(clips[k].second);
      p.translation.x() = 0;
      p.translation.y() = 0;
      pics::draw(strip, pose_body(*rig, p), 200, (4.0f - float(k)) * 0.92f, 2.0f, 0.5f);
    }
    pics::write_png(pictures / "motions.png", strip);
    if (rmh) {
      const auto mbh = MotionBody::of(*rmh);
      pics::Canvas c2(900, 420);
      pics::draw(c2, pose_body(*rmh, rmh->rest_pose()), 220, 1.2f, 1.85f);
      pics::draw(c2, pose_body(*rmh, ground(mbh, HumanPose{})), 220, 0.0f, 1.85f);
      HumanPose d = motions::drink(mbh, 5)(2.5);
      d.translation.head<2>().setZero();
      pics::draw(c2, pose_body(*rmh, d), 220, -1.2f, 1.85f, 0.5f);
      pics::write_png(pictures / "makehuman.png", c2);
      // the two templates through the same interface: the same motions, Human10 above, MakeHuman10 below
      const std::vector<std::pair<Motion (*)(const MotionBody&), double>> same = {
          {[](const MotionBody& b) { return m::stand(b); }, 1},
          {[](const MotionBody& b) { return m::walk(b); }, 0.6},
          {[](const MotionBody& b) { return m::wave(b); }, 2},
          {[](const MotionBody& b) { return m::drink(b, 5, true); }, 2.5},
          {[](const MotionBody& b) { return m::reach_forward(b); }, 2},
          {[](const MotionBody& b) { return m::bend(b); }, 2}};
      pics::Canvas both(1100, 800);
      for (std::size_t k = 0; k < same.size(); ++k) {
        const float x0 = (2.5f - float(k)) * 0.92f;
        HumanPose a = same[k].first(mb)(same[k].second), b = same[k].first(mbh)(same[k].second);
        a.translation.head<2>().setZero();
        b.translation.head<2>().setZero();
        pics::draw(both, pose_body(*rig, a), 190, x0, 2.0f, 0.5f);
        pics::draw(both, pose_body(*rmh, b), 190, x0, 4.05f, 0.5f);
      }
      pics::write_png(pictures / "templates.png", both);
    }
    std::printf("pictures written to %s\n", pictures.string().c_str());
  }

  std::printf("other numbers: fk_us=%.3f jac_numeric_us=%.2f grad_10k_us=%.1f skin_us=%.1f skin_peer_us=%.1f "
              "skin_makehuman_us=%.1f human10_build_ms=%.1f sdf_mlookups_mixed_per_s=%.2f sdf_mlookups_all10_per_s=%.2f "
              "render_makehuman_ms=%.3f render_stick10k_ms=%.3f render_stick20k_ms=%.3f render_stick44k_ms=%.3f "
              "sensor_ms=%.3f color_noise_ms=%.3f frame_ms=%.3f\n",
              fk_us, numeric_us, grad_us, skin_us, peer_us, skin_mh_us, build_ms, double(lookups) / t_mixed,
              double(n10) * 10 / t_all10, render_mh_ms, stick_ms[0], stick_ms[1], stick_ms[2], sensor_ms, color_ms, frame_ms);
  std::printf("RESULT fk_jac_us=%.3f sdf_mlookups_per_s=%.2f render_ms=%.3f sdf_build_s=%.3f\n", fk_jac_us, mlps, render_ms,
              sdf_build_s);
  return sink == 12345.678 ? 2 : 0;
  } catch (const Error& e) {
    std::fprintf(stderr, "bench-body: %s\n", e.what());
    return 1;
  }
}
