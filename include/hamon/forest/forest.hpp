#pragma once
/// \file
/// A randomized decision forest (seed 3.5 and 5.2.1, after Shotton et al.)
/// templated on its split feature family. Trees are flat arrays of 16-byte
/// nodes in breadth-first order (a split node's children are adjacent), and
/// every leaf stores a distribution of `leaf_dim()` floats (class histogram,
/// joint part x orientation histogram or regression mean). Inference is a
/// tight loop over the node array with the feature family's `response`
/// inlined: no virtual call per pixel or per node.
///
/// A feature family `F` (see `FeatureFamily`) provides
///  - `F::Params`  : one candidate split feature (trivially copyable, stored in nodes),
///  - `F::Query`   : what a feature is evaluated on (a pixel of an image, a feature row),
///  - `F::Options` : its configuration (trivially copyable, saved with the forest),
///  - `F::kName`   : a name written into model files so a model is never read
///                   with the wrong family,
///  - `Params sample(Rng&) const` and `float response(const Params&, const Query&) const`.
#include <algorithm>
#include <concepts>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "hamon/core/assert.hpp"
#include "hamon/core/error.hpp"
#include "hamon/core/random.hpp"

namespace hamon::forest {

/// The compile-time contract of a split feature family.
template <class F>
concept FeatureFamily = requires(const F& f, const typename F::Params& p, const typename F::Query& q, Rng& rng) {
  typename F::Params;
  typename F::Query;
  typename F::Options;
  { F::kName } -> std::convertible_to<std::string_view>;
  { f.sample(rng) } -> std::same_as<typename F::Params>;
  { f.response(p, q) } -> std::convertible_to<float>;
  { f.options() } -> std::convertible_to<typename F::Options>;
} && std::is_trivially_copyable_v<typename F::Params> && std::is_trivially_copyable_v<typename F::Options>;

/// One tree node. `child >= 0`: a split, left child at `child`, right child
/// at `child + 1`, go right when `response > threshold`. `child < 0`: a leaf
/// whose distribution is number `-child - 1`.
template <class Params>
struct Node {
  Params params{};
  float threshold = 0.f;
  std::int32_t child = -1;
  [[nodiscard]] bool is_leaf() const noexcept { return child < 0; }
  [[nodiscard]] std::int32_t leaf_index() const noexcept { return -child - 1; }
};

/// One tree: nodes in breadth-first order (root at 0) and its leaf distributions.
template <class Params>
struct Tree {
  std::vector<Node<Params>> nodes;
  std::vector<float> leaves;  ///< leaf_dim floats per leaf
  int depth = 0;              ///< depth of the deepest leaf (root alone = 0)
  [[nodiscard]] std::size_t num_leaves(int leaf_dim) const { return leaves.size() / std::size_t(leaf_dim); }
};

namespace detail {
inline constexpr char kMagic[8] = {'H', 'A', 'M', 'O', 'N', 'R', 'F', '\n'};
inline constexpr std::uint32_t kVersion = 1;
inline constexpr char kEnd[4] = {'E', 'N', 'D', '!'};

class Reader {
 public:
  Reader(std::istream& in, const std::filesystem::path& path) : in_(in), path_(path) {}
  void bytes(void* dst, std::size_t n, const char* what) {
    in_.read(static_cast<char*>(dst), std::streamsize(n));
    if (std::size_t(in_.gcount()) != n) throw FileError(path_, std::string("truncated file while reading ") + what);
  }
  template <class T>
  T pod(const char* what) {
    T v{};
    bytes(&v, sizeof(T), what);
    return v;
  }
  [[noreturn]] void fail(const std::string& what) const { throw FileError(path_, what); }

 private:
  std::istream& in_;
  const std::filesystem::path& path_;
};

template <class T>
void write_pod(std::ostream& out, const T& v) {
  out.write(reinterpret_cast<const char*>(&v), sizeof(T));
}
}  // namespace detail

/// A trained forest bound to its feature family (whose options it carries).
template <FeatureFamily F>
class Forest {
 public:
  using Feature = F;
  using Params = typename F::Params;
  using Query = typename F::Query;
  using TreeT = Tree<Params>;

  Forest() = default;
  Forest(F feature, int leaf_dim, std::vector<TreeT> trees)
      : feature_(std::move(feature)), leaf_dim_(leaf_dim), trees_(std::move(trees)) {
    HAMON_ASSERT(leaf_dim_ > 0, "leaf_dim " << leaf_dim_ << " must be positive");
  }

  [[nodiscard]] const F& feature() const noexcept { return feature_; }
  [[nodiscard]] int leaf_dim() const noexcept { return leaf_dim_; }
  [[nodiscard]] std::size_t num_trees() const noexcept { return trees_.size(); }
  [[nodiscard]] const TreeT& tree(std::size_t t) const { return trees_.at(t); }
  [[nodiscard]] const std::vector<TreeT>& trees() const noexcept { return trees_; }
  /// Number of nodes of all trees (split and leaf).
  [[nodiscard]] std::size_t num_nodes() const {
    std::size_t n = 0;
    for (const auto& t : trees_) n += t.nodes.size();
    return n;
  }

  /// Index of the leaf of tree `t` that `q` reaches.
  [[nodiscard]] std::int32_t leaf_index(std::size_t t, const Query& q) const {
    const Node<Params>* nodes = trees_[t].nodes.data();
    std::int32_t i = 0;
    for (;;) {
      const Node<Params>& n = nodes[i];
      if (n.child < 0) return n.leaf_index();
      i = n.child + std::int32_t(feature_.response(n.params, q) > n.threshold);
    }
  }
  /// The leaf distribution (leaf_dim floats) of tree `t` for `q`.
  [[nodiscard]] const float* leaf(std::size_t t, const Query& q) const {
    return trees_[t].leaves.data() + std::size_t(leaf_index(t, q)) * std::size_t(leaf_dim_);
  }
  /// Leaf distributions of tree `t` for n queries `query_of(i)`, written to
  /// out[i]. Queries are traversed in interleaved groups of 16 so that the
  /// memory loads of deep, cache-missing levels of different queries overlap.
  template <class QueryOf>
  void leaves_batch(std::size_t t, std::size_t n, QueryOf&& query_of, const float** out) const {
    constexpr std::size_t B = 16;
    const Node<Params>* nodes = trees_[t].nodes.data();
    const float* leaves = trees_[t].leaves.data();
    for (std::size_t base = 0; base < n; base += B) {
      const std::size_t m = std::min(B, n - base);
      Query q[B];
      std::int32_t idx[B];
      for (std::size_t b = 0; b < m; ++b) {
        q[b] = query_of(base + b);
        idx[b] = 0;
      }
      for (bool active = true; active;) {
        active = false;
        for (std::size_t b = 0; b < m; ++b) {
          const Node<Params>& nd = nodes[idx[b]];
          if (nd.child < 0) continue;
          idx[b] = nd.child + std::int32_t(feature_.response(nd.params, q[b]) > nd.threshold);
          active = true;
        }
      }
      for (std::size_t b = 0; b < m; ++b) out[base + b] = leaves + std::size_t(nodes[idx[b]].leaf_index()) * std::size_t(leaf_dim_);
    }
  }
  /// The average of the trees' leaf distributions for `q`, written to `out` (leaf_dim floats).
  void predict(const Query& q, float* out) const {
    HAMON_ASSERT(!trees_.empty(), "predict on an empty forest");
    std::fill(out, out + leaf_dim_, 0.f);
    for (std::size_t t = 0; t < trees_.size(); ++t) {
      const float* l = leaf(t, q);
      for (int k = 0; k < leaf_dim_; ++k) out[k] += l[k];
    }
    const float w = 1.f / float(trees_.size());
    for (int k = 0; k < leaf_dim_; ++k) out[k] *= w;
  }
  [[nodiscard]] std::vector<float> predict(const Query& q) const {
    std::vector<float> out(static_cast<std::size_t>(leaf_dim_));
    predict(q, out.data());
    return out;
  }
  /// Argmax of the averaged distribution (the class of a classification forest).
  [[nodiscard]] int classify(const Query& q) const {
    float buf[256];
    std::vector<float> big;
    float* out = buf;
    if (leaf_dim_ > 256) {
      big.resize(std::size_t(leaf_dim_));
      out = big.data();
    }
    predict(q, out);
    return int(std::max_element(out, out + leaf_dim_) - out);
  }

  /// Writes the versioned binary model (native little-endian layout).
  void save(const std::filesystem::path& path) const {
    std::ofstream out(path, std::ios::binary);
    if (!out) throw FileError(path, "cannot open for writing");
    out.write(detail::kMagic, sizeof detail::kMagic);
    detail::write_pod(out, detail::kVersion);
    const std::string_view name = F::kName;
    detail::write_pod(out, std::uint32_t(name.size()));
    out.write(name.data(), std::streamsize(name.size()));
    const typename F::Options opt = feature_.options();
    detail::write_pod(out, std::uint32_t(sizeof opt));
    out.write(reinterpret_cast<const char*>(&opt), sizeof opt);
    detail::write_pod(out, std::uint32_t(sizeof(Params)));
    detail::write_pod(out, std::uint32_t(leaf_dim_));
    detail::write_pod(out, std::uint32_t(trees_.size()));
    for (const auto& t : trees_) {
      detail::write_pod(out, std::int32_t(t.depth));
      detail::write_pod(out, std::uint64_t(t.nodes.size()));
      for (const auto& n : t.nodes) {
        detail::write_pod(out, n.params);
        detail::write_pod(out, n.threshold);
        detail::write_pod(out, n.child);
      }
      detail::write_pod(out, std::uint64_t(t.leaves.size()));
      out.write(reinterpret_cast<const char*>(t.leaves.data()), std::streamsize(t.leaves.size() * sizeof(float)));
    }
    out.write(detail::kEnd, sizeof detail::kEnd);
    if (!out) throw FileError(path, "write failed");
  }

  /// Reads a model written by `save`. A missing, truncated, foreign,
  /// wrong-version, wrong-family or inconsistent file throws FileError.
  static Forest load(const std::filesystem::path& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw FileError(path, "cannot open forest model");
    detail::Reader r(in, path);
    char magic[sizeof detail::kMagic];
    r.bytes(magic, sizeof magic, "magic");
    if (std::memcmp(magic, detail::kMagic, sizeof magic) != 0) r.fail("not a hamon forest model (bad magic)");
    const auto version = r.pod<std::uint32_t>("version");
    if (version != detail::kVersion)
      r.fail("forest model version " + std::to_string(version) + ", expected " + std::to_string(detail::kVersion));
    const auto name_len = r.pod<std::uint32_t>("feature name length");
    if (name_len > 256) r.fail("corrupt feature name length");
    std::string name(name_len, '\0');
    r.bytes(name.data(), name_len, "feature name");
    if (name != F::kName) r.fail("model was trained with feature family '" + name + "', expected '" + std::string(F::kName) + "'");
    if (r.pod<std::uint32_t>("options size") != sizeof(typename F::Options)) r.fail("feature options size differs");
    typename F::Options opt{};
    r.bytes(&opt, sizeof opt, "feature options");
    if (r.pod<std::uint32_t>("params size") != sizeof(Params)) r.fail("feature params size differs");
    const auto leaf_dim = r.pod<std::uint32_t>("leaf dim");
    if (leaf_dim == 0 || leaf_dim > (1u << 24)) r.fail("corrupt leaf dimension " + std::to_string(leaf_dim));
    const auto ntrees = r.pod<std::uint32_t>("tree count");
    if (ntrees > 4096) r.fail("corrupt tree count " + std::to_string(ntrees));
    const auto file_size = std::filesystem::file_size(path);
    std::vector<TreeT> trees(ntrees);
    for (auto& t : trees) {
      t.depth = r.pod<std::int32_t>("tree depth");
      const auto nn = r.pod<std::uint64_t>("node count");
      if (nn == 0 || nn > file_size / (sizeof(Params) + 8) || nn > 0x7fffffffull) r.fail("corrupt node count");
      t.nodes.resize(nn);
      for (auto& n : t.nodes) {
        n.params = r.pod<Params>("node");
        n.threshold = r.pod<float>("node");
        n.child = r.pod<std::int32_t>("node");
      }
      const auto nl = r.pod<std::uint64_t>("leaf value count");
      if (nl % leaf_dim != 0 || nl > file_size / sizeof(float)) r.fail("corrupt leaf value count");
      t.leaves.resize(nl);
      r.bytes(t.leaves.data(), nl * sizeof(float), "leaves");
      const std::int64_t nleaves = std::int64_t(nl / leaf_dim);
      for (std::size_t i = 0; i < t.nodes.size(); ++i) {
        const auto& n = t.nodes[i];
        // Children strictly after their parent: no cycles, every path ends in a leaf.
        if (n.child >= 0 && (std::size_t(n.child) <= i || std::size_t(n.child) + 1 >= t.nodes.size()))
          r.fail("corrupt tree: node " + std::to_string(i) + " has child index " + std::to_string(n.child));
        if (n.child < 0 && n.leaf_index() >= nleaves)
          r.fail("corrupt tree: node " + std::to_string(i) + " refers to missing leaf " + std::to_string(n.leaf_index()));
      }
    }
    char end[sizeof detail::kEnd];
    r.bytes(end, sizeof end, "end marker");
    if (std::memcmp(end, detail::kEnd, sizeof end) != 0) r.fail("corrupt end marker");
    return Forest(F(opt), int(leaf_dim), std::move(trees));
  }

 private:
  F feature_{};
  int leaf_dim_ = 1;
  std::vector<TreeT> trees_;
};

}  // namespace hamon::forest
