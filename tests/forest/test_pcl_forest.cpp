// The PCL gpu/people tree reader and its CPU evaluation.
#include <bzlib.h>

#include <fstream>
#include <sstream>

#include "hamon/forest.hpp"
#include "hamon/forest/pcl_people_forest.hpp"
#include "test_support.hpp"

using namespace hamon;
using namespace hamon::forest;

namespace {
void write_text(const std::filesystem::path& p, const std::string& s) { std::ofstream(p, std::ios::binary) << s; }

std::string bz2(const std::string& s) {
  std::vector<char> out(s.size() * 2 + 600);
  unsigned len = unsigned(out.size());
  REQUIRE(BZ2_bzBuffToBuffCompress(out.data(), &len, const_cast<char*>(s.data()), unsigned(s.size()), 9, 0, 0) == BZ_OK);
  return {out.data(), len};
}

// A depth-2 tree: root tests the pixel 10 px·m to the right against the pixel
// itself; its children test nothing (offsets 0, threshold -1 / 0).
const char* kTinyTree =
    "2\n"
    "10 0 0 0 100\n"  // root: d(x + 10/d) - d(x) > 100 -> right
    "0 0 0 0 -1\n"    // left child: 0 > -1 always -> right (leaf 1)
    "0 0 0 0 0\n"     // right child: 0 > 0 never -> left (leaf 2)
    "3\n7\n19\n4\n";
}  // namespace

TEST_CASE("PCL tree text format: parse, semantics, errors") {
  const auto dir = test::temp_dir("pcl-tree");
  write_text(dir / "tiny.txt", kTinyTree);
  write_text(dir / "tiny.txt.bz2", bz2(kTinyTree));
  const auto t = read_pcl_tree(dir / "tiny.txt");
  CHECK(t.depth == 2);
  REQUIRE(t.nodes.size() == 3);
  CHECK(t.nodes[0].du1 == 10);
  CHECK(t.nodes[0].thresh == 100);
  CHECK(t.leaves == std::vector<std::uint8_t>{3, 7, 19, 4});
  const auto tb = read_pcl_tree(dir / "tiny.txt.bz2");
  CHECK(tb.leaves == t.leaves);

  // depth 1000 mm: scale 1, probe 10 px right. Step edge at u = 15.
  DepthImageMm d(30, 4, 1000);
  for (int v = 0; v < 4; ++v)
    for (int u = 15; u < 30; ++u) d(u, v) = 2000;
  CHECK(pcl_evaluate_tree(t, d.view(), 2, 1) == 7);    // 1000 - 1000 = 0 <= 100: left, then right -> leaf 1
  CHECK(pcl_evaluate_tree(t, d.view(), 8, 1) == 19);   // 2000 - 1000 > 100: right, then left -> leaf 2
  // clamping: probing beyond the right border reads the border pixel (PCL's texture clamp)
  CHECK(pcl_evaluate_tree(t, d.view(), 25, 1) == 7);   // reads u = 29 (2000) - 2000 = 0
  // 2000 mm halves the pixel offset: at u = 9 on a 2 m plane the probe lands at 14
  DepthImageMm d2(30, 4, 2000);
  for (int v = 0; v < 4; ++v) d2(14, v) = 3000;
  CHECK(pcl_evaluate_tree(t, d2.view(), 9, 1) == 19);
  CHECK(pcl_evaluate_tree(t, d2.view(), 8, 1) == 7);
  // background and missing depth get PCL's background label
  d(3, 3) = 0;
  d(4, 3) = kPclBackgroundDepth;
  CHECK(pcl_evaluate_tree(t, d.view(), 3, 3) == kPclBackground);
  CHECK(pcl_evaluate_tree(t, d.view(), 4, 3) == kPclBackground);

  // three copies merge to the same labels
  const PclPeopleForest forest({t, t, t});
  const auto labels = forest.label(d.view());
  CHECK(labels(2, 1) == 7);
  CHECK(labels(8, 1) == 19);
  CHECK(labels(3, 3) == kPclBackground);

  // malformed files
  write_text(dir / "short.txt", std::string(kTinyTree).substr(0, 30));
  CHECK_THROWS_WITH_AS(read_pcl_tree(dir / "short.txt"), doctest::Contains("truncated"), FileError);
  write_text(dir / "depth.txt", "40\n1 2 3 4 5\n");
  CHECK_THROWS_WITH_AS(read_pcl_tree(dir / "depth.txt"), doctest::Contains("depth"), FileError);
  write_text(dir / "label.txt", "1\n0 0 0 0 0\n3\n40\n");
  CHECK_THROWS_WITH_AS(read_pcl_tree(dir / "label.txt"), doctest::Contains("leaf label"), FileError);
  write_text(dir / "extra.txt", std::string(kTinyTree) + "5\n");
  CHECK_THROWS_AS(read_pcl_tree(dir / "extra.txt"), FileError);
  write_text(dir / "text.txt", "hello world\n");
  CHECK_THROWS_AS(read_pcl_tree(dir / "text.txt"), FileError);
  const auto z = bz2(kTinyTree);
  write_text(dir / "cut.bz2", z.substr(0, z.size() / 2));
  CHECK_THROWS_AS(read_pcl_tree(dir / "cut.bz2"), FileError);
  CHECK_THROWS_AS(read_pcl_tree(dir / "none.bz2"), FileError);
  CHECK_THROWS_AS(PclPeopleForest(std::vector<PclTree>{}), ConfigError);
}

TEST_CASE("the real PCL people trees load with the documented structure") {
  HAMON_REQUIRE_DATA(dir, "pcl-people-forest");
  // One tree is enough to check the structure (the bench loads all three).
  const auto t = read_pcl_tree(dir / "forest1_tree_20.txt.bz2");
  CHECK(t.depth == 20);
  CHECK(t.nodes.size() == (1u << 20) - 1);
  CHECK(t.leaves.size() == (1u << 20));
  std::vector<int> hist(kPclNumLabels, 0);
  for (auto l : t.leaves) ++hist[l];
  int parts_present = 0;
  for (int l = 0; l < kPclNumParts; ++l) parts_present += hist[l] > 0;
  MESSAGE("parts present in tree 1 leaves: " << parts_present << ", background leaves " << hist[kPclBackground]);
  CHECK(parts_present == kPclNumParts);
  // A person-sized slab at 2 m in front of nothing gets body labels, the rest background.
  DepthImageMm d(320, 240, kPclBackgroundDepth);
  for (int v = 40; v < 220; ++v)
    for (int u = 140; u < 180; ++u) d(u, v) = std::uint16_t(1800 + (u * 7 + v * 13) % 400);  // a rough slab
  const PclPeopleForest forest({t});
  const auto labels = forest.label(d.view());
  // the interleaved batch traversal gives exactly the labels of the plain one
  int differ = 0, evaluated = 0;
  for (int v = 40; v < 220; v += 3)
    for (int u = 140; u < 180; u += 2) {
      const std::uint32_t px = std::uint32_t(v * 320 + u);
      std::uint8_t blocked_label = 0;
      pcl_evaluate_tree_batch(forest.trees()[0], d.view(), &px, 1, &blocked_label, 1);
      differ += blocked_label != pcl_evaluate_tree(t, d.view(), u, v);
      ++evaluated;
    }
  CHECK(differ == 0);
  CHECK(evaluated > 1000);
  int body = 0;
  for (int v = 40; v < 220; ++v)
    for (int u = 140; u < 180; ++u) body += labels(u, v) < kPclNumParts;
  CHECK(body > 0);
  CHECK(labels(10, 10) == kPclBackground);
  const auto c = colorize_pcl_labels(labels.view());
  CHECK(c(10, 10) == Rgb8{0, 0, 0});
}

TEST_CASE("corrupted PCL tree files, plain and bz2: FileErrors, never a crash") {
  const auto dir = test::temp_dir("pcl-tree-corrupt");
  write_text(dir / "tiny.txt", kTinyTree);
  write_text(dir / "tiny.txt.bz2", bz2(kTinyTree));
  const auto plain = test::check_corruptions(dir / "tiny.txt", [](const auto& p) { (void)read_pcl_tree(p); }, 64, 512);
  CHECK(plain.truncated_loaded <= 2);  // a cut inside the last leaf label, or of the final newline
  const auto packed = test::check_corruptions(dir / "tiny.txt.bz2", [](const auto& p) { (void)read_pcl_tree(p); }, 64, 512);
  CHECK(packed.truncated_loaded == 0);  // a bz2 stream cut anywhere does not end
  CHECK(packed.changed > packed.changed_loaded);  // the stream's CRC catches changes
}
