// Enrolment database (matching, file round trip, corruption) and temporal
// fusion (voting, memory, intruder decision), on constructed descriptors.
#include <fstream>

#include "hamon/core/random.hpp"
#include "hamon/identify/face_database.hpp"
#include "hamon/identify/identity_fusion.hpp"
#include "test_support.hpp"

using namespace hamon;
using namespace hamon::identify;
namespace fs = std::filesystem;

namespace {
FaceEmbedding random_unit(Rng& rng, float norm = 1.0f) {
  FaceEmbedding e;
  for (int i = 0; i < 128; ++i) e[i] = float(rng.normal());
  return e.normalized() * norm;
}
FaceEmbedding jitter(const FaceEmbedding& e, Rng& rng, float sigma) {
  FaceEmbedding j = e;
  for (int i = 0; i < 128; ++i) j[i] += float(rng.normal(0, sigma));
  return j;
}
// Two people, the first with two signatures (one a non-ASCII name).
FaceDatabase two_people(std::uint64_t seed) {
  Rng rng(seed);
  FaceDatabase db;
  db.enrol("Ada", random_unit(rng));
  db.enrol("Ada", random_unit(rng));
  db.enrol("Bé Zoë", random_unit(rng));
  return db;
}
}  // namespace

TEST_CASE("FaceDatabase: nearest person, several signatures, calibration") {
  Rng rng(3);
  FaceDatabase db;
  std::vector<FaceEmbedding> centre;
  for (int p = 0; p < 5; ++p) {
    centre.push_back(random_unit(rng));
    for (int k = 0; k < 3; ++k) db.enrol("person" + std::to_string(p), jitter(centre.back(), rng, 0.02f));
  }
  CHECK(db.size() == 5);
  CHECK(db.signature_count() == 15);
  CHECK(db.find("person3") == 3);
  CHECK(db.find("nobody") == -1);
  for (int p = 0; p < 5; ++p) {
    const auto m = db.nearest(jitter(centre[std::size_t(p)], rng, 0.02f));
    CHECK(m.person == p);
    CHECK(m.distance < 0.5f);
  }
  // Random unit vectors are ~1.41 apart; jittered copies ~0.32: the
  // calibrated threshold must fall between.
  const auto cal = db.calibrate_threshold();
  CHECK(cal.threshold > 0.35f);
  CHECK(cal.threshold < 1.35f);
  CHECK(cal.same_below_pct == doctest::Approx(100));
  CHECK_THROWS_AS(db.enrol("", centre[0]), InputError);
  FaceEmbedding bad = centre[0];
  bad[5] = std::nanf("");
  CHECK_THROWS_AS(db.enrol("x", bad), InputError);
  CHECK(FaceDatabase{}.nearest(centre[0]).person == -1);
}

TEST_CASE("FaceDatabase: save and load, corruption is a FileError") {
  const FaceDatabase db = two_people(4);
  const auto dir = test::temp_dir("identify-db");
  const auto file = dir / "faces.hfdb";
  db.save(file);
  const auto back = FaceDatabase::load(file);
  REQUIRE(back.size() == 2);
  CHECK(back.name(1) == "Bé Zoë");
  REQUIRE(back.person(0).signatures.size() == 2);
  CHECK((back.person(0).signatures[1] - db.person(0).signatures[1]).norm() == 0.0f);

  std::ifstream in(file, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  auto write = [&](const std::string& b) {
    std::ofstream(dir / "bad.hfdb", std::ios::binary | std::ios::trunc).write(b.data(), std::streamsize(b.size()));
    return dir / "bad.hfdb";
  };
  CHECK_THROWS_WITH_AS(FaceDatabase::load(write(bytes.substr(0, bytes.size() / 2))), doctest::Contains("corrupt"), FileError);
  CHECK_THROWS_WITH_AS(FaceDatabase::load(write(bytes.substr(0, 10))), doctest::Contains("truncated"), FileError);
  std::string flipped = bytes;
  flipped[40] ^= 0x10;
  CHECK_THROWS_WITH_AS(FaceDatabase::load(write(flipped)), doctest::Contains("corrupt"), FileError);
  std::string magic = bytes;
  magic[0] = 'X';
  CHECK_THROWS_WITH_AS(FaceDatabase::load(write(magic)), doctest::Contains("bad magic"), FileError);
  std::string version = bytes;
  version[8] = 9;
  CHECK_THROWS_WITH_AS(FaceDatabase::load(write(version)), doctest::Contains("version 9"), FileError);
  CHECK_THROWS_AS(FaceDatabase::load(dir / "missing.hfdb"), FileError);
}

TEST_CASE("IdentityFusion: intruder threshold, voting and memory") {
  IdentityFusionOptions o;
  o.match_threshold = 0.5f;
  o.memory_length = 0;
  o.voting = false;
  SUBCASE("single frames: nearest within threshold, else unknown") {
    IdentityFusion f(o);
    CHECK(f.observe({0.7f, 0.3f, 0.9f}).person == 1);
    const auto r = f.observe({0.7f, 0.6f, 0.9f});
    CHECK(r.person == -1);
    CHECK(r.intruder());
    CHECK(f.observe({}).person == -1);  // empty database: everyone is unknown
  }
  SUBCASE("voting outvotes a stray frame and needs a majority") {
    o.voting = true;
    o.window = 10;
    IdentityFusion f(o);
    for (int i = 0; i < 6; ++i) f.observe({0.2f, 0.8f});
    const auto stray = f.observe({0.8f, 0.2f});
    CHECK(stray.frame_person == 1);
    CHECK(stray.person == 0);
    CHECK(stray.votes == 6);
    CHECK(stray.frames == 7);
    f.new_track();
    // An intruder that sometimes lands under a threshold: no majority.
    for (int i = 0; i < 10; ++i) {
      const auto r = f.observe(i % 3 == 0 ? std::vector<float>{0.45f, 0.9f} : std::vector<float>{0.7f, 0.9f});
      if (i > 0) CHECK(r.person == -1);
    }
  }
  SUBCASE("the memory favours a person seen in the last samples") {
    o.memory_length = 10;
    o.memory_boost = 0.1f;
    IdentityFusion f(o);
    for (int i = 0; i < 10; ++i) CHECK(f.observe({0.3f, 0.6f}).person == 0);
    // An ambiguous frame: person 1 is a little nearer, but 0 was just seen.
    const auto r = f.observe({0.34f, 0.30f});
    CHECK(r.person == 0);
    CHECK(r.frame_distance == doctest::Approx(0.24f));
    f.reset();
    CHECK(f.observe({0.34f, 0.30f}).person == 1);
  }
  SUBCASE("bad options") {
    o.window = 0;
    CHECK_THROWS_AS(IdentityFusion{o}, ConfigError);
    o = {};
    o.memory_boost = 1.0f;
    CHECK_THROWS_AS(IdentityFusion{o}, ConfigError);
  }
}

TEST_CASE("corrupted face databases: every truncation is a FileError, changed bytes never crash") {
  const auto dir = test::temp_dir("identify-db-corrupt");
  two_people(9).save(dir / "faces.hfdb");
  const auto n = test::check_corruptions(dir / "faces.hfdb", [](const auto& p) { (void)FaceDatabase::load(p); }, 128, 512);
  CHECK(n.truncated_loaded == 0);
  CHECK(n.changed > n.changed_loaded);
}
