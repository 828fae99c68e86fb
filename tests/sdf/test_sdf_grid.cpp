// Tests of mesh-to-SDF construction, trilinear lookup and SDF files (seed 5.3.1.2).
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <vector>

#include "hamon/core/random.hpp"
#include "hamon/sdf.hpp"
#include "test_support.hpp"

using namespace hamon;
using namespace hamon::sdf;
using Vec3 = Eigen::Vector3f;

namespace {

float box_distance(const Vec3& p, const Vec3& half) {
  const Vec3 q = p.cwiseAbs() - half;
  return q.cwiseMax(0.f).norm() + std::min(q.maxCoeff(), 0.f);
}

float capsule_distance(const Vec3& p, float r, float half_length) {
  const float z = std::clamp(p.z(), -half_length, half_length);
  return (p - Vec3(0, 0, z)).norm() - r;
}

/// A random point within `margin` of the grid box, mostly near the surface.
Vec3 random_point(Rng& rng, const SdfGridf& g, float margin = 0) {
  const Vec3 lo = g.origin().array() - margin, hi = g.max_corner().array() + margin;
  return Vec3(float(rng.uniform(lo.x(), hi.x())), float(rng.uniform(lo.y(), hi.y())),
              float(rng.uniform(lo.z(), hi.z())));
}

/// Distance of p's fractional cell coordinate to the nearest cell face, in voxels.
float distance_to_cell_face(const SdfGridf& g, const Vec3& p) {
  const Vec3 u = (p - g.origin()) / g.voxel_size();
  float m = 1;
  for (int a = 0; a < 3; ++a) {
    const float f = u[a] - std::floor(u[a]);
    m = std::min({m, f, 1 - f});
  }
  return m;
}

}  // namespace

TEST_CASE("sphere mesh: every sample within half a voxel of the analytic distance") {
  const float r = 0.1f;
  const auto mesh = make_sphere_mesh(r, 4);
  const auto g = mesh_to_sdf(mesh);
  CHECK(g.voxel_size() == doctest::Approx(0.005));
  // 10 cm padding on every side.
  CHECK(g.origin().x() <= -r - 0.1f + 1e-4f);
  CHECK(g.max_corner().x() >= r + 0.1f - 1e-4f);
  double max_err = 0, max_band_err = 0;
  for (int k = 0; k < g.dims().z(); ++k)
    for (int j = 0; j < g.dims().y(); ++j)
      for (int i = 0; i < g.dims().x(); ++i) {
        const Vec3 p = g.sample_position(i, j, k);
        const double truth = p.norm() - r;
        const double err = std::abs(g.at(i, j, k) - truth);
        max_err = std::max(max_err, err);
        if (std::abs(truth) < 0.015) max_band_err = std::max(max_band_err, err);
      }
  MESSAGE("sphere: max sample error " << max_err * 1000 << " mm, in the band " << max_band_err * 1000 << " mm");
  CHECK(max_err < 0.5 * g.voxel_size());
  CHECK(max_band_err < 2e-4);  // the polyhedron's sag is ~0.05 mm
  CHECK(g.value(Vec3::Zero()) == doctest::Approx(-r).epsilon(0.01));
}

TEST_CASE("box mesh: samples and interpolated points within half a voxel, sign at corners") {
  const Vec3 half(0.12f, 0.07f, 0.04f);
  const auto g = mesh_to_sdf(make_box_mesh(half, 3));
  double max_err = 0;
  for (int k = 0; k < g.dims().z(); ++k)
    for (int j = 0; j < g.dims().y(); ++j)
      for (int i = 0; i < g.dims().x(); ++i) {
        const Vec3 p = g.sample_position(i, j, k);
        max_err = std::max(max_err, double(std::abs(g.at(i, j, k) - box_distance(p, half))));
      }
  MESSAGE("box: max sample error " << max_err * 1000 << " mm");
  CHECK(max_err < 0.5 * g.voxel_size());
  Rng rng(3);
  for (int n = 0; n < 2000; ++n) {
    const Vec3 p = random_point(rng, g);
    CHECK(std::abs(g.value(p) - box_distance(p, half)) < 0.5f * g.voxel_size());
  }
  // Just outside a corner and an edge the sign must be positive (vertex and edge pseudo-normals).
  CHECK(g.value(half + Vec3::Constant(0.004f)) > 0);
  CHECK(g.value(Vec3(0, half.y() + 0.003f, half.z() + 0.003f)) > 0);
  CHECK(g.value(half - Vec3::Constant(0.004f)) < 0);
}

TEST_CASE("capsule (a body part): interpolated values near the surface") {
  const float r = 0.05f, hl = 0.15f;
  const auto mesh = make_capsule_mesh(r, hl, 32, 8, 8);
  MESSAGE("capsule: " << mesh.triangle_count() << " triangles");
  const auto g = mesh_to_sdf(mesh);
  Rng rng(5);
  double max_err = 0;
  for (int n = 0; n < 5000; ++n) {
    const Vec3 p = random_point(rng, g);
    const float truth = capsule_distance(p, r, hl);
    if (std::abs(truth) > 0.03f) continue;
    max_err = std::max(max_err, double(std::abs(g.value(p) - truth)));
  }
  // The 32-gon cross-section sits up to r (1 - cos(pi/32)) = 0.24 mm inside the circle.
  CHECK(max_err < 0.5 * g.voxel_size());
  MESSAGE("capsule: max error near the surface " << max_err * 1000 << " mm");
}

TEST_CASE("gradient: matches finite differences and has unit norm near the surface") {
  const auto g = mesh_to_sdf(make_sphere_mesh(0.08f, 4));
  Rng rng(11);
  int checked = 0;
  for (int n = 0; n < 3000 && checked < 500; ++n) {
    const Vec3 p = random_point(rng, g);
    if (distance_to_cell_face(g, p) < 0.05f) continue;  // the field is C0 across cell faces
    Vec3 grad;
    const float v = g.value_and_gradient(p, grad);
    CHECK(v == g.value(p));
    const float eps = 1e-4f;
    for (int a = 0; a < 3; ++a) {
      Vec3 d = Vec3::Zero();
      d[a] = eps;
      const float fd = (g.value(p + d) - g.value(p - d)) / (2 * eps);
      CHECK(std::abs(fd - grad[a]) < 2e-2f);
    }
    if (std::abs(v) < 0.02f) {
      CHECK(std::abs(grad.norm() - 1) < 0.05f);
      CHECK(grad.normalized().dot(p.normalized()) > 0.99f);  // radial
    }
    ++checked;
  }
  CHECK(checked >= 400);
}

TEST_CASE("outside the grid: box distance plus the clamped value, gradient pointing away") {
  const float r = 0.1f;
  const auto g = mesh_to_sdf(make_sphere_mesh(r, 3));
  const Vec3 hi = g.max_corner();
  const Vec3 inside_edge(hi.x(), 0.01f, -0.02f);
  const Vec3 outside = inside_edge + Vec3(0.3f, 0, 0);
  Vec3 grad;
  const float v = g.value_and_gradient(outside, grad);
  CHECK(v == doctest::Approx(g.value(inside_edge) + 0.3f).epsilon(1e-5));
  CHECK(grad.x() == doctest::Approx(1.f));
  // Upper bound of the true distance, and continuous at the box.
  Rng rng(9);
  for (int n = 0; n < 500; ++n) {
    const Vec3 p = random_point(rng, g, 1.0f);
    const float val = g.value_and_gradient(p, grad);
    if (!g.contains(p)) {
      CHECK(val >= p.norm() - r - 1e-3f);
      CHECK(grad.dot(p - g.origin() - 0.5f * (g.max_corner() - g.origin())) > 0);
    }
  }
  const Vec3 edge(hi.x(), hi.y(), 0);
  CHECK(std::abs(g.value(edge + Vec3(1e-5f, 1e-5f, 0)) - g.value(edge)) < 1e-4f);
  // A NaN query gives NaN, not a crash.
  CHECK(std::isnan(g.value(Vec3(std::numeric_limits<float>::quiet_NaN(), 0, 0))));
}

TEST_CASE("sign is robust to unwelded seams and small holes") {
  const float r = 0.1f;
  const auto welded = make_sphere_mesh(r, 3);
  // Unwelded: every triangle gets its own three vertices.
  TriangleMeshf soup;
  soup.vertices.resize(3, 3 * welded.triangle_count());
  soup.triangles.resize(3, welded.triangle_count());
  for (Eigen::Index t = 0; t < welded.triangle_count(); ++t)
    for (int k = 0; k < 3; ++k) {
      soup.vertices.col(3 * t + k) = welded.vertices.col(welded.triangles(k, t));
      soup.triangles(k, t) = std::int32_t(3 * t + k);
    }
  const auto a = mesh_to_sdf(welded), b = mesh_to_sdf(soup);
  REQUIRE(a.values().size() == b.values().size());
  float max_diff = 0;
  for (std::size_t i = 0; i < a.values().size(); ++i) max_diff = std::max(max_diff, std::abs(a.values()[i] - b.values()[i]));
  CHECK(max_diff < 1e-6f);

  // A hole: drop the triangles around one vertex (about 1 cm across).
  TriangleMeshf holed = welded;
  std::vector<Eigen::Index> keep;
  const Vec3 pole = welded.vertices.col(0);
  for (Eigen::Index t = 0; t < welded.triangle_count(); ++t) {
    const Vec3 c = (welded.vertices.col(welded.triangles(0, t)) + welded.vertices.col(welded.triangles(1, t)) +
                    welded.vertices.col(welded.triangles(2, t))) / 3;
    if ((c - pole).norm() > 0.012f) keep.push_back(t);
  }
  REQUIRE(Eigen::Index(keep.size()) < welded.triangle_count());
  holed.triangles.resize(3, Eigen::Index(keep.size()));
  for (std::size_t i = 0; i < keep.size(); ++i) holed.triangles.col(Eigen::Index(i)) = welded.triangles.col(keep[i]);
  const auto h = mesh_to_sdf(holed);
  int wrong = 0, total = 0;
  for (int k = 0; k < h.dims().z(); ++k)
    for (int j = 0; j < h.dims().y(); ++j)
      for (int i = 0; i < h.dims().x(); ++i) {
        const Vec3 p = h.sample_position(i, j, k);
        if ((p - pole).norm() < 0.03f) continue;  // right at the hole the sign is a matter of taste
        if (std::abs(p.norm() - r) < 1e-3f) continue;  // the polyhedron lies up to 0.2 mm inside the sphere
        ++total;
        const bool bad = (h.at(i, j, k) < 0) != (p.norm() < r);
        if (bad && wrong < 5)
          MESSAGE("wrong sign at " << p.transpose() << ": value " << h.at(i, j, k) << ", |p| " << p.norm()
                                   << ", from the hole " << (p - pole).norm());
        wrong += bad;
      }
  MESSAGE("holed sphere: " << wrong << " of " << total << " samples with the wrong sign");
  CHECK(wrong == 0);
  CHECK(h.value(Vec3::Zero()) < -0.09f);
}

TEST_CASE("options and bad meshes give ConfigError and InputError") {
  const auto mesh = make_sphere_mesh(0.05f, 1);
  MeshSdfOptions o;
  o.voxel_size = 0;
  CHECK_THROWS_AS(mesh_to_sdf(mesh, o), ConfigError);
  o = {};
  o.padding = 0.01;  // below (band + 1) voxels
  CHECK_THROWS_AS(mesh_to_sdf(mesh, o), ConfigError);
  o = {};
  o.band_voxels = 0;
  CHECK_THROWS_AS(mesh_to_sdf(mesh, o), ConfigError);
  o = {};
  o.max_voxels = 1000;
  CHECK_THROWS_AS(mesh_to_sdf(mesh, o), InputError);
  CHECK_THROWS_AS(mesh_to_sdf(TriangleMeshf{}), InputError);
  auto bad = mesh;
  bad.triangles(1, 3) = 9999;
  CHECK_THROWS_AS(mesh_to_sdf(bad), InputError);
  bad = mesh;
  bad.vertices(0, 2) = std::numeric_limits<float>::quiet_NaN();
  CHECK_THROWS_AS(mesh_to_sdf(bad), InputError);
  CHECK_THROWS_AS(SdfGridf(Eigen::Vector3i(1, 4, 4), Vec3::Zero(), 0.01f, std::vector<float>(16)), InputError);
}

TEST_CASE("configurable voxel size and padding") {
  MeshSdfOptions o;
  o.voxel_size = 0.01;
  o.padding = 0.05;
  const auto g = mesh_to_sdf(make_sphere_mesh(0.1f, 3), o);
  CHECK(g.voxel_size() == doctest::Approx(0.01));
  CHECK(g.max_corner().x() - g.origin().x() >= 0.3f - 1e-4f);
  CHECK(g.max_corner().x() - g.origin().x() <= 0.3f + 0.011f);
  CHECK(g.value(Vec3(0.12f, 0, 0)) == doctest::Approx(0.02f).epsilon(0.1));
}

TEST_CASE("SDF files: round trip, and truncated, foreign, wrong-version or corrupt files") {
  const auto dir = test::temp_dir("sdf-files");
  std::vector<SdfGridf> grids = {mesh_to_sdf(make_sphere_mesh(0.05f, 2)),
                                 mesh_to_sdf(make_capsule_mesh(0.04f, 0.1f, 16, 4, 4))};
  const auto path = dir / "parts.sdf";
  save_sdfs<float>(path, grids);
  const auto loaded = load_sdfs<float>(path);
  REQUIRE(loaded.size() == 2);
  for (std::size_t i = 0; i < 2; ++i) {
    CHECK(loaded[i].dims() == grids[i].dims());
    CHECK(loaded[i].origin() == grids[i].origin());
    CHECK(loaded[i].voxel_size() == grids[i].voxel_size());
    CHECK(loaded[i].values() == grids[i].values());
  }
  save_sdf(dir / "one.sdf", grids[0]);
  CHECK(load_sdf<float>(dir / "one.sdf").values() == grids[0].values());
  CHECK_THROWS_AS(load_sdf<float>(path), FileError);  // two grids, one expected

  std::ifstream in(path, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  auto write = [&](const std::string& name, const std::string& content) {
    std::ofstream(dir / name, std::ios::binary) << content;
    return dir / name;
  };
  CHECK_THROWS_AS(load_sdfs<float>(write("truncated.sdf", bytes.substr(0, bytes.size() / 2))), FileError);
  CHECK_THROWS_AS(load_sdfs<float>(write("header-only.sdf", bytes.substr(0, 10))), FileError);
  CHECK_THROWS_AS(load_sdfs<float>(write("foreign.sdf", "P6\n640 480\n255\n" + std::string(100, 'x'))), FileError);
  CHECK_THROWS_AS(load_sdfs<float>(write("empty.sdf", "")), FileError);
  std::string v2 = bytes;
  v2[8] = 2;  // version field
  CHECK_THROWS_AS(load_sdfs<float>(write("v2.sdf", v2)), FileError);
  std::string flipped = bytes;
  flipped[bytes.size() / 3] ^= 0x40;  // a value byte: checksum mismatch
  CHECK_THROWS_AS(load_sdfs<float>(write("flipped.sdf", flipped)), FileError);
  CHECK_THROWS_AS(load_sdfs<float>(write("trailing.sdf", bytes + "junk")), FileError);
  CHECK_THROWS_AS(load_sdfs<double>(path), FileError);  // float file read as double
  CHECK_THROWS_AS(load_sdfs<float>(dir / "missing.sdf"), FileError);
  try {
    load_sdfs<float>(dir / "v2.sdf");
  } catch (const FileError& e) {
    CHECK(e.file() == dir / "v2.sdf");
    CHECK(std::string(e.what()).find("version") != std::string::npos);
  }
}

TEST_CASE("abs_lower_bound never exceeds |value| and prunes far parts") {
  const auto g = mesh_to_sdf(make_capsule_mesh(0.05f, 0.15f, 24, 6, 6));
  Rng rng(21);
  int pruned = 0;
  for (int n = 0; n < 20000; ++n) {
    const Vec3 p = random_point(rng, g, 0.5f);
    const float lb = g.abs_lower_bound(p);
    CHECK(lb >= 0);
    CHECK(lb <= std::abs(g.value(p)) + 1e-6f);
    pruned += lb > 0.05f;
  }
  CHECK(pruned > 10000);  // most points of the enlarged box are far from the capsule
  CHECK(g.abs_lower_bound(Vec3(0, 0.05f, 0)) == 0.f);  // at the surface
}

TEST_CASE("corrupted SDF files: every truncation is a FileError, changed bytes never crash") {
  const auto dir = test::temp_dir("sdf-corrupt");
  save_sdfs<float>(dir / "parts.sdf", std::vector<SdfGridf>{mesh_to_sdf(make_sphere_mesh(0.05f, 1))});
  const auto n = test::check_corruptions(dir / "parts.sdf", [](const auto& p) { (void)load_sdfs<float>(p); }, 128, 512);
  CHECK(n.truncated_loaded == 0);
  CHECK(n.changed > 0);
}
