#pragma once
/// \file
/// Split objectives for `train_forest` (seed 3.5, 5.2.1). An objective turns
/// samples into additive statistics (a vector of `stat_dim()` doubles), scores
/// a set of samples by its total impurity `cost` (lower is purer; a split's
/// gain is cost(parent) - cost(left) - cost(right)), and turns a leaf's
/// statistics into the stored distribution of `leaf_dim()` floats.
///
///  - ClassHistogramObjective: Shannon information gain over class histograms
///    (Shotton's objective), optional per-class weights for unbalanced data.
///  - JointHistogramObjective: the same gain over a flat joint histogram of two
///    labels, e.g. body part x orientation bin (32 x 32 in seed 3.5), so a leaf
///    stores p(part, orientation) and callers marginalise as they need.
///  - RegressionObjective: variance reduction; leaves store the mean target.
#include <cmath>
#include <concepts>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "hamon/core/error.hpp"

namespace hamon::forest {

/// The compile-time contract of a split objective.
template <class O>
concept SplitObjective = requires(const O& o, double* stats, const double* cstats, std::size_t i, float* out) {
  { o.stat_dim() } -> std::convertible_to<int>;
  { o.leaf_dim() } -> std::convertible_to<int>;
  { o.add(stats, i) };
  { o.cost(cstats) } -> std::convertible_to<double>;
  { o.count(cstats) } -> std::convertible_to<double>;
  { o.make_leaf(cstats, out) };
};

namespace detail {
/// N log N - sum c log c: N times the Shannon entropy (nats) of the histogram.
inline double entropy_cost(const double* h, int n) {
  double total = 0, s = 0;
  for (int k = 0; k < n; ++k)
    if (h[k] > 0) {
      total += h[k];
      s += h[k] * std::log(h[k]);
    }
  return total > 0 ? total * std::log(total) - s : 0.0;
}
}  // namespace detail

/// Information gain over class histograms. `labels[i]` in [0, num_classes).
/// The label span must outlive training.
class ClassHistogramObjective {
 public:
  ClassHistogramObjective(std::span<const std::uint16_t> labels, int num_classes, std::vector<double> class_weights = {})
      : labels_(labels), num_classes_(num_classes), weights_(std::move(class_weights)) {
    if (num_classes_ < 2) throw ConfigError("num_classes", "at least 2");
    if (!weights_.empty() && int(weights_.size()) != num_classes_)
      throw ConfigError("class_weights", std::to_string(num_classes_) + " weights (one per class) or none");
    for (double w : weights_)
      if (!(w > 0)) throw ConfigError("class_weights", "positive weights");
    for (auto l : labels_)
      if (l >= num_classes_) throw ConfigError("labels", "values below num_classes = " + std::to_string(num_classes_));
    if (weights_.empty()) weights_.assign(std::size_t(num_classes_), 1.0);
  }
  /// Weights inversely proportional to class frequency (classes absent get 1).
  static std::vector<double> balanced_weights(std::span<const std::uint16_t> labels, int num_classes) {
    std::vector<double> n(std::size_t(num_classes), 0.0), w(std::size_t(num_classes), 1.0);
    for (auto l : labels) n[l] += 1;
    for (int k = 0; k < num_classes; ++k)
      if (n[k] > 0) w[k] = double(labels.size()) / (num_classes * n[k]);
    return w;
  }
  [[nodiscard]] int stat_dim() const { return num_classes_; }
  [[nodiscard]] int leaf_dim() const { return num_classes_; }
  void add(double* stats, std::size_t i) const { stats[labels_[i]] += weights_[labels_[i]]; }
  [[nodiscard]] double cost(const double* stats) const { return detail::entropy_cost(stats, num_classes_); }
  [[nodiscard]] double count(const double* stats) const {
    double n = 0;
    for (int k = 0; k < num_classes_; ++k) n += stats[k];
    return n;
  }
  /// Leaves store class probabilities (the weighted histogram, normalised).
  void make_leaf(const double* stats, float* out) const {
    const double n = count(stats);
    for (int k = 0; k < num_classes_; ++k) out[k] = n > 0 ? float(stats[k] / n) : 1.f / float(num_classes_);
  }

 private:
  std::span<const std::uint16_t> labels_;
  int num_classes_;
  std::vector<double> weights_;
};

/// Information gain over the joint histogram of two labels (seed 3.5: body
/// part x orientation bin). Leaf layout: `out[a * num_b + b]` = p(a, b).
class JointHistogramObjective {
 public:
  JointHistogramObjective(std::span<const std::uint16_t> labels_a, int num_a, std::span<const std::uint16_t> labels_b,
                          int num_b)
      : a_(labels_a), b_(labels_b), na_(num_a), nb_(num_b) {
    if (na_ < 1 || nb_ < 1 || na_ * nb_ < 2) throw ConfigError("num_a, num_b", "a joint histogram with at least 2 bins");
    if (a_.size() != b_.size()) throw ConfigError("labels_b", "as many labels as labels_a");
    for (std::size_t i = 0; i < a_.size(); ++i)
      if (a_[i] >= na_ || b_[i] >= nb_) throw ConfigError("labels", "a < num_a and b < num_b");
  }
  [[nodiscard]] int stat_dim() const { return na_ * nb_; }
  [[nodiscard]] int leaf_dim() const { return na_ * nb_; }
  [[nodiscard]] int num_a() const { return na_; }
  [[nodiscard]] int num_b() const { return nb_; }
  void add(double* stats, std::size_t i) const { stats[a_[i] * nb_ + b_[i]] += 1.0; }
  [[nodiscard]] double cost(const double* stats) const { return detail::entropy_cost(stats, na_ * nb_); }
  [[nodiscard]] double count(const double* stats) const {
    double n = 0;
    for (int k = 0; k < na_ * nb_; ++k) n += stats[k];
    return n;
  }
  void make_leaf(const double* stats, float* out) const {
    const double n = count(stats);
    for (int k = 0; k < na_ * nb_; ++k) out[k] = n > 0 ? float(stats[k] / n) : 1.f / float(na_ * nb_);
  }
  /// p(b) from a joint leaf distribution, summing only over the `a` values in
  /// `use_a` (seed 3.5: orientation marginalised over torso parts only).
  [[nodiscard]] std::vector<float> marginal_b(const float* joint, std::span<const int> use_a) const {
    std::vector<float> m(std::size_t(nb_), 0.f);
    for (int a : use_a)
      for (int b = 0; b < nb_; ++b) m[b] += joint[a * nb_ + b];
    return m;
  }
  /// p(a) from a joint leaf distribution.
  [[nodiscard]] std::vector<float> marginal_a(const float* joint) const {
    std::vector<float> m(std::size_t(na_), 0.f);
    for (int a = 0; a < na_; ++a)
      for (int b = 0; b < nb_; ++b) m[a] += joint[a * nb_ + b];
    return m;
  }

 private:
  std::span<const std::uint16_t> a_, b_;
  int na_, nb_;
};

/// Variance reduction on vector targets: `targets` is row-major, `dim` floats
/// per sample; leaves store the mean target. The span must outlive training.
class RegressionObjective {
 public:
  RegressionObjective(std::span<const float> targets, int dim) : y_(targets), d_(dim) {
    if (d_ < 1) throw ConfigError("dim", "at least 1");
    if (y_.size() % std::size_t(d_) != 0) throw ConfigError("targets", "a multiple of dim values");
  }
  [[nodiscard]] int stat_dim() const { return 1 + 2 * d_; }
  [[nodiscard]] int leaf_dim() const { return d_; }
  void add(double* s, std::size_t i) const {
    s[0] += 1;
    const float* y = y_.data() + i * std::size_t(d_);
    for (int k = 0; k < d_; ++k) {
      s[1 + k] += y[k];
      s[1 + d_ + k] += double(y[k]) * y[k];
    }
  }
  /// Sum of squared deviations from the mean, over all target dimensions.
  [[nodiscard]] double cost(const double* s) const {
    if (s[0] <= 0) return 0;
    double c = 0;
    for (int k = 0; k < d_; ++k) c += s[1 + d_ + k] - s[1 + k] * s[1 + k] / s[0];
    return std::max(c, 0.0);
  }
  [[nodiscard]] double count(const double* s) const { return s[0]; }
  void make_leaf(const double* s, float* out) const {
    for (int k = 0; k < d_; ++k) out[k] = s[0] > 0 ? float(s[1 + k] / s[0]) : 0.f;
  }

 private:
  std::span<const float> y_;
  int d_;
};

}  // namespace hamon::forest
