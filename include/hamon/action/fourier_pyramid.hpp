#pragma once
/// \file
/// A second classifier family beside eigenJoints + NBNN (seed section 6.2 /
/// 8.6 protocols): relative joint positions described by a Fourier temporal
/// pyramid (Wang, Liu, Wu & Yuan, "Mining actionlet ensemble for action
/// recognition with depth cameras", CVPR 2012; the skeleton-only baseline of
/// Vemulapalli et al., CVPR 2014), classified by one-vs-rest linear SVMs.
///
/// - Relative joint positions: per frame the 3D differences p_i - p_j of
///   every joint pair (i < j) of the selected joints, after the same
///   per-sequence scale and hip alignment as eigenJoints (prepare()).
/// - Fourier temporal pyramid: the sequence is resampled to `frames` frames;
///   level l splits it into 2^l equal segments; per segment and feature the
///   magnitudes of the lowest `frames / 2^l * coefficient_fraction` discrete
///   Fourier coefficients (the DC term = the segment mean) are kept. The
///   magnitudes ignore phase, so a small temporal misalignment within a
///   segment does not change them (Wang et al.'s reason for the pyramid).
/// - Features are z-scored with training statistics (floored variances, as
///   in eigenJoints) and divided by sqrt(dimension).
/// - LinearSvm: L2-regularised hinge-loss SVM with a bias, one per class
///   (one-vs-rest), trained by dual coordinate descent (Hsieh et al., ICML
///   2008) on the training Gram matrix (a few hundred sequences, ~10^4
///   features: the n x n Gram matrix is the cheap side).
///
/// Prediction::distances are the negated SVM decision values (smaller =
/// better, as NBNN's), so the classifier plugs in wherever
/// EigenJointsClassifier does (SequenceClassifier, select_by_subject_cv).
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <numeric>
#include <span>
#include <string>
#include <vector>

#include "hamon/action/eigen_joints.hpp"
#include "hamon/action/joint_sequence.hpp"
#include "hamon/action/nbnn.hpp"
#include "hamon/core/error.hpp"
#include "hamon/core/random.hpp"

namespace hamon::action {

/// Options of the Fourier temporal pyramid descriptor. Lengths are metres
/// before scaling (unitless after scale_from/scale_to scaling).
struct FourierPyramidOptions {
  /// Frames after uniform resampling (the pyramid needs one length for every sequence).
  int frames = 32;
  /// Pyramid levels: level l has 2^l segments (Wang et al.: 3 levels).
  int levels = 3;
  /// Fraction of each segment's length kept as low-frequency coefficients
  /// (Wang et al. / Vemulapalli et al.: a quarter); at least one (the mean).
  float coefficient_fraction = 0.25f;
  /// Joints whose pairwise differences are used (indices); empty = all.
  std::vector<int> joints;
  /// As EigenJointsOptions: per-sequence scale by the mean distance between
  /// these joints, rotation about `up` so that align_from -> align_to is +x.
  int scale_from = -1, scale_to = -1;
  int align_from = -1, align_to = -1;
  Eigen::Vector3f up{0.f, 1.f, 0.f};

  void validate(int sequence_joints) const {
    if (frames < 2) throw ConfigError("FourierPyramidOptions.frames", "at least 2 frames");
    if (levels < 1 || levels > 16 || (frames >> (levels - 1)) < 1)
      throw ConfigError("FourierPyramidOptions.levels", "1 or more levels with at least one frame per segment");
    if (!(coefficient_fraction > 0 && coefficient_fraction <= 1))
      throw ConfigError("FourierPyramidOptions.coefficient_fraction", "a fraction in (0, 1]");
    const std::size_t n = joints.empty() ? std::size_t(sequence_joints) : joints.size();
    if (n < 2) throw ConfigError("FourierPyramidOptions.joints", "at least 2 joints (pairwise differences)");
    for (int j : joints)
      if (j < 0 || j >= sequence_joints)
        throw ConfigError("FourierPyramidOptions.joints", "joint indices in [0, " + std::to_string(sequence_joints) + ")");
    if ((scale_from < 0) != (scale_to < 0) || scale_from >= sequence_joints || scale_to >= sequence_joints)
      throw ConfigError("FourierPyramidOptions.scale_from/scale_to", "two joint indices or both -1");
    if ((align_from < 0) != (align_to < 0) || align_from >= sequence_joints || align_to >= sequence_joints)
      throw ConfigError("FourierPyramidOptions.align_from/align_to", "two joint indices or both -1");
  }
};

/// The raw (unnormalised) Fourier temporal pyramid of relative joint
/// positions of one repaired sequence. Throws InputError for an empty,
/// non-finite or all-zero sequence.
[[nodiscard]] inline Eigen::VectorXf fourier_pyramid(const JointSequence& in, const FourierPyramidOptions& opt) {
  opt.validate(in.joints);
  if (in.frames() == 0) throw InputError("Fourier pyramid: sequence '" + in.name + "' has no frames");
  if (!in.positions.allFinite())
    throw InputError("Fourier pyramid: sequence '" + in.name + "' has non-finite joint positions (call repair() first)");
  if (all_zero(in)) throw InputError("Fourier pyramid: sequence '" + in.name + "' is all zeros (no skeleton)");
  // The same preparation as eigenJoints: subset, scale, alignment, resampling.
  EigenJointsOptions eo;
  eo.joints = opt.joints;
  eo.scale_from = opt.scale_from, eo.scale_to = opt.scale_to;
  eo.align_from = opt.align_from, eo.align_to = opt.align_to;
  eo.up = opt.up;
  eo.sampling = TemporalSampling::uniform;
  eo.frames = opt.frames;
  JointSequence s = prepare(in, eo);
  if (s.frames() == 1) s = detail::sample_at(s, std::vector<double>(std::size_t(opt.frames), 0.0));
  const int n = s.joints, T = int(s.frames());
  const int pairs = n * (n - 1) / 2, F = 3 * pairs;
  // Relative positions: F x T.
  Eigen::MatrixXf rel(F, T);
  for (int t = 0; t < T; ++t) {
    int r = 0;
    for (int i = 0; i < n; ++i)
      for (int j = i + 1; j < n; ++j, r += 3) rel.block<3, 1>(r, t) = s.point(t, i) - s.point(t, j);
  }
  // Per level and segment: |DFT_k| / L for k < max(1, L * fraction).
  std::vector<Eigen::VectorXf> parts;
  Eigen::Index total = 0;
  for (int l = 0; l < opt.levels; ++l) {
    const int segs = 1 << l;
    for (int g = 0; g < segs; ++g) {
      const int a = g * T / segs, b = (g + 1) * T / segs, L = b - a;
      const int K = std::max(1, int(float(L) * opt.coefficient_fraction));
      // Real and imaginary DFT bases of the segment (K x L).
      Eigen::MatrixXf C(L, K), S(L, K);
      for (int t = 0; t < L; ++t)
        for (int k = 0; k < K; ++k) {
          const double w = 2 * std::numbers::pi * double(k) * double(t) / double(L);
          C(t, k) = float(std::cos(w) / L);
          S(t, k) = float(std::sin(w) / L);
        }
      const Eigen::MatrixXf seg = rel.middleCols(a, L);
      const Eigen::MatrixXf re = seg * C, im = seg * S;  // F x K
      Eigen::MatrixXf mag = (re.array().square() + im.array().square()).sqrt().matrix();
      parts.emplace_back(Eigen::Map<const Eigen::VectorXf>(mag.data(), mag.size()));
      total += mag.size();
    }
  }
  Eigen::VectorXf out(total);
  Eigen::Index r = 0;
  for (const auto& p : parts) { out.segment(r, p.size()) = p; r += p.size(); }
  return out;
}

/// Options of LinearSvm.
struct LinearSvmOptions {
  double C = 1.0;          ///< hinge-loss weight (larger = harder margin)
  double tolerance = 1e-3;  ///< stop when the projected-gradient spread is below this
  int max_epochs = 2000;
  std::uint64_t seed = 1;  ///< order of the coordinate updates

  void validate() const {
    if (!(C > 0)) throw ConfigError("LinearSvmOptions.C", "a positive weight");
    if (!(tolerance > 0)) throw ConfigError("LinearSvmOptions.tolerance", "a positive tolerance");
    if (max_epochs < 1) throw ConfigError("LinearSvmOptions.max_epochs", "at least 1");
  }
};

/// One-vs-rest linear SVMs with a bias (dual coordinate descent, Hsieh et al.
/// 2008). Rows of X are samples. decision(x) gives one value per class.
class LinearSvm {
 public:
  LinearSvm() = default;

  /// Trains on samples X (rows) with labels in [0, classes). A class without
  /// samples gets weight 0 and bias -inf (never chosen).
  static LinearSvm fit(const Eigen::MatrixXf& X, std::span<const int> labels, int classes, const LinearSvmOptions& opt = {}) {
    opt.validate();
    if (X.rows() == 0) throw InputError("LinearSvm: no training samples");
    if (Eigen::Index(labels.size()) != X.rows()) throw InputError("LinearSvm: one label per sample");
    if (classes < 1) throw ConfigError("classes", "at least one class");
    if (!X.allFinite()) throw InputError("LinearSvm: non-finite training features");
    for (int y : labels)
      if (y < 0 || y >= classes) throw InputError("LinearSvm: label " + std::to_string(y) + " out of range");
    const Eigen::Index n = X.rows();
    // Gram matrix with the bias as a constant feature 1.
    const Eigen::MatrixXd K = (X.cast<double>() * X.cast<double>().transpose()).array() + 1.0;
    LinearSvm m;
    m.w_ = Eigen::MatrixXf::Zero(classes, X.cols());
    m.b_ = Eigen::VectorXf::Zero(classes);
    Rng rng(opt.seed);
    std::vector<Eigen::Index> order(static_cast<std::size_t>(n));
    for (int c = 0; c < classes; ++c) {
      Eigen::VectorXd y(n);
      int pos = 0;
      for (Eigen::Index i = 0; i < n; ++i) { y(i) = labels[std::size_t(i)] == c ? 1.0 : -1.0; pos += y(i) > 0; }
      if (pos == 0) { m.b_(c) = -std::numeric_limits<float>::infinity(); continue; }
      Eigen::VectorXd alpha = Eigen::VectorXd::Zero(n), f = Eigen::VectorXd::Zero(n);  // f = K (alpha .* y)
      std::iota(order.begin(), order.end(), Eigen::Index(0));
      for (int epoch = 0; epoch < opt.max_epochs; ++epoch) {
        for (std::size_t i = order.size(); i > 1; --i)
          std::swap(order[i - 1], order[std::size_t(rng.uniform_int(0, std::int64_t(i) - 1))]);
        double pg_max = -std::numeric_limits<double>::infinity(), pg_min = std::numeric_limits<double>::infinity();
        for (Eigen::Index i : order) {
          const double G = y(i) * f(i) - 1.0;
          const double pg = alpha(i) <= 0 ? std::min(G, 0.0) : alpha(i) >= opt.C ? std::max(G, 0.0) : G;
          pg_max = std::max(pg_max, pg);
          pg_min = std::min(pg_min, pg);
          if (pg == 0.0 || K(i, i) <= 0) continue;
          const double a = std::clamp(alpha(i) - G / K(i, i), 0.0, opt.C);
          const double d = (a - alpha(i)) * y(i);
          alpha(i) = a;
          f += d * K.col(i);
        }
        if (pg_max - pg_min < opt.tolerance) break;
      }
      const Eigen::VectorXd beta = alpha.cwiseProduct(y);
      m.w_.row(c) = (X.cast<double>().transpose() * beta).cast<float>().transpose();
      m.b_(c) = float(beta.sum());
    }
    return m;
  }

  /// One decision value per class (w_c . x + b_c).
  [[nodiscard]] Eigen::VectorXf decision(const Eigen::VectorXf& x) const {
    HAMON_ASSERT(x.size() == w_.cols(), "LinearSvm: " << x.size() << " features, model " << w_.cols());
    return w_ * x + b_;
  }
  [[nodiscard]] int classes() const noexcept { return int(w_.rows()); }
  [[nodiscard]] Eigen::Index dimension() const noexcept { return w_.cols(); }

 private:
  Eigen::MatrixXf w_;
  Eigen::VectorXf b_;
};

/// Options of FtpSvmClassifier.
struct FtpSvmOptions {
  FourierPyramidOptions features;
  LinearSvmOptions svm;
  void validate(int joints) const { features.validate(joints); svm.validate(); }
};

/// hamon's FTP settings for 20-joint MSR-style skeletons: every joint, the
/// literature's pyramid (3 levels, a quarter of the coefficients, 32
/// frames), with the per-sequence scale and hip alignment of
/// tuned_msr20_options() (the same invariances, not tuned for FTP).
[[nodiscard]] inline FtpSvmOptions msr20_ftp_options(const Eigen::Vector3f& up = {0.f, 1.f, 0.f}) {
  const auto L = JointLayout::msr20();
  FtpSvmOptions o;
  o.features.scale_from = L.hip_centre;
  o.features.scale_to = L.neck;
  o.features.align_from = L.left_hip;
  o.features.align_to = L.right_hip;
  o.features.up = up;
  return o;
}

/// Relative joint positions + Fourier temporal pyramid + one-vs-rest linear
/// SVMs (Wang et al. 2012). Train with fit(); classify with operator().
class FtpSvmClassifier {
 public:
  FtpSvmClassifier() = default;

  /// Trains on repaired, labelled sequences with labels in [0, classes).
  static FtpSvmClassifier fit(std::span<const JointSequence> train, int classes, const FtpSvmOptions& opt = {}) {
    if (train.empty()) throw InputError("FtpSvmClassifier: no training sequences");
    if (classes < 1) throw ConfigError("classes", "at least one class");
    opt.validate(train.front().joints);
    FtpSvmClassifier m;
    m.opt_ = opt;
    m.joints_ = train.front().joints;
    m.mean_frames_.assign(std::size_t(classes), 0.0);
    std::vector<int> count(std::size_t(classes), 0), labels;
    std::vector<Eigen::VectorXf> raw;
    for (const auto& s : train) {
      if (s.label < 0 || s.label >= classes)
        throw InputError("FtpSvmClassifier: sequence '" + s.name + "' has label " + std::to_string(s.label) +
                         ", expected [0, " + std::to_string(classes) + ")");
      if (s.joints != m.joints_) throw InputError("FtpSvmClassifier: sequence '" + s.name + "' has a different joint count");
      raw.push_back(fourier_pyramid(s, opt.features));
      labels.push_back(s.label);
      m.mean_frames_[std::size_t(s.label)] += double(s.frames());
      ++count[std::size_t(s.label)];
    }
    for (int c = 0; c < classes; ++c)
      if (count[std::size_t(c)]) m.mean_frames_[std::size_t(c)] /= count[std::size_t(c)];
    const Eigen::Index n = Eigen::Index(raw.size()), d = raw.front().size();
    Eigen::MatrixXf X(n, d);
    for (Eigen::Index i = 0; i < n; ++i) X.row(i) = raw[std::size_t(i)].transpose();
    // z-score with floored variances (a feature constant in training must not explode elsewhere).
    m.mean_ = X.colwise().mean().transpose();
    const Eigen::ArrayXf var = (X.rowwise() - m.mean_.transpose()).array().square().colwise().mean().transpose();
    const float floor = std::max(1e-4f * var.mean(), 1e-12f);
    m.scale_ = (var.cwiseMax(floor).rsqrt() / std::sqrt(float(d))).matrix();
    X = (X.rowwise() - m.mean_.transpose()).array().rowwise() * m.scale_.transpose().array();
    m.svm_ = LinearSvm::fit(X, labels, classes, opt.svm);
    return m;
  }

  /// Classifies a repaired sequence; distances = -decision values.
  [[nodiscard]] Prediction operator()(const JointSequence& s) const { return classify_among(s, {}); }

  /// As operator() restricted to `allowed` classes (others get +inf).
  [[nodiscard]] Prediction classify_among(const JointSequence& s, std::span<const int> allowed) const {
    HAMON_ASSERT(svm_.classes() > 0, "FtpSvmClassifier used before fit()");
    if (s.joints != joints_)
      throw InputError("FtpSvmClassifier: sequence '" + s.name + "' has " + std::to_string(s.joints) + " joints, model " +
                       std::to_string(joints_));
    const Eigen::VectorXf x = (fourier_pyramid(s, opt_.features) - mean_).cwiseProduct(scale_);
    const Eigen::VectorXf f = svm_.decision(x);
    std::vector<int> cls(allowed.begin(), allowed.end());
    if (cls.empty())
      for (int c = 0; c < classes(); ++c) cls.push_back(c);
    Prediction p;
    p.distances.assign(std::size_t(classes()), std::numeric_limits<float>::infinity());
    float best = std::numeric_limits<float>::infinity();
    for (int c : cls) {
      HAMON_ASSERT(c >= 0 && c < classes(), "class " << c << " of " << classes());
      p.distances[std::size_t(c)] = -f(c);
      if (-f(c) < best) { best = -f(c); p.label = c; }
    }
    return p;
  }

  [[nodiscard]] int classes() const noexcept { return svm_.classes(); }
  [[nodiscard]] double mean_frames(int c) const { return mean_frames_.at(std::size_t(c)); }
  [[nodiscard]] Eigen::Index dimension() const noexcept { return svm_.dimension(); }
  [[nodiscard]] const FtpSvmOptions& options() const noexcept { return opt_; }

 private:
  FtpSvmOptions opt_;
  int joints_ = 0;
  Eigen::VectorXf mean_, scale_;
  LinearSvm svm_;
  std::vector<double> mean_frames_;
};

}  // namespace hamon::action
