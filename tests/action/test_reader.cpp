#include <fstream>

#include "hamon/action/msr_action3d.hpp"
#include "test_support.hpp"

namespace ha = hamon::action;

namespace {
std::filesystem::path write(const std::filesystem::path& dir, const std::string& name, const std::string& text) {
  const auto p = dir / name;
  std::ofstream(p) << text;
  return p;
}
std::string frame_text(float base, int joints = 20) {
  std::string s;
  for (int j = 0; j < joints; ++j)
    s += std::to_string(base + 0.01f * float(j)) + " " + std::to_string(0.5f + 0.02f * float(j)) + " 2.5 1.0\n";
  return s;
}
}  // namespace

TEST_CASE("MSR reader: a real skeleton3D file and its screen twin") {
  HAMON_REQUIRE_DATA(dir, "msr-action3d");
  const auto s = ha::read_msr_real3d(dir / "skeleton-real3d" / "a05_s03_e02_skeleton3D.txt");
  CHECK(s.joints == 20);
  CHECK(s.frames() > 10);
  CHECK(s.label == 4);
  CHECK(s.subject == 3);
  CHECK(s.repetition == 2);
  CHECK(s.name == "a05_s03_e02");
  // Head above the hip centre (y up), about 0.6-0.8 m.
  const float h = s.point(0, 19).y() - s.point(0, 6).y();
  CHECK(h > 0.4f);
  CHECK(h < 1.0f);
  const auto sc = ha::read_msr_screen(dir / "skeleton-screen" / "a05_s03_e02_skeleton.txt");
  REQUIRE(sc.frames() == s.frames());
  // The back-projected depth matches the real3d z to 1 %.
  for (Eigen::Index t = 0; t < s.frames(); t += 7)
    for (int j = 0; j < 20; ++j) CHECK(std::abs(sc.point(t, j).z() - s.point(t, j).z()) < 0.01f * s.point(t, j).z() + 1e-3f);
}

TEST_CASE("MSR reader: all-zero sequence reported and dropped, splits read") {
  HAMON_REQUIRE_DATA(dir, "msr-action3d");
  const auto z = ha::read_msr_real3d(dir / "skeleton-real3d" / "a13_s09_e02_skeleton3D.txt");
  CHECK(ha::all_zero(z));
  CHECK_THROWS_AS(ha::repair(const_cast<ha::JointSequence&>(z)), hamon::InputError);
  const auto ds = ha::load_msr_action3d(dir);
  CHECK(ds.sequences.size() == 566);
  REQUIRE(ds.skipped.size() == 1);
  CHECK(ds.skipped[0].find("a13_s09_e02") != std::string::npos);
  for (const auto& s : ds.sequences) CHECK_FALSE(ha::all_zero(s));
  const auto test = ha::read_msr_split(dir / "splits" / "t3_as1_test.txt");
  CHECK(test.size() == 106);
}

TEST_CASE("MSR reader: malformed, truncated, empty and missing files are FileErrors") {
  const auto dir = hamon::test::temp_dir("action-reader");
  CHECK_THROWS_AS(ha::read_msr_real3d(dir / "missing_skeleton3D.txt"), hamon::FileError);
  CHECK_THROWS_AS(ha::read_msr_real3d(write(dir, "empty.txt", "")), hamon::FileError);
  // 19 joint lines: a truncated frame.
  std::string trunc = frame_text(0.f);
  trunc = trunc.substr(0, trunc.rfind('\n', trunc.size() - 2) + 1);
  try {
    (void)ha::read_msr_real3d(write(dir, "a01_s01_e01_skeleton3D.txt", frame_text(0.f) + trunc));
    FAIL("no error for a truncated file");
  } catch (const hamon::FileError& e) {
    CHECK(std::string(e.what()).find("truncated") != std::string::npos);
  }
  try {
    (void)ha::read_msr_real3d(write(dir, "bad.txt", "0.1 0.2 abc 1\n"));
    FAIL("no error for a bad token");
  } catch (const hamon::FileError& e) {
    CHECK(std::string(e.what()).find("line 1") != std::string::npos);
  }
  CHECK_THROWS_AS(ha::read_msr_real3d(write(dir, "three.txt", "0.1 0.2 0.3\n")), hamon::FileError);
  CHECK_THROWS_AS(ha::read_msr_split(write(dir, "split.txt", "a01_s01_e01\nnonsense\n")), hamon::FileError);
  CHECK_THROWS_AS(ha::load_msr_action3d(dir / "nowhere"), hamon::FileError);
}

TEST_CASE("MSR reader: NaN coordinates and zero-confidence joints are repaired") {
  const auto dir = hamon::test::temp_dir("action-nan");
  std::string text = frame_text(0.f) + frame_text(0.1f) + frame_text(0.2f);
  // Joint 3 of frame 1 (line 24) becomes NaN.
  std::size_t pos = 0;
  for (int i = 0; i < 23; ++i) pos = text.find('\n', pos) + 1;
  text.replace(pos, text.find('\n', pos) - pos, "nan nan nan 0.0");
  auto s = ha::read_msr_real3d(write(dir, "a02_s01_e01_skeleton3D.txt", text));
  REQUIRE(s.frames() == 3);
  CHECK_FALSE(s.point(1, 3).allFinite());
  const auto rep = ha::repair(s, {.min_confidence = -1.f});
  CHECK(rep.filled_points == 1);
  CHECK(s.positions.allFinite());
  // Interpolated halfway between frames 0 and 2.
  CHECK(s.point(1, 3).x() == doctest::Approx(0.13f).epsilon(1e-4));
  // With min_confidence 0, a joint of confidence 0 is missing too (NiTE semantics).
  auto s2 = ha::read_msr_real3d(write(dir, "a02_s01_e02_skeleton3D.txt", frame_text(0.f) + frame_text(0.1f)));
  s2.confidence(5, 0) = 0.f;
  s2.point(0, 5) = Eigen::Vector3f(9, 9, 9);  // a tracker's garbage for an unseen joint
  ha::repair(s2, {.min_confidence = 0.f});
  CHECK(s2.point(0, 5).isApprox(s2.point(1, 5)));
  // An all-NaN sequence cannot be repaired.
  std::string allnan;
  for (int j = 0; j < 40; ++j) allnan += "nan nan nan 1\n";
  auto s3 = ha::read_msr_real3d(write(dir, "a02_s01_e03_skeleton3D.txt", allnan));
  CHECK_THROWS_AS(ha::repair(s3), hamon::InputError);
}

TEST_CASE("JointSequence: skeletons, slices, resampling and mirroring") {
  std::vector<hamon::Skeleton> sk(5);
  for (int t = 0; t < 5; ++t)
    for (std::size_t j = 0; j < hamon::kJointCount; ++j) {
      sk[std::size_t(t)].positions[j] = Eigen::Vector3f(float(j), float(t), 2.f);
      sk[std::size_t(t)].confidence[j] = 1.f;
    }
  const auto s = ha::from_skeletons(sk);
  CHECK(s.joints == 15);
  CHECK(s.frames() == 5);
  CHECK(s.point(3, 7).isApprox(Eigen::Vector3f(7, 3, 2)));
  CHECK(s.slice(1, 2).point(0, 7).y() == 1.f);
  const auto r = ha::resample(s, 9);
  CHECK(r.frames() == 9);
  CHECK(r.point(1, 0).y() == doctest::Approx(0.5f));
  const auto L = ha::JointLayout::nite15();
  const auto m = ha::mirrored(s, L);
  CHECK(m.point(0, L.left_hand).x() == -float(L.right_hand));
  CHECK(ha::mirrored(m, L).positions.isApprox(s.positions));
  CHECK_THROWS_AS(ha::mirrored(s, ha::JointLayout::msr20()), hamon::AssertionError);
}

TEST_CASE("corrupted MSR skeleton files: FileErrors, never a crash") {
  const auto dir = hamon::test::temp_dir("action-reader-corrupt");
  const auto good = write(dir, "a01_s01_e01_skeleton3D.txt", frame_text(0.f) + frame_text(0.1f) + frame_text(0.2f));
  REQUIRE(ha::read_msr_real3d(good).frames() == 3);
  const auto n = hamon::test::check_corruptions(good, [](const auto& p) { (void)ha::read_msr_real3d(p); }, 128, 512);
  CHECK(n.truncated_loaded <= 3);  // a cut inside a frame's last number
  CHECK(n.changed > 0);
}
