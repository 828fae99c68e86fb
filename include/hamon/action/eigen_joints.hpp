#pragma once
/// \file
/// eigenJoints descriptors (Yang & Tian, CVPRW 2012; seed section 6.2): per
/// frame the pairwise joint differences within the frame (fcc), to the
/// previous frame (fcp), to the initial frame (fci) and, the seed's extension,
/// to the next frame (fcn); normalised with statistics of the training frames
/// only; reduced by PCA fitted on the training frames (128 components by
/// default).
///
/// Every raw feature is a linear function of the 4 frames it looks at (current,
/// previous, initial, next: z = 4 x 3N coordinates), and normalisation and PCA
/// are affine, so the covariance of the D = 3(N(N-1)/2 + 3N^2) dimensional
/// normalised features is M Cov(z) M^T with M = S A (A the difference operator,
/// S the normalising scale). fit() computes the PCA exactly from the 12N x 12N
/// covariance of z (SelfAdjointEigenSolver), and the descriptor of a frame is
/// one (k x 12N) matrix product: D = 4170 features for 20 joints are never
/// formed. raw_features() forms them, for checking.
#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <span>
#include <string>
#include <vector>

#include "hamon/action/joint_sequence.hpp"
#include "hamon/action/model_io.hpp"
#include "hamon/core/error.hpp"
#include "hamon/core/pose.hpp"

namespace hamon::action {

/// Rows are descriptors (one per frame), row-major so a row is contiguous.
using Descriptors = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

/// How the frames of a sequence are resampled before features are computed.
enum class TemporalSampling {
  original,       ///< every recorded frame (the seed)
  uniform,        ///< `frames` frames equally spaced in time (removes speed differences)
  motion_energy,  ///< `frames` frames equally spaced in accumulated motion energy
                  ///< (Yang & Tian 2014's AME idea: dense where the body moves)
};

/// Per-dimension normalisation of the raw features, fitted on training frames.
enum class Normalisation { none, zscore, minmax };

/// Options of the eigenJoints descriptor. Lengths are metres.
struct EigenJointsOptions {
  bool fcc = true;  ///< differences within the frame
  bool fcp = true;  ///< to the previous frame
  bool fci = true;  ///< to the initial frame
  bool fcn = true;  ///< to the next frame (the seed's extension; false = original eigenJoints)
  int pca_components = 128;  ///< kept eigenvectors (the seed: 128); capped at the rank of the features
  bool whiten = false;       ///< divide each component by its standard deviation
  Normalisation normalisation = Normalisation::zscore;
  TemporalSampling sampling = TemporalSampling::original;
  int frames = 0;  ///< frames after resampling (needed unless sampling == original)
  /// Joints used (indices into the sequence); empty = all. Per-class joint
  /// selection builds one descriptor per class with its own subset.
  std::vector<int> joints;
  /// Divide coordinates by the sequence's mean distance between these two
  /// joints (e.g. hip centre and neck) so that tall and short people match;
  /// -1 = no scaling (the seed).
  int scale_from = -1, scale_to = -1;
  /// Rotate each sequence about `up` so that the mean direction from joint
  /// align_from to align_to (e.g. left to right hip) is the x axis: people
  /// facing the camera at an angle then match; -1 = no rotation (the seed).
  int align_from = -1, align_to = -1;
  Eigen::Vector3f up{0.f, 1.f, 0.f};
  /// Append the frame's normalised time t/(T-1) times this weight to every
  /// descriptor, so that NBNN's frame matching respects temporal order
  /// (distinguishes "draw tick" from its reverse); 0 = off (the seed).
  float time_weight = 0.f;
  /// Relative weights of the feature groups after normalisation (fcc, fcp, fci, fcn).
  float w_cc = 1.f, w_cp = 1.f, w_ci = 1.f, w_cn = 1.f;

  void validate(int sequence_joints) const {
    if (!fcc && !fcp && !fci && !fcn) throw ConfigError("EigenJointsOptions.fcc/fcp/fci/fcn", "at least one feature group");
    if (pca_components < 1) throw ConfigError("EigenJointsOptions.pca_components", "a positive number of components");
    if (sampling != TemporalSampling::original && frames < 2)
      throw ConfigError("EigenJointsOptions.frames", "at least 2 frames when resampling");
    for (int j : joints)
      if (j < 0 || j >= sequence_joints)
        throw ConfigError("EigenJointsOptions.joints", "joint indices in [0, " + std::to_string(sequence_joints) + ")");
    if (!joints.empty() && joints.size() < 2 && fcc && !fcp && !fci && !fcn)
      throw ConfigError("EigenJointsOptions.joints", "at least 2 joints for fcc alone");
    if ((scale_from < 0) != (scale_to < 0) || scale_from >= sequence_joints || scale_to >= sequence_joints)
      throw ConfigError("EigenJointsOptions.scale_from/scale_to", "two joint indices or both -1");
    if ((align_from < 0) != (align_to < 0) || align_from >= sequence_joints || align_to >= sequence_joints)
      throw ConfigError("EigenJointsOptions.align_from/align_to", "two joint indices or both -1");
    if (!(time_weight >= 0)) throw ConfigError("EigenJointsOptions.time_weight", "a non-negative weight");
    if (!(w_cc >= 0 && w_cp >= 0 && w_ci >= 0 && w_cn >= 0))
      throw ConfigError("EigenJointsOptions.w_*", "non-negative weights");
  }
};

namespace detail {

/// Frame positions resampled at fractional times `ts` (linear interpolation).
inline JointSequence sample_at(const JointSequence& s, const std::vector<double>& ts) {
  JointSequence r(s.joints, Eigen::Index(ts.size()));
  r.label = s.label; r.subject = s.subject; r.repetition = s.repetition; r.name = s.name;
  const Eigen::Index T = s.frames();
  for (std::size_t i = 0; i < ts.size(); ++i) {
    const double x = std::clamp(ts[i], 0.0, double(T - 1));
    const auto a = Eigen::Index(std::floor(x));
    const auto b = std::min(a + 1, T - 1);
    const float w = float(x - double(a));
    r.frame(Eigen::Index(i)) = (1 - w) * s.frame(a) + w * s.frame(b);
    r.confidence.col(Eigen::Index(i)) = s.confidence.col(a).cwiseMin(s.confidence.col(b));
  }
  return r;
}

}  // namespace detail

/// The sequence as the descriptor sees it: joint subset, scale, resampling.
[[nodiscard]] inline JointSequence prepare(const JointSequence& in, const EigenJointsOptions& opt) {
  HAMON_ASSERT(in.frames() > 0, "sequence '" << in.name << "' has no frames");
  JointSequence s = in;
  if (opt.scale_from >= 0) {
    double d = 0;
    for (Eigen::Index t = 0; t < s.frames(); ++t) d += (s.point(t, opt.scale_from) - s.point(t, opt.scale_to)).norm();
    d /= double(s.frames());
    if (d > 1e-6) s.positions /= float(d);
  }
  if (opt.align_from >= 0) {
    Eigen::Vector3f d = Eigen::Vector3f::Zero();
    for (Eigen::Index t = 0; t < s.frames(); ++t) d += s.point(t, opt.align_to) - s.point(t, opt.align_from);
    const Eigen::Vector3f up = opt.up.normalized();
    d -= up * up.dot(d);
    if (d.norm() > 1e-6) {
      // Rotation about `up` taking d to the component of x orthogonal to up.
      Eigen::Vector3f x = Eigen::Vector3f::UnitX() - up * up.x();
      if (x.norm() < 1e-6) x = Eigen::Vector3f::UnitZ() - up * up.z();
      const Eigen::Matrix3f R = rotation_between(d.normalized(), x.normalized()).toRotationMatrix();
      s.positions = R * s.positions;
    }
  }
  if (!opt.joints.empty()) {
    JointSequence k(int(opt.joints.size()), s.frames());
    k.label = s.label; k.subject = s.subject; k.repetition = s.repetition; k.name = s.name;
    for (Eigen::Index t = 0; t < s.frames(); ++t)
      for (std::size_t i = 0; i < opt.joints.size(); ++i) {
        k.point(t, int(i)) = s.point(t, opt.joints[i]);
        k.confidence(Eigen::Index(i), t) = s.confidence(opt.joints[i], t);
      }
    s = std::move(k);
  }
  const Eigen::Index T = s.frames();
  if (opt.sampling == TemporalSampling::original || T < 2) return s;
  std::vector<double> ts(std::size_t(opt.frames));
  if (opt.sampling == TemporalSampling::uniform) {
    for (int i = 0; i < opt.frames; ++i) ts[std::size_t(i)] = double(i) * double(T - 1) / double(opt.frames - 1);
  } else {
    // Accumulated motion energy: the sum of joint displacements up to frame t.
    std::vector<double> ame(std::size_t(T), 0.0);
    for (Eigen::Index t = 1; t < T; ++t)
      ame[std::size_t(t)] = ame[std::size_t(t - 1)] + double((s.frame(t) - s.frame(t - 1)).colwise().norm().sum());
    const double total = ame.back();
    for (int i = 0; i < opt.frames; ++i) {
      if (total <= 1e-9) {  // a motionless sequence: uniform
        ts[std::size_t(i)] = double(i) * double(T - 1) / double(opt.frames - 1);
        continue;
      }
      const double target = total * double(i) / double(opt.frames - 1);
      auto it = std::lower_bound(ame.begin(), ame.end(), target);
      const auto b = std::min<std::ptrdiff_t>(it - ame.begin(), T - 1);
      const auto a = std::max<std::ptrdiff_t>(b - 1, 0);
      const double span = ame[std::size_t(b)] - ame[std::size_t(a)];
      ts[std::size_t(i)] = span > 0 ? double(a) + (target - ame[std::size_t(a)]) / span : double(b);
    }
  }
  return detail::sample_at(s, ts);
}

/// The eigenJoints descriptor, fitted on training sequences (Yang & Tian 2012, seed 6.2).
class EigenJoints {
 public:
  EigenJoints() = default;

  /// Fits normalisation and PCA on the frames of `train` (repaired sequences,
  /// all with the same joint count). Throws InputError for empty training data.
  static EigenJoints fit(std::span<const JointSequence> train, const EigenJointsOptions& opt) {
    if (train.empty()) throw InputError("eigenJoints: no training sequences");
    const int n_in = train.front().joints;
    opt.validate(n_in);
    EigenJoints m;
    m.opt_ = opt;
    m.n_in_ = n_in;
    m.n_ = opt.joints.empty() ? n_in : int(opt.joints.size());
    m.build_operator();
    const int zd = m.zdim();
    // Moments of z over every training frame (double for accuracy).
    Eigen::VectorXd sum = Eigen::VectorXd::Zero(zd);
    Eigen::MatrixXd outer = Eigen::MatrixXd::Zero(zd, zd);
    Eigen::VectorXf fmin, fmax;
    std::size_t count = 0;
    for (const auto& raw : train) {
      if (raw.joints != n_in) throw InputError("eigenJoints: sequence '" + raw.name + "' has a different joint count");
      if (raw.frames() == 0 || !raw.positions.allFinite() || all_zero(raw))
        throw InputError("eigenJoints: training sequence '" + raw.name + "' is empty, all zeros or not finite (repair() first)");
      const auto Z = m.contexts(prepare(raw, opt));
      const Eigen::MatrixXd Zd = Z.cast<double>();
      sum += Zd.colwise().sum().transpose();
      outer.selfadjointView<Eigen::Lower>().rankUpdate(Zd.transpose());
      count += std::size_t(Z.rows());
      if (opt.normalisation == Normalisation::minmax) {
        const Eigen::MatrixXf F = Z * m.A_.transpose();
        if (fmin.size() == 0) { fmin = F.colwise().minCoeff(); fmax = F.colwise().maxCoeff(); }
        else { fmin = fmin.cwiseMin(F.colwise().minCoeff().transpose()); fmax = fmax.cwiseMax(F.colwise().maxCoeff().transpose()); }
      }
    }
    if (count < 2) throw InputError("eigenJoints: fewer than 2 training frames");
    outer = outer.selfadjointView<Eigen::Lower>();
    const Eigen::VectorXd mu = sum / double(count);
    const Eigen::MatrixXd cov = outer / double(count) - mu * mu.transpose();
    const Eigen::MatrixXd A = m.A_.cast<double>();
    // Per-feature scale s_k (normalisation) times the group weight.
    Eigen::VectorXd scale(A.rows());
    // Floors relative to the mean spread: a feature that is (nearly) constant
    // in training - e.g. the left-to-right hip vector after hip alignment, on
    // clean synthetic skeletons of one body's proportions - must not get a
    // scale of 1e6 and then dominate every distance for another body.
    if (opt.normalisation == Normalisation::zscore) {
      const Eigen::VectorXd var = ((A * cov).array() * A.array()).rowwise().sum();
      scale = (var.array().cwiseMax(1e-4 * var.mean()) + 1e-12).rsqrt();
    } else if (opt.normalisation == Normalisation::minmax) {
      const Eigen::ArrayXd range = (fmax - fmin).cast<double>().array();
      scale = (2.0 / (range.cwiseMax(1e-2 * range.mean()) + 1e-9)).matrix();
    } else {
      scale.setOnes();
    }
    scale.array() *= m.group_weight_.cast<double>().array();
    // M = S A; Cov(g) = M cov M^T. With cov = U L U^T and B = M U L^1/2,
    // Cov(g) = B B^T and its eigenvectors are B W / sigma, (W, sigma^2) the
    // eigen pairs of B^T B = L^1/2 U^T (M^T M) U L^1/2.
    const Eigen::MatrixXd MtM = A.transpose() * scale.array().square().matrix().asDiagonal() * A;
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> ez(cov);
    const Eigen::VectorXd lz = ez.eigenvalues().cwiseMax(0.0);
    const Eigen::MatrixXd UL = ez.eigenvectors() * lz.cwiseSqrt().asDiagonal();
    const Eigen::MatrixXd BtB = UL.transpose() * MtM * UL;
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eb(BtB);
    const Eigen::VectorXd sig2 = eb.eigenvalues();  // ascending
    const double top = std::max(sig2.maxCoeff(), 1e-300);
    int rank = 0;
    for (Eigen::Index i = 0; i < sig2.size(); ++i) rank += sig2(i) > 1e-10 * top;
    const int k = std::min(opt.pca_components, rank);
    if (k < 1) throw InputError("eigenJoints: the training frames do not vary (all features constant)");
    // P = sigma^-1 W^T L^1/2 U^T (M^T M): rows are the k leading components in z.
    Eigen::MatrixXd P(k, zd);
    m.variance_.resize(k);
    for (int i = 0; i < k; ++i) {
      const Eigen::Index c = sig2.size() - 1 - i;
      const double s = std::sqrt(sig2(c));
      P.row(i) = (eb.eigenvectors().col(c).transpose() * UL.transpose() * MtM) / s;
      m.variance_(i) = float(sig2(c));
      if (opt.whiten) P.row(i) /= s;
    }
    m.total_variance_ = float(sig2.cwiseMax(0.0).sum());
    m.P_ = P.cast<float>();
    m.mu_ = mu.cast<float>();
    m.scale_ = scale.cast<float>();
    return m;
  }

  /// Descriptors (frames x dimension()) of a repaired sequence.
  [[nodiscard]] Descriptors operator()(const JointSequence& s) const {
    HAMON_ASSERT(fitted(), "EigenJoints used before fit()");
    if (s.joints != n_in_)
      throw InputError("eigenJoints: sequence '" + s.name + "' has " + std::to_string(s.joints) + " joints, model " +
                       std::to_string(n_in_));
    if (s.frames() == 0) throw InputError("eigenJoints: sequence '" + s.name + "' has no frames");
    // NaN would propagate into every NBNN distance and make the prediction
    // meaningless; an all-zero sequence is a failed recording (MSR a13_s09_e02).
    if (!s.positions.allFinite())
      throw InputError("eigenJoints: sequence '" + s.name + "' has non-finite joint positions (call repair() first)");
    if (all_zero(s)) throw InputError("eigenJoints: sequence '" + s.name + "' is all zeros (no skeleton)");
    const Eigen::MatrixXf Z = contexts(prepare(s, opt_));
    const Eigen::Index k = P_.rows();
    Descriptors D(Z.rows(), k + (opt_.time_weight > 0 ? 1 : 0));
    D.leftCols(k) = (Z.rowwise() - mu_.transpose()) * P_.transpose();
    if (opt_.time_weight > 0) {
      // In units of the PCA space's spread, so the weight does not depend on scale.
      const float unit = opt_.time_weight * std::sqrt(total_variance_);
      for (Eigen::Index t = 0; t < Z.rows(); ++t)
        D(t, k) = unit * (Z.rows() > 1 ? float(t) / float(Z.rows() - 1) : 0.5f);
    }
    return D;
  }

  /// The raw normalised features (frames x D) before PCA, centred with the
  /// training mean: for checking and inspection (D = 4170 for 20 joints).
  [[nodiscard]] Eigen::MatrixXf raw_features(const JointSequence& s) const {
    const Eigen::MatrixXf Z = contexts(prepare(s, opt_));
    return ((Z.rowwise() - mu_.transpose()) * A_.transpose()) * scale_.asDiagonal();
  }
  /// Operator from z (the 4 frames' coordinates) to raw features (D x 12N).
  [[nodiscard]] const Eigen::MatrixXf& difference_operator() const noexcept { return A_; }
  [[nodiscard]] Eigen::MatrixXf contexts_of(const JointSequence& s) const { return contexts(prepare(s, opt_)); }

  [[nodiscard]] bool fitted() const noexcept { return P_.size() > 0; }
  [[nodiscard]] int dimension() const noexcept { return int(P_.rows()) + (opt_.time_weight > 0 ? 1 : 0); }
  [[nodiscard]] int raw_dimension() const noexcept { return int(A_.rows()); }
  /// Joints of the sequences the model takes (before the joint subset).
  [[nodiscard]] int joints_in() const noexcept { return n_in_; }
  /// Variance of each kept component, descending; and of all components.
  [[nodiscard]] const Eigen::VectorXf& component_variance() const noexcept { return variance_; }
  [[nodiscard]] float total_variance() const noexcept { return total_variance_; }
  [[nodiscard]] const EigenJointsOptions& options() const noexcept { return opt_; }

  /// Writes the fitted model (options, normalisation, mean, PCA) into a
  /// classifier file (EigenJointsClassifier::save); the difference operator
  /// is rebuilt from the options on reading.
  void write(detail::ModelWriter& w) const {
    HAMON_ASSERT(fitted(), "EigenJoints::write before fit()");
    write_options(w, opt_);
    w.pod(std::int32_t(n_in_));
    w.pod(std::int32_t(n_));
    w.matrix(scale_);
    w.matrix(mu_);
    w.matrix(P_);
    w.matrix(variance_);
    w.pod(total_variance_);
  }
  /// Reads what write() wrote; inconsistent sizes throw FileError.
  static EigenJoints read(detail::ModelReader& r) {
    EigenJoints m;
    m.opt_ = read_options(r);
    m.n_in_ = r.pod<std::int32_t>("eigenJoints joint count");
    m.n_ = r.pod<std::int32_t>("eigenJoints used joints");
    if (m.n_in_ < 1 || m.n_in_ > 4096) r.fail("corrupt eigenJoints joint count");
    try {
      m.opt_.validate(m.n_in_);
    } catch (const ConfigError& e) {
      r.fail(std::string("corrupt eigenJoints options: ") + e.what());
    }
    if (m.n_ != (m.opt_.joints.empty() ? m.n_in_ : int(m.opt_.joints.size()))) r.fail("corrupt eigenJoints used joints");
    m.build_operator();
    m.scale_ = r.vector("eigenJoints scale");
    m.mu_ = r.vector("eigenJoints mean");
    m.P_ = r.matrix("eigenJoints projection");
    m.variance_ = r.vector("eigenJoints variances");
    m.total_variance_ = r.pod<float>("eigenJoints total variance");
    if (m.scale_.size() != m.A_.rows() || m.mu_.size() != m.zdim() || m.P_.cols() != m.zdim() || m.P_.rows() < 1 ||
        m.variance_.size() != m.P_.rows() || !(m.total_variance_ >= 0) || !m.P_.allFinite() || !m.mu_.allFinite())
      r.fail("inconsistent eigenJoints model sizes or values");
    return m;
  }

  static void write_options(detail::ModelWriter& w, const EigenJointsOptions& o) {
    for (bool b : {o.fcc, o.fcp, o.fci, o.fcn, o.whiten}) w.pod(std::uint8_t(b));
    w.pod(std::int32_t(o.pca_components));
    w.pod(std::int32_t(o.normalisation));
    w.pod(std::int32_t(o.sampling));
    w.pod(std::int32_t(o.frames));
    w.ints(o.joints);
    for (int v : {o.scale_from, o.scale_to, o.align_from, o.align_to}) w.pod(std::int32_t(v));
    for (float v : {o.up.x(), o.up.y(), o.up.z(), o.time_weight, o.w_cc, o.w_cp, o.w_ci, o.w_cn}) w.pod(v);
  }
  static EigenJointsOptions read_options(detail::ModelReader& r) {
    EigenJointsOptions o;
    o.fcc = r.boolean("fcc"), o.fcp = r.boolean("fcp"), o.fci = r.boolean("fci"), o.fcn = r.boolean("fcn");
    o.whiten = r.boolean("whiten");
    o.pca_components = r.pod<std::int32_t>("pca_components");
    const auto norm = r.pod<std::int32_t>("normalisation"), samp = r.pod<std::int32_t>("sampling");
    if (norm < 0 || norm > 2 || samp < 0 || samp > 2) r.fail("corrupt normalisation or sampling");
    o.normalisation = Normalisation(norm);
    o.sampling = TemporalSampling(samp);
    o.frames = r.pod<std::int32_t>("frames");
    o.joints = r.ints("joints");
    o.scale_from = r.pod<std::int32_t>("scale_from"), o.scale_to = r.pod<std::int32_t>("scale_to");
    o.align_from = r.pod<std::int32_t>("align_from"), o.align_to = r.pod<std::int32_t>("align_to");
    float f[8];
    for (auto& v : f) v = r.pod<float>("eigenJoints weights");
    o.up = {f[0], f[1], f[2]};
    o.time_weight = f[3], o.w_cc = f[4], o.w_cp = f[5], o.w_ci = f[6], o.w_cn = f[7];
    return o;
  }

 private:
  [[nodiscard]] int zdim() const noexcept { return 12 * n_; }

  /// Rows z_t = [p(t); p(t-1); p(0); p(t+1)] (3N each), clamped at the ends
  /// so that every frame, even of a 1-frame sequence, has a descriptor.
  [[nodiscard]] Eigen::MatrixXf contexts(const JointSequence& s) const {
    const Eigen::Index T = s.frames();
    const int b = 3 * n_;
    Eigen::MatrixXf Z(T, zdim());
    for (Eigen::Index t = 0; t < T; ++t) {
      const Eigen::Index tp = std::max<Eigen::Index>(t - 1, 0), tn = std::min<Eigen::Index>(t + 1, T - 1);
      Z.row(t).segment(0, b) = s.positions.middleCols(t * n_, n_).reshaped().transpose();
      Z.row(t).segment(b, b) = s.positions.middleCols(tp * n_, n_).reshaped().transpose();
      Z.row(t).segment(2 * b, b) = s.positions.middleCols(0, n_).reshaped().transpose();
      Z.row(t).segment(3 * b, b) = s.positions.middleCols(tn * n_, n_).reshaped().transpose();
    }
    return Z;
  }

  void build_operator() {
    const int n = n_, b = 3 * n;
    int rows = 0;
    if (opt_.fcc) rows += 3 * n * (n - 1) / 2;
    const int temporal = int(opt_.fcp) + int(opt_.fci) + int(opt_.fcn);
    rows += temporal * 3 * n * n;
    A_ = Eigen::MatrixXf::Zero(rows, 12 * n);
    group_weight_.resize(rows);
    int r = 0;
    auto add = [&](int zi, int zj, float w) {  // row: z[zi..+3] - z[zj..+3] per coordinate
      for (int c = 0; c < 3; ++c) {
        A_(r, zi + c) += 1.f;
        A_(r, zj + c) -= 1.f;
        group_weight_(r) = w;
        ++r;
      }
    };
    if (opt_.fcc)
      for (int i = 0; i < n; ++i)
        for (int j = i + 1; j < n; ++j) add(3 * i, 3 * j, opt_.w_cc);
    auto cross = [&](int block, float w) {
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) add(3 * i, block * b + 3 * j, w);
    };
    if (opt_.fcp) cross(1, opt_.w_cp);
    if (opt_.fci) cross(2, opt_.w_ci);
    if (opt_.fcn) cross(3, opt_.w_cn);
  }

  EigenJointsOptions opt_;
  int n_in_ = 0, n_ = 0;
  Eigen::MatrixXf A_;            // D x 12N difference operator
  Eigen::VectorXf group_weight_; // D
  Eigen::VectorXf scale_;        // D: normalisation times group weight
  Eigen::VectorXf mu_;           // 12N: training mean of z
  Eigen::MatrixXf P_;            // k x 12N: projection
  Eigen::VectorXf variance_;
  float total_variance_ = 0;
};

}  // namespace hamon::action
