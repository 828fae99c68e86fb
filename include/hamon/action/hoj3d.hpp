#pragma once
/// \file
/// HOJ3D (Xia, Chen, Aggarwal, CVPRW 2012; the seed's alternative, section
/// 6.2): per frame a histogram of the 3D joint locations in 84 spherical bins
/// (12 azimuth x 7 inclination) about the hip centre, oriented by the hips,
/// with Gaussian-weighted votes; LDA to (classes - 1) dimensions; vector
/// quantisation by k-means into posture words; one discrete HMM per class
/// trained by Baum-Welch (scaled forward-backward); the class of highest
/// likelihood wins.
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <span>
#include <string>
#include <vector>

#include "hamon/action/joint_sequence.hpp"
#include "hamon/action/nbnn.hpp"
#include "hamon/core/error.hpp"
#include "hamon/core/random.hpp"

namespace hamon::action {

/// Options of HOJ3D + HMM. Angles are degrees.
struct Hoj3dOptions {
  JointLayout layout = JointLayout::msr20();
  /// Voting joints; empty = all but the hip centre and the hips (they define the frame).
  std::vector<int> joints;
  double vote_sigma_deg = 15.0;  ///< Gaussian spread of a joint's vote across neighbouring bins
  int lda_dims = 0;              ///< 0 = classes - 1
  int clusters = 80;             ///< k-means posture words
  int kmeans_iterations = 40;
  int states = 6;                ///< HMM states per class
  int hmm_iterations = 25;       ///< Baum-Welch iterations
  double emission_floor = 1e-3;  ///< minimum emission probability (unseen words)
  std::uint64_t seed = 1;        ///< k-means and HMM initialisation

  void validate(int joints_in) const {
    if (layout.joints != joints_in) throw ConfigError("Hoj3dOptions.layout", "a layout with " + std::to_string(joints_in) + " joints");
    if (layout.hip_centre < 0 || layout.left_hip < 0 || layout.right_hip < 0)
      throw ConfigError("Hoj3dOptions.layout", "hip centre, left and right hip indices");
    for (int j : joints)
      if (j < 0 || j >= joints_in) throw ConfigError("Hoj3dOptions.joints", "indices in range");
    if (!(vote_sigma_deg > 0)) throw ConfigError("Hoj3dOptions.vote_sigma_deg", "a positive angle in degrees");
    if (clusters < 2) throw ConfigError("Hoj3dOptions.clusters", "at least 2");
    if (states < 1) throw ConfigError("Hoj3dOptions.states", "at least 1");
    if (hmm_iterations < 0 || kmeans_iterations < 1) throw ConfigError("Hoj3dOptions.*_iterations", "non-negative counts");
    if (!(emission_floor > 0 && emission_floor < 1)) throw ConfigError("Hoj3dOptions.emission_floor", "in (0, 1)");
  }
};

inline constexpr int kHoj3dBins = 84;

/// HOJ3D histograms (frames x 84, rows sum to 1) of a repaired sequence.
[[nodiscard]] inline Eigen::MatrixXd hoj3d_histograms(const JointSequence& s, const Hoj3dOptions& opt) {
  std::vector<int> voters = opt.joints;
  if (voters.empty())
    for (int j = 0; j < s.joints; ++j)
      if (j != opt.layout.hip_centre && j != opt.layout.left_hip && j != opt.layout.right_hip) voters.push_back(j);
  // Inclination bin edges (degrees from up): 15-degree caps, five 30-degree bands.
  static constexpr double edges[8] = {0, 15, 45, 75, 105, 135, 165, 180};
  const double sig = opt.vote_sigma_deg;
  auto cdf = [sig](double x) { return 0.5 * std::erfc(-x / (sig * std::numbers::sqrt2)); };
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(s.frames(), kHoj3dBins);
  const Eigen::Vector3f up = opt.layout.up.normalized();
  for (Eigen::Index t = 0; t < s.frames(); ++t) {
    const Eigen::Vector3f o = s.point(t, opt.layout.hip_centre);
    Eigen::Vector3f x = s.point(t, opt.layout.right_hip) - s.point(t, opt.layout.left_hip);
    x -= up * up.dot(x);
    if (x.norm() < 1e-6) x = Eigen::Vector3f::UnitX() - up * up.x();
    x.normalize();
    const Eigen::Vector3f z = x.cross(up);
    for (int j : voters) {
      const Eigen::Vector3f v = s.point(t, j) - o;
      if (v.norm() < 1e-6) continue;
      const double az = std::atan2(double(v.dot(z)), double(v.dot(x))) * 180.0 / std::numbers::pi;  // (-180, 180]
      const double inc = std::acos(std::clamp(double(v.normalized().dot(up)), -1.0, 1.0)) * 180.0 / std::numbers::pi;
      // Inclination weights over the 7 bands; azimuth weights over the 12 sectors (circular).
      double wi[7], wa[12];
      for (int b = 0; b < 7; ++b) wi[b] = cdf(edges[b + 1] - inc) - cdf(edges[b] - inc);
      wi[0] += cdf(-inc);           // mass beyond the pole folds back
      wi[6] += 1 - cdf(180 - inc);
      for (int b = 0; b < 12; ++b) {
        double lo = -180 + 30.0 * b - az, hi = lo + 30;
        lo = std::remainder(lo, 360.0);
        hi = lo + 30;
        wa[b] = cdf(hi) - cdf(lo);
      }
      for (int bi = 0; bi < 7; ++bi)
        for (int ba = 0; ba < 12; ++ba) H(t, bi * 12 + ba) += wi[bi] * wa[ba];
    }
    const double sum = H.row(t).sum();
    if (sum > 0) H.row(t) /= sum;
  }
  return H;
}

/// Fisher LDA: projection (dims x d) maximising between- over within-class scatter.
[[nodiscard]] inline Eigen::MatrixXd fit_lda(const Eigen::MatrixXd& X, const std::vector<int>& y, int classes, int dims,
                                             double ridge = 1e-4) {
  const Eigen::Index d = X.cols();
  const Eigen::RowVectorXd mean = X.colwise().mean();
  Eigen::MatrixXd Sw = Eigen::MatrixXd::Zero(d, d), Sb = Eigen::MatrixXd::Zero(d, d);
  for (int c = 0; c < classes; ++c) {
    std::vector<Eigen::Index> rows;
    for (Eigen::Index i = 0; i < X.rows(); ++i)
      if (y[std::size_t(i)] == c) rows.push_back(i);
    if (rows.empty()) continue;
    Eigen::MatrixXd Xc(Eigen::Index(rows.size()), d);
    for (std::size_t i = 0; i < rows.size(); ++i) Xc.row(Eigen::Index(i)) = X.row(rows[i]);
    const Eigen::RowVectorXd mc = Xc.colwise().mean();
    const Eigen::MatrixXd C = Xc.rowwise() - mc;
    Sw += C.transpose() * C;
    Sb += double(rows.size()) * (mc - mean).transpose() * (mc - mean);
  }
  Sw /= double(X.rows());
  Sb /= double(X.rows());
  Sw += ridge * (Sw.trace() / double(d) + 1e-12) * Eigen::MatrixXd::Identity(d, d);
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> es(Sb, Sw);
  Eigen::MatrixXd W(dims, d);
  for (int i = 0; i < dims; ++i) W.row(i) = es.eigenvectors().col(d - 1 - i).transpose();
  return W;
}

/// k-means (k-means++ seeding, Lloyd iterations), seeded. Returns k x d centres.
[[nodiscard]] inline Eigen::MatrixXd kmeans(const Eigen::MatrixXd& X, int k, int iterations, std::uint64_t seed) {
  HAMON_ASSERT(X.rows() >= 1 && k >= 1, "k-means needs points and clusters");
  k = int(std::min<Eigen::Index>(k, X.rows()));
  Rng rng(seed);
  Eigen::MatrixXd C(k, X.cols());
  C.row(0) = X.row(rng.uniform_int(0, X.rows() - 1));
  Eigen::VectorXd d2 = (X.rowwise() - C.row(0)).rowwise().squaredNorm();
  for (int c = 1; c < k; ++c) {
    const double total = d2.sum();
    Eigen::Index pick = 0;
    if (total <= 0) pick = rng.uniform_int(0, X.rows() - 1);
    else {
      double r = rng.uniform() * total;
      while (pick < X.rows() - 1 && (r -= d2(pick)) > 0) ++pick;
    }
    C.row(c) = X.row(pick);
    d2 = d2.cwiseMin((X.rowwise() - C.row(c)).rowwise().squaredNorm());
  }
  std::vector<int> assign(std::size_t(X.rows()), -1);
  for (int it = 0; it < iterations; ++it) {
    bool changed = false;
    for (Eigen::Index i = 0; i < X.rows(); ++i) {
      Eigen::Index best;
      (C.rowwise() - X.row(i)).rowwise().squaredNorm().minCoeff(&best);
      if (assign[std::size_t(i)] != int(best)) { assign[std::size_t(i)] = int(best); changed = true; }
    }
    if (!changed) break;
    Eigen::MatrixXd S = Eigen::MatrixXd::Zero(k, X.cols());
    Eigen::VectorXd n = Eigen::VectorXd::Zero(k);
    for (Eigen::Index i = 0; i < X.rows(); ++i) { S.row(assign[std::size_t(i)]) += X.row(i); n(assign[std::size_t(i)]) += 1; }
    for (int c = 0; c < k; ++c)
      if (n(c) > 0) C.row(c) = S.row(c) / n(c);
  }
  return C;
}

/// A discrete HMM (states x symbols) trained by Baum-Welch with scaling.
class DiscreteHmm {
 public:
  DiscreteHmm() = default;

  /// Trains on symbol strings (values in [0, symbols)); empty strings are ignored.
  static DiscreteHmm fit(const std::vector<std::vector<int>>& seqs, int states, int symbols, int iterations,
                         double floor, std::uint64_t seed) {
    DiscreteHmm h;
    Rng rng(seed);
    h.pi_ = Eigen::VectorXd::Constant(states, 1.0 / states);
    h.A_.resize(states, states);
    h.B_.resize(states, symbols);
    // Left-to-right start (time flows through the states), jittered so states differ.
    for (int i = 0; i < states; ++i)
      for (int j = 0; j < states; ++j) h.A_(i, j) = (j == i ? 0.6 : j == i + 1 ? 0.3 : 0.1 / states) + 0.01 * rng.uniform();
    for (int i = 0; i < states; ++i) h.A_.row(i) /= h.A_.row(i).sum();
    // Emissions from the symbols seen in each time slice of the training strings.
    h.B_.setConstant(1.0);
    for (const auto& s : seqs)
      for (std::size_t t = 0; t < s.size(); ++t) h.B_(int(t * std::size_t(states) / s.size()), s[t]) += 3.0;
    for (int i = 0; i < states; ++i) {
      for (int m = 0; m < symbols; ++m) h.B_(i, m) += 0.1 * rng.uniform();
      h.B_.row(i) /= h.B_.row(i).sum();
    }
    h.floor_ = floor;
    for (int it = 0; it < iterations; ++it) h.baum_welch_step(seqs);
    return h;
  }

  /// log P(sequence | model) by the scaled forward pass; -inf for an empty string.
  [[nodiscard]] double log_likelihood(const std::vector<int>& s) const {
    if (s.empty()) return -std::numeric_limits<double>::infinity();
    Eigen::VectorXd a = pi_.cwiseProduct(B_.col(s[0]));
    double ll = 0;
    for (std::size_t t = 0;; ++t) {
      const double c = a.sum();
      if (!(c > 0)) return -std::numeric_limits<double>::infinity();
      ll += std::log(c);
      a /= c;
      if (t + 1 == s.size()) break;
      a = (A_.transpose() * a).cwiseProduct(B_.col(s[t + 1]));
    }
    return ll;
  }

  [[nodiscard]] const Eigen::MatrixXd& transitions() const noexcept { return A_; }
  [[nodiscard]] const Eigen::MatrixXd& emissions() const noexcept { return B_; }
  [[nodiscard]] const Eigen::VectorXd& initial() const noexcept { return pi_; }

 private:
  void baum_welch_step(const std::vector<std::vector<int>>& seqs) {
    const Eigen::Index N = A_.rows(), M = B_.cols();
    Eigen::VectorXd pi_num = Eigen::VectorXd::Zero(N);
    Eigen::MatrixXd A_num = Eigen::MatrixXd::Zero(N, N), B_num = Eigen::MatrixXd::Zero(N, M);
    for (const auto& s : seqs) {
      const auto T = Eigen::Index(s.size());
      if (T == 0) continue;
      Eigen::MatrixXd alpha(N, T), beta(N, T);
      Eigen::VectorXd c(T);
      alpha.col(0) = pi_.cwiseProduct(B_.col(s[0]));
      for (Eigen::Index t = 0; t < T; ++t) {
        if (t > 0) alpha.col(t) = (A_.transpose() * alpha.col(t - 1)).cwiseProduct(B_.col(s[std::size_t(t)]));
        c(t) = std::max(alpha.col(t).sum(), 1e-300);
        alpha.col(t) /= c(t);
      }
      beta.col(T - 1).setOnes();
      for (Eigen::Index t = T - 2; t >= 0; --t)
        beta.col(t) = A_ * B_.col(s[std::size_t(t + 1)]).cwiseProduct(beta.col(t + 1)) / c(t + 1);
      for (Eigen::Index t = 0; t < T; ++t) {
        Eigen::VectorXd g = alpha.col(t).cwiseProduct(beta.col(t));
        g /= std::max(g.sum(), 1e-300);
        if (t == 0) pi_num += g;
        B_num.col(s[std::size_t(t)]) += g;
        if (t + 1 < T) {
          const Eigen::VectorXd bb = B_.col(s[std::size_t(t + 1)]).cwiseProduct(beta.col(t + 1));
          Eigen::MatrixXd xi = (alpha.col(t) * bb.transpose()).cwiseProduct(A_) / c(t + 1);
          const double z = xi.sum();
          if (z > 0) A_num += xi / z;
        }
      }
    }
    if (pi_num.sum() > 0) pi_ = pi_num / pi_num.sum();
    for (Eigen::Index i = 0; i < N; ++i) {
      if (A_num.row(i).sum() > 0) A_.row(i) = A_num.row(i) / A_num.row(i).sum();
      if (B_num.row(i).sum() > 0) {
        B_.row(i) = B_num.row(i) / B_num.row(i).sum();
        B_.row(i) = B_.row(i).array().max(floor_);
        B_.row(i) /= B_.row(i).sum();
      }
    }
  }

  Eigen::VectorXd pi_;
  Eigen::MatrixXd A_, B_;
  double floor_ = 1e-3;
};

/// HOJ3D + LDA + k-means + one HMM per class (Xia et al. 2012; seed 6.2).
class Hoj3dClassifier {
 public:
  Hoj3dClassifier() = default;

  static Hoj3dClassifier fit(std::span<const JointSequence> train, int classes, const Hoj3dOptions& opt = {}) {
    if (train.empty()) throw InputError("HOJ3D: no training sequences");
    if (classes < 2) throw ConfigError("classes", "at least 2 classes for LDA");
    opt.validate(train.front().joints);
    Hoj3dClassifier m;
    m.opt_ = opt;
    m.classes_ = classes;
    std::vector<Eigen::MatrixXd> hs;
    Eigen::Index rows = 0;
    for (const auto& s : train) {
      if (s.label < 0 || s.label >= classes) throw InputError("HOJ3D: sequence '" + s.name + "' has a label out of range");
      hs.push_back(hoj3d_histograms(s, opt));
      rows += hs.back().rows();
    }
    Eigen::MatrixXd X(rows, kHoj3dBins);
    std::vector<int> y;
    Eigen::Index r = 0;
    for (std::size_t i = 0; i < hs.size(); ++i) {
      X.middleRows(r, hs[i].rows()) = hs[i];
      r += hs[i].rows();
      y.insert(y.end(), std::size_t(hs[i].rows()), train[i].label);
    }
    const int dims = opt.lda_dims > 0 ? std::min(opt.lda_dims, kHoj3dBins) : std::min(classes - 1, kHoj3dBins);
    m.lda_ = fit_lda(X, y, classes, dims);
    const Eigen::MatrixXd P = X * m.lda_.transpose();
    m.centres_ = kmeans(P, opt.clusters, opt.kmeans_iterations, opt.seed);
    std::vector<std::vector<std::vector<int>>> words(static_cast<std::size_t>(classes));
    for (std::size_t i = 0; i < hs.size(); ++i) words[std::size_t(train[i].label)].push_back(m.quantise(hs[i]));
    Rng seeds(opt.seed ^ 0x5eedULL);
    m.hmms_.resize(std::size_t(classes));
    m.trained_.assign(std::size_t(classes), false);
    for (int c = 0; c < classes; ++c) {
      const auto s = seeds();
      if (words[std::size_t(c)].empty()) continue;
      m.hmms_[std::size_t(c)] = DiscreteHmm::fit(words[std::size_t(c)], opt.states, int(m.centres_.rows()),
                                                 opt.hmm_iterations, opt.emission_floor, s);
      m.trained_[std::size_t(c)] = true;
    }
    return m;
  }

  /// The posture words of a sequence.
  [[nodiscard]] std::vector<int> quantise(const Eigen::MatrixXd& hist) const {
    const Eigen::MatrixXd P = hist * lda_.transpose();
    std::vector<int> w(std::size_t(P.rows()));
    for (Eigen::Index t = 0; t < P.rows(); ++t) {
      Eigen::Index best;
      (centres_.rowwise() - P.row(t)).rowwise().squaredNorm().minCoeff(&best);
      w[std::size_t(t)] = int(best);
    }
    return w;
  }

  /// Prediction.distances holds the negative log-likelihood per class.
  [[nodiscard]] Prediction operator()(const JointSequence& s) const {
    HAMON_ASSERT(classes_ > 0, "Hoj3dClassifier used before fit()");
    if (s.frames() == 0) throw InputError("HOJ3D: sequence '" + s.name + "' has no frames");
    const auto w = quantise(hoj3d_histograms(s, opt_));
    Prediction p;
    p.distances.assign(std::size_t(classes_), std::numeric_limits<float>::infinity());
    float best = std::numeric_limits<float>::infinity();
    for (int c = 0; c < classes_; ++c) {
      if (!trained_[std::size_t(c)]) continue;
      const float d = float(-hmms_[std::size_t(c)].log_likelihood(w));
      p.distances[std::size_t(c)] = d;
      if (d < best) { best = d; p.label = c; }
    }
    return p;
  }
  [[nodiscard]] int classes() const noexcept { return classes_; }

 private:
  Hoj3dOptions opt_;
  int classes_ = 0;
  Eigen::MatrixXd lda_, centres_;
  std::vector<DiscreteHmm> hmms_;
  std::vector<bool> trained_;
};

}  // namespace hamon::action
