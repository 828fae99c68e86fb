#pragma once
/// \file
/// Training of a randomized decision forest (seed 3.5, 5.2.1; Shotton et al.
/// 2011): at every node, `num_features` random candidate features from the
/// feature family, each with `num_thresholds` candidate thresholds drawn from
/// the node's own responses, scored by the objective's gain; the best split
/// wins, or the node becomes a leaf (depth limit, too few samples, no gain).
///
/// Trees grow level by level. Every node draws its candidates from its own
/// generator, seeded from the tree seed and the node's path, and ties are
/// broken by candidate order, so a seed gives the same forest whatever the
/// thread count. Work is spread over `threads` std::threads: large nodes
/// evaluate their candidates in parallel, the many small nodes of deep levels
/// are processed in parallel with each other.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <exception>
#include <limits>
#include <mutex>
#include <numeric>
#include <string>
#include <thread>
#include <vector>

#include "hamon/core/error.hpp"
#include "hamon/core/progress.hpp"
#include "hamon/core/random.hpp"
#include "hamon/forest/forest.hpp"
#include "hamon/forest/objectives.hpp"

namespace hamon::forest {

/// How samples are presented to the trainer: `size()` and `query(i)`, the
/// feature family's query for sample i (a pixel of an image, a feature row).
template <class S, class F>
concept SampleSet = requires(const S& s, std::size_t i) {
  { s.size() } -> std::convertible_to<std::size_t>;
  { s.query(i) } -> std::convertible_to<typename F::Query>;
};

/// Training options (validated once by `validate`).
struct TrainOptions {
  int num_trees = 3;                    ///< seed 5.2.1: 3 trees
  int max_depth = 20;                   ///< seed 5.2.1: depth 20 (root is depth 0)
  std::size_t min_samples_split = 10;   ///< nodes with fewer samples become leaves
  std::size_t min_samples_leaf = 1;     ///< no split may leave a side with fewer samples
  int num_features = 100;               ///< candidate features per node
  int num_thresholds = 20;              ///< candidate thresholds per candidate feature
  double min_gain = 1e-9;               ///< a split must reduce the cost by more than this
  double sample_fraction = 1.0;         ///< share of the samples each tree sees (without replacement)
  std::uint64_t seed = 1;               ///< the same seed gives the same forest
  int threads = 0;                      ///< 0 = all hardware threads
  std::size_t parallel_node_size = 2048;///< nodes at least this large evaluate candidates in parallel

  void validate() const {
    if (num_trees < 1) throw ConfigError("num_trees", ">= 1");
    if (max_depth < 0 || max_depth > 60) throw ConfigError("max_depth", "0..60");
    if (min_samples_split < 2) throw ConfigError("min_samples_split", ">= 2");
    if (min_samples_leaf < 1) throw ConfigError("min_samples_leaf", ">= 1");
    if (num_features < 1) throw ConfigError("num_features", ">= 1");
    if (num_thresholds < 1) throw ConfigError("num_thresholds", ">= 1");
    if (!(sample_fraction > 0 && sample_fraction <= 1)) throw ConfigError("sample_fraction", "in (0, 1]");
    if (threads < 0) throw ConfigError("threads", ">= 0 (0 = all hardware threads)");
  }
};

namespace detail {

inline std::uint64_t splitmix(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}
inline std::uint64_t mix_seed(std::uint64_t a, std::uint64_t b) { return splitmix(a ^ splitmix(b + 0x632BE59BD9B4E019ull)); }

/// Runs fn(i, worker) for i in [0, n) on `threads` workers; rethrows the first exception.
template <class Fn>
void parallel_for(std::size_t n, int threads, Fn&& fn) {
  if (threads <= 1 || n <= 1) {
    for (std::size_t i = 0; i < n; ++i) fn(i, 0);
    return;
  }
  const int workers = int(std::min<std::size_t>(std::size_t(threads), n));
  std::atomic<std::size_t> next{0};
  std::exception_ptr error;
  std::mutex error_mutex;
  auto work = [&](int w) {
    try {
      for (std::size_t i; (i = next.fetch_add(1)) < n;) fn(i, w);
    } catch (...) {
      std::lock_guard lock(error_mutex);
      if (!error) error = std::current_exception();
      next = n;
    }
  };
  std::vector<std::thread> pool;
  for (int w = 1; w < workers; ++w) pool.emplace_back(work, w);
  work(0);
  for (auto& t : pool) t.join();
  if (error) std::rethrow_exception(error);
}

template <class Params>
struct Candidate {
  double gain = -std::numeric_limits<double>::infinity();
  Params params{};
  float threshold = 0.f;
};

struct Scratch {
  std::vector<float> responses;
  std::vector<float> thresholds;
  std::vector<double> hist, left, right;
  std::vector<std::uint32_t> tmp;
  std::vector<std::size_t> bin_count;
};

}  // namespace detail

/// Trains a forest. `samples` yields the feature family's queries, the
/// objective knows the samples' targets (by the same index). Reports
/// progress as samples settled in leaves over all trees.
template <FeatureFamily F, class S, SplitObjective O>
  requires SampleSet<S, F>
Forest<F> train_forest(const F& feature, const S& samples, const O& objective, const TrainOptions& opt,
                       const Progress& progress = {}) {
  using Params = typename F::Params;
  opt.validate();
  const std::size_t n = samples.size();
  if (n == 0) throw InputError("train_forest: no training samples");
  if (n > 0xffffffffull) throw InputError("train_forest: more than 2^32 samples");
  const int threads = opt.threads > 0 ? opt.threads : int(std::max(1u, std::thread::hardware_concurrency()));
  const int sd = objective.stat_dim();
  const int ld = objective.leaf_dim();
  const std::size_t per_tree = std::max<std::size_t>(1, std::size_t(std::llround(opt.sample_fraction * double(n))));
  const std::size_t total_work = per_tree * std::size_t(opt.num_trees);
  std::size_t settled = 0;

  std::vector<detail::Scratch> scratch(static_cast<std::size_t>(threads));
  std::vector<Tree<Params>> trees(std::size_t(opt.num_trees));

  for (int t = 0; t < opt.num_trees; ++t) {
    const std::string stage = "forest tree " + std::to_string(t + 1) + "/" + std::to_string(opt.num_trees);
    const std::uint64_t tree_seed = detail::mix_seed(opt.seed, std::uint64_t(t) + 1);
    std::vector<std::uint32_t> idx(n);
    std::iota(idx.begin(), idx.end(), 0u);
    if (per_tree < n) {
      Rng rng(tree_seed);
      for (std::size_t i = 0; i < per_tree; ++i) std::swap(idx[i], idx[std::size_t(rng.uniform_int(std::int64_t(i), std::int64_t(n - 1)))]);
      idx.resize(per_tree);
      std::sort(idx.begin(), idx.end());  // memory order for the feature evaluations
    }

    struct Pending {
      std::size_t begin, end;
      int depth;
      std::uint64_t seed;
      std::int32_t node;
    };
    struct Decision {
      bool split = false;
      detail::Candidate<Params> best;
      std::size_t mid = 0;
      std::vector<double> stats;
    };

    auto& tree = trees[std::size_t(t)];
    tree.nodes.emplace_back();
    std::vector<Pending> level{{0, idx.size(), 0, tree_seed, 0}};

    // Decides one node: its best split (partitioning its index range) or a leaf.
    auto decide = [&](const Pending& p, int inner_threads, int outer_worker) {
      Decision d;
      d.stats.assign(std::size_t(sd), 0.0);
      for (std::size_t j = p.begin; j < p.end; ++j) objective.add(d.stats.data(), idx[j]);
      const std::size_t cnt = p.end - p.begin;
      const double parent_cost = objective.cost(d.stats.data());
      if (p.depth >= opt.max_depth || cnt < opt.min_samples_split || cnt < 2 * opt.min_samples_leaf || parent_cost <= 0)
        return d;
      std::vector<detail::Candidate<Params>> cands(std::size_t(opt.num_features));
      auto eval = [&](std::size_t c, int worker) {
        auto& s = scratch[std::size_t(inner_threads > 1 ? worker : outer_worker)];
        Rng rng(detail::mix_seed(p.seed, c));
        const Params params = feature.sample(rng);
        s.responses.resize(cnt);
        for (std::size_t j = 0; j < cnt; ++j) s.responses[j] = float(feature.response(params, samples.query(idx[p.begin + j])));
        s.thresholds.resize(std::size_t(opt.num_thresholds));
        for (auto& th : s.thresholds) th = s.responses[std::size_t(rng.uniform_int(0, std::int64_t(cnt) - 1))];
        std::sort(s.thresholds.begin(), s.thresholds.end());
        s.thresholds.erase(std::unique(s.thresholds.begin(), s.thresholds.end()), s.thresholds.end());
        const std::size_t nt = s.thresholds.size();
        s.hist.assign((nt + 1) * std::size_t(sd), 0.0);
        s.bin_count.assign(nt + 1, 0);
        for (std::size_t j = 0; j < cnt; ++j) {
          // bin b = number of thresholds below the response: the sample goes
          // right of thresholds 0..b-1 and left of thresholds b..nt-1.
          const auto b = std::size_t(std::lower_bound(s.thresholds.begin(), s.thresholds.end(), s.responses[j]) - s.thresholds.begin());
          objective.add(s.hist.data() + b * std::size_t(sd), idx[p.begin + j]);
          ++s.bin_count[b];
        }
        s.left.assign(std::size_t(sd), 0.0);
        s.right.resize(std::size_t(sd));
        auto& best = cands[c];
        std::size_t nleft = 0;
        for (std::size_t k = 0; k < nt; ++k) {
          const double* h = s.hist.data() + k * std::size_t(sd);
          for (int q = 0; q < sd; ++q) s.left[q] += h[q];
          nleft += s.bin_count[k];
          if (nleft < opt.min_samples_leaf || cnt - nleft < opt.min_samples_leaf) continue;
          for (int q = 0; q < sd; ++q) s.right[q] = d.stats[q] - s.left[q];
          const double gain = parent_cost - objective.cost(s.left.data()) - objective.cost(s.right.data());
          if (gain > best.gain) {
            best.gain = gain;
            best.params = params;
            best.threshold = s.thresholds[k];
          }
        }
      };
      detail::parallel_for(cands.size(), inner_threads, eval);
      for (const auto& c : cands)
        if (c.gain > d.best.gain) d.best = c;  // first best wins: deterministic
      if (!(d.best.gain > opt.min_gain)) return d;
      // Stable partition of the node's index range: left (response <= threshold) first.
      auto& s = scratch[std::size_t(outer_worker)];
      s.tmp.clear();
      std::size_t w = p.begin;
      for (std::size_t j = p.begin; j < p.end; ++j) {
        if (float(feature.response(d.best.params, samples.query(idx[j]))) > d.best.threshold)
          s.tmp.push_back(idx[j]);
        else
          idx[w++] = idx[j];
      }
      std::copy(s.tmp.begin(), s.tmp.end(), idx.begin() + std::ptrdiff_t(w));
      d.mid = w;
      d.split = w > p.begin && w < p.end;
      return d;
    };

    while (!level.empty()) {
      std::vector<Decision> dec(level.size());
      std::vector<std::size_t> big, small;
      for (std::size_t k = 0; k < level.size(); ++k)
        (level[k].end - level[k].begin >= opt.parallel_node_size ? big : small).push_back(k);
      for (auto k : big) dec[k] = decide(level[k], threads, 0);
      detail::parallel_for(small.size(), threads, [&](std::size_t i, int worker) { dec[small[i]] = decide(level[small[i]], 1, worker); });

      std::vector<Pending> next;
      for (std::size_t k = 0; k < level.size(); ++k) {
        const auto& p = level[k];
        auto& d = dec[k];
        auto& node = tree.nodes[std::size_t(p.node)];
        if (!d.split) {
          const auto leaf = std::int32_t(tree.leaves.size() / std::size_t(ld));
          tree.leaves.resize(tree.leaves.size() + std::size_t(ld));
          objective.make_leaf(d.stats.data(), tree.leaves.data() + std::size_t(leaf) * std::size_t(ld));
          node.child = -leaf - 1;
          tree.depth = std::max(tree.depth, p.depth);
          settled += p.end - p.begin;
          continue;
        }
        const auto child = std::int32_t(tree.nodes.size());
        node.params = d.best.params;
        node.threshold = d.best.threshold;
        node.child = child;
        tree.nodes.emplace_back();
        tree.nodes.emplace_back();
        next.push_back({p.begin, d.mid, p.depth + 1, detail::mix_seed(p.seed, 1), child});
        next.push_back({d.mid, p.end, p.depth + 1, detail::mix_seed(p.seed, 2), child + 1});
      }
      report(progress, settled, total_work, stage);
      level = std::move(next);
    }
  }
  report(progress, total_work, total_work, "forest trained");
  return Forest<F>(feature, ld, std::move(trees));
}

}  // namespace hamon::forest
