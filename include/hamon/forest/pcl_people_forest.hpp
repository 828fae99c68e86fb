#pragma once
/// \file
/// The body-part trees of PCL's gpu/people module, read from their text
/// format and run on the CPU with PCL's semantics (seed 5.2.1 compatibility
/// reference). Needs libbz2 for the `.bz2` files (link `BZip2::BZip2`).
///
/// File format (PCL `trees::loadTree`): a depth line D, then 2^D - 1 split
/// lines `du1 dv1 du2 dv2 thresh` (complete tree, breadth-first, children of
/// node n at 2n+1 / 2n+2), then 2^D leaf labels.
///
/// Semantics (PCL `multi_tree.cu`): with depth d(x) in mm and scale
/// s = 1000 / d(x) (PCL's `focal` constant 1000), probes read
/// d(u + du*s, v + dv*s) rounded down and clamped to the image border (CUDA
/// texture clamp addressing); the test `d1 - d2 > thresh` goes to the right
/// child. Pixels whose depth is 65535 (PCL's background marker, set by its
/// foreground preparation) get label 29 (PCL's background); pixels without
/// depth (0) also get 29 here, where PCL would probe with an infinite scale.
/// Several trees are merged as PCL does: the majority label, and on a tie a
/// vote over the 3x3 neighbourhood counting neighbours within 50 mm in depth.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "hamon/core/assert.hpp"
#include "hamon/core/error.hpp"
#include "hamon/core/image.hpp"
#include "hamon/forest/depth_feature.hpp"
#include "hamon/forest/detail/bzip2.hpp"

namespace hamon::forest {

/// PCL's body-part labels (`part_t` in pcl/gpu/people/label_common.h).
enum class PclPart : std::uint8_t {
  Lfoot = 0, Lleg, Lknee, Lthigh, Rfoot, Rleg, Rknee, Rthigh, Rhips, Lhips, Neck,
  Rarm, Relbow, Rforearm, Rhand, Larm, Lelbow, Lforearm, Lhand,
  FaceLB, FaceRB, FaceLT, FaceRT, Rchest, Lchest
};
inline constexpr int kPclNumParts = 25;        ///< body parts 0..24
inline constexpr int kPclNumLabels = 32;       ///< labels a tree leaf may hold
inline constexpr std::uint8_t kPclBackground = 29;
inline constexpr std::uint16_t kPclBackgroundDepth = 65535;

/// Names of PCL's 25 parts, by label.
inline constexpr std::array<std::string_view, kPclNumParts> kPclPartNames = {
    "Lfoot", "Lleg", "Lknee", "Lthigh", "Rfoot", "Rleg", "Rknee", "Rthigh", "Rhips", "Lhips", "Neck", "Rarm", "Relbow",
    "Rforearm", "Rhand", "Larm", "Lelbow", "Lforearm", "Lhand", "FaceLB", "FaceRB", "FaceLT", "FaceRT", "Rchest", "Lchest"};

/// True for the four face labels (the head).
inline constexpr bool pcl_is_head(std::uint8_t l) { return l >= 19 && l <= 22; }
/// True for the foot labels.
inline constexpr bool pcl_is_foot(std::uint8_t l) { return l == 0 || l == 4; }

/// One PCL split node: two probe offsets (pixel·metres) and a threshold (mm).
struct PclNode {
  std::int16_t du1 = 0, dv1 = 0, du2 = 0, dv2 = 0;
  std::int16_t thresh = 0;
};

/// One complete PCL tree.
struct PclTree {
  int depth = 0;
  std::vector<PclNode> nodes;         ///< 2^depth - 1
  std::vector<std::uint8_t> leaves;   ///< 2^depth labels
};

namespace detail {
class TextCursor {
 public:
  TextCursor(const char* b, const char* e, const std::filesystem::path& path) : b_(b), p_(b), e_(e), path_(path) {}
  long next_int(const char* what) {
    while (p_ < e_ && (*p_ == ' ' || *p_ == '\t' || *p_ == '\n' || *p_ == '\r')) ++p_;
    if (p_ == e_) throw FileError(path_, std::string("truncated tree file: missing ") + what);
    bool neg = false;
    if (*p_ == '-' || *p_ == '+') neg = *p_++ == '-';
    if (p_ == e_ || *p_ < '0' || *p_ > '9') throw FileError(path_, std::string("expected an integer for ") + what + " at byte " + std::to_string(offset()));
    long v = 0;
    while (p_ < e_ && *p_ >= '0' && *p_ <= '9') {
      v = v * 10 + (*p_++ - '0');
      if (v > 1'000'000'000L) throw FileError(path_, std::string("integer out of range for ") + what);
    }
    return neg ? -v : v;
  }
  bool at_end() {
    while (p_ < e_ && (*p_ == ' ' || *p_ == '\t' || *p_ == '\n' || *p_ == '\r')) ++p_;
    return p_ == e_;
  }
  std::size_t offset() const { return std::size_t(p_ - b_); }

 private:
  const char* b_;
  const char* p_;
  const char* e_;
  const std::filesystem::path& path_;
};

inline std::int16_t to_i16(long v, const std::filesystem::path& path, const char* what) {
  if (v < -32768 || v > 32767) throw FileError(path, std::string(what) + " " + std::to_string(v) + " does not fit PCL's int16");
  return std::int16_t(v);
}
}  // namespace detail

/// Parses a PCL tree from its text (already decompressed). `max_depth` caps
/// the declared depth (PCL's trees have 20).
inline PclTree parse_pcl_tree(const char* text, std::size_t size, const std::filesystem::path& path, int max_depth = 24) {
  detail::TextCursor c(text, text + size, path);
  PclTree t;
  const long depth = c.next_int("tree depth");
  if (depth < 1 || depth > max_depth)
    throw FileError(path, "tree depth " + std::to_string(depth) + " outside 1.." + std::to_string(max_depth) + " (not a PCL tree?)");
  t.depth = int(depth);
  const std::size_t nn = (std::size_t(1) << depth) - 1;
  t.nodes.resize(nn);
  for (auto& n : t.nodes) {
    n.du1 = detail::to_i16(c.next_int("split du1"), path, "offset");
    n.dv1 = detail::to_i16(c.next_int("split dv1"), path, "offset");
    n.du2 = detail::to_i16(c.next_int("split du2"), path, "offset");
    n.dv2 = detail::to_i16(c.next_int("split dv2"), path, "offset");
    n.thresh = detail::to_i16(c.next_int("split threshold"), path, "threshold");
  }
  t.leaves.resize(nn + 1);
  for (auto& l : t.leaves) {
    const long v = c.next_int("leaf label");
    if (v < 0 || v >= kPclNumLabels) throw FileError(path, "leaf label " + std::to_string(v) + " outside 0..31");
    l = std::uint8_t(v);
  }
  if (!c.at_end()) throw FileError(path, "unexpected data after the " + std::to_string(nn + 1) + " leaf labels");
  return t;
}

/// Reads a PCL tree file (`.bz2` compressed or plain text).
inline PclTree read_pcl_tree(const std::filesystem::path& path) {
  auto raw = detail::read_file_bytes(path);
  const bool bz = raw.size() >= 3 && raw[0] == 'B' && raw[1] == 'Z' && raw[2] == 'h';
  if (bz) {
    const auto text = detail::bunzip2(raw.data(), raw.size(), path);
    return parse_pcl_tree(text.data(), text.size(), path);
  }
  return parse_pcl_tree(raw.data(), raw.size(), path);
}

/// Labels of one tree for pixel (u, v) of a depth image (mm), PCL semantics.
inline std::uint8_t pcl_evaluate_tree(const PclTree& t, DepthViewMm depth, int u, int v) {
  const int d = depth(u, v);
  if (d == 0 || d == kPclBackgroundDepth) return kPclBackground;
  const float scale = 1000.f / float(d);
  const int w1 = depth.width() - 1, h1 = depth.height() - 1;
  const std::uint16_t* img = depth.data();
  const std::ptrdiff_t stride = depth.stride();
  auto read = [&](int du, int dv) {
    int x = u + detail::fast_floor(float(du) * scale);
    int y = v + detail::fast_floor(float(dv) * scale);
    x = x < 0 ? 0 : (x > w1 ? w1 : x);
    y = y < 0 ? 0 : (y > h1 ? h1 : y);
    return int(img[std::ptrdiff_t(y) * stride + x]);
  };
  const PclNode* nodes = t.nodes.data();
  std::size_t nid = 0;
  for (int k = 0; k < t.depth; ++k) {
    const PclNode& n = nodes[nid];
    const int delta = read(n.du1, n.dv1) - read(n.du2, n.dv2);
    nid = 2 * nid + 1 + std::size_t(delta > int(n.thresh));
  }
  return t.leaves[nid - t.nodes.size()];
}

/// Labels of tree `t` for n pixels `pix[i]` (offsets v * width + u) of a
/// depth image without background or missing depth, PCL semantics; the
/// pixels are traversed in interleaved groups of 16 so that the cache misses
/// of the deep levels overlap.
inline void pcl_evaluate_tree_batch(const PclTree& t, DepthViewMm depth, const std::uint32_t* pix, std::size_t n, std::uint8_t* out,
                                    std::size_t out_stride) {
  constexpr std::size_t B = 16;
  const int W = depth.width(), w1 = depth.width() - 1, h1 = depth.height() - 1;
  const std::uint16_t* img = depth.data();
  const std::ptrdiff_t stride = depth.stride();
  const PclNode* nodes = t.nodes.data();
  // floor without the range clamp of detail::fast_floor: |offset * scale| <
  // 2^25 for any depth >= 1 mm, and results below -2^15 are clamped to 0 anyway.
  const auto off = [](float x) { return int(x + 32768.f) - 32768; };
  for (std::size_t base = 0; base < n; base += B) {
    const std::size_t m = std::min(B, n - base);
    int u[B], v[B];
    float scale[B];
    std::uint32_t nid[B];
    for (std::size_t b = 0; b < m; ++b) {
      u[b] = int(pix[base + b] % std::uint32_t(W));
      v[b] = int(pix[base + b] / std::uint32_t(W));
      scale[b] = 1000.f / float(img[std::ptrdiff_t(v[b]) * stride + u[b]]);
      nid[b] = 0;
    }
    for (int k = 0; k < t.depth; ++k)
      for (std::size_t b = 0; b < m; ++b) {
        const PclNode& nd = nodes[nid[b]];
        const int x1 = std::clamp(u[b] + off(float(nd.du1) * scale[b]), 0, w1);
        const int y1 = std::clamp(v[b] + off(float(nd.dv1) * scale[b]), 0, h1);
        const int x2 = std::clamp(u[b] + off(float(nd.du2) * scale[b]), 0, w1);
        const int y2 = std::clamp(v[b] + off(float(nd.dv2) * scale[b]), 0, h1);
        const int delta = int(img[std::ptrdiff_t(y1) * stride + x1]) - int(img[std::ptrdiff_t(y2) * stride + x2]);
        nid[b] = 2 * nid[b] + 1 + std::uint32_t(delta > int(nd.thresh));
      }
    for (std::size_t b = 0; b < m; ++b) out[(base + b) * out_stride] = t.leaves[nid[b] - t.nodes.size()];
  }
}

/// The three (up to four) PCL trees as one classifier.
class PclPeopleForest {
 public:
  PclPeopleForest() = default;
  explicit PclPeopleForest(std::vector<PclTree> trees) : trees_(std::move(trees)) {
    if (trees_.empty() || trees_.size() > 4) throw ConfigError("trees", "1 to 4 PCL trees (PCL merges at most 4)");
  }
  /// Reads tree files, e.g. forest1_tree_20.txt.bz2 ... forest3_tree_20.txt.bz2.
  static PclPeopleForest load(const std::vector<std::filesystem::path>& files) {
    std::vector<PclTree> trees;
    for (const auto& f : files) trees.push_back(read_pcl_tree(f));
    return PclPeopleForest(std::move(trees));
  }
  [[nodiscard]] const std::vector<PclTree>& trees() const noexcept { return trees_; }

  /// Labels every pixel of a depth image (mm; 0 = none, 65535 = background):
  /// per-tree labels, then PCL's merge. Output labels are 0..31 (29 = background).
  [[nodiscard]] LabelImage label(DepthViewMm depth) const {
    const int W = depth.width(), H = depth.height();
    const std::size_t nt = trees_.size();
    std::vector<std::uint8_t> multi(std::size_t(W) * std::size_t(H) * 4, kPclBackground);
    std::vector<std::uint32_t> fg;
    for (int v = 0; v < H; ++v)
      for (int u = 0; u < W; ++u) {
        const int d = depth(u, v);
        if (d != 0 && d != kPclBackgroundDepth) fg.push_back(std::uint32_t(v * W + u));
      }
    // Tree by tree: one tree's hot upper levels stay in cache for all pixels.
    std::vector<std::uint8_t> lab(fg.size());
    for (std::size_t t = 0; t < nt; ++t) {
      pcl_evaluate_tree_batch(trees_[t], depth, fg.data(), fg.size(), lab.data(), 1);
      for (std::size_t i = 0; i < fg.size(); ++i) multi[std::size_t(fg[i]) * 4 + t] = lab[i];
    }
    LabelImage out(W, H, kPclBackground);
    for (int v = 0; v < H; ++v)
      for (int u = 0; u < W; ++u) {
        const int d = depth(u, v);
        if (d == 0 || d == kPclBackgroundDepth) continue;
        int bins[kPclNumLabels] = {};
        const std::uint8_t* px = &multi[(std::size_t(v) * W + u) * 4];
        for (std::size_t t = 0; t < nt; ++t) ++bins[px[t]];
        int best = 0, best_n = bins[0];
        bool tie = false;
        for (int l = 1; l < kPclNumLabels; ++l) {
          if (bins[l] == best_n) tie = true;
          if (bins[l] > best_n) best = l, best_n = bins[l], tie = false;
        }
        if (tie) {
          for (int j = -1; j <= 1; ++j)
            for (int i = -1; i <= 1; ++i) {
              const int x = std::clamp(u + i, 0, W - 1), y = std::clamp(v + j, 0, H - 1);
              if (std::abs(int(depth(x, y)) - d) >= 50) continue;
              const std::uint8_t* q = &multi[(std::size_t(y) * W + x) * 4];
              for (std::size_t t = 0; t < nt; ++t) ++bins[q[t]];
            }
          best = int(std::max_element(bins, bins + kPclNumLabels) - bins);
        }
        out(u, v) = std::uint8_t(best);
      }
    return out;
  }

 private:
  std::vector<PclTree> trees_;
};

/// A palette for PCL's labels: 25 distinct part colours (left parts cool,
/// right parts warm, face in yellows), grey for labels 25..31, black for the
/// background label 29.
inline std::array<Rgb8, kPclNumLabels> pcl_label_palette() {
  std::array<Rgb8, kPclNumLabels> p{};
  const Rgb8 parts[kPclNumParts] = {
      {0, 60, 160},   {0, 100, 220},  {0, 150, 255},  {80, 190, 255},   // Lfoot Lleg Lknee Lthigh
      {160, 30, 0},   {220, 60, 0},   {255, 110, 0},  {255, 160, 80},   // Rfoot Rleg Rknee Rthigh
      {200, 0, 120},  {90, 0, 200},   {255, 255, 255},                  // Rhips Lhips Neck
      {255, 0, 0},    {200, 0, 60},   {255, 90, 120}, {140, 0, 0},      // Rarm Relbow Rforearm Rhand
      {0, 200, 80},   {0, 140, 60},   {100, 255, 140},{0, 90, 30},      // Larm Lelbow Lforearm Lhand
      {255, 230, 0},  {230, 190, 0},  {255, 250, 140},{190, 150, 0},    // FaceLB FaceRB FaceLT FaceRT
      {255, 120, 200},{140, 110, 255}};                                 // Rchest Lchest
  for (int l = 0; l < kPclNumLabels; ++l) p[l] = l < kPclNumParts ? parts[l] : Rgb8{110, 110, 110};
  p[kPclBackground] = {0, 0, 0};
  return p;
}

/// Colours a PCL label image with `pcl_label_palette` (write it with io::write_image).
inline ColorImage colorize_pcl_labels(ImageView<const std::uint8_t> labels) {
  const auto pal = pcl_label_palette();
  ColorImage out(labels.width(), labels.height());
  for (int v = 0; v < labels.height(); ++v)
    for (int u = 0; u < labels.width(); ++u) out(u, v) = pal[labels(u, v) & 31];
  return out;
}

}  // namespace hamon::forest
