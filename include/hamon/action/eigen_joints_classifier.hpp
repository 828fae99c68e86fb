#pragma once
/// \file
/// The seed's action classifier (section 6.2): eigenJoints descriptors + NBNN
/// with the video-to-class distance, optional per-class joint selection and
/// optional mirrored training copies. The nearest-neighbour backend is the
/// template parameter.
#include <map>
#include <memory>
#include <span>
#include <vector>

#include "hamon/action/eigen_joints.hpp"
#include "hamon/action/joint_sequence.hpp"
#include "hamon/action/nbnn.hpp"
#include "hamon/core/progress.hpp"

namespace hamon::action {

/// Options of EigenJointsClassifier.
struct EigenJointsClassifierOptions {
  EigenJointsOptions features;
  /// Per-class joint selection (seed 6.2): class_joints[c] lists the joints
  /// class c's descriptor uses ("only hands and torso for arm waving"); empty
  /// = every class uses features.joints. With selection, each class has its
  /// own normalisation and PCA, and its video-to-class distance is divided by
  /// the total variance of its normalised features so that classes compare.
  std::vector<std::vector<int>> class_joints;
  /// Views (hamon's extension): several joint subsets, each with its own
  /// eigenJoints model, whose video-to-class distances are fused as
  /// sum over views of D_c / mean over classes of D_c (each view's distances
  /// relative to that view's mean, so views of any dimension compare). Empty =
  /// one view, features.joints. Exclusive with class_joints.
  std::vector<std::vector<int>> views;
  /// Add the left-right mirror image of every training sequence (a person
  /// may use either hand); needs `layout`.
  bool mirror_training = false;
  JointLayout layout = JointLayout::msr20();

  void validate(int joints, int classes) const {
    features.validate(joints);
    if (!class_joints.empty() && int(class_joints.size()) != classes)
      throw ConfigError("EigenJointsClassifierOptions.class_joints", "one joint list per class (" +
                                                                          std::to_string(classes) + ")");
    if (!class_joints.empty() && !views.empty())
      throw ConfigError("EigenJointsClassifierOptions.views", "empty when class_joints is given");
    for (const auto& v : views)
      for (int j : v)
        if (j < 0 || j >= joints) throw ConfigError("EigenJointsClassifierOptions.views", "joint indices in range");
    for (const auto& cj : class_joints)
      for (int j : cj)
        if (j < 0 || j >= joints) throw ConfigError("EigenJointsClassifierOptions.class_joints", "joint indices in range");
    if (mirror_training && layout.joints != joints)
      throw ConfigError("EigenJointsClassifierOptions.layout", "a layout with " + std::to_string(joints) + " joints");
  }
};

/// hamon's tuned settings for 20-joint MSR-style skeletons (docs/action.md
/// gives the effect of each on MSR Action3D): the seed's fcn kept; min-max
/// normalisation; scale by the hip-centre-to-neck distance; hips turned to
/// the x axis about `up`; 20 frames resampled at equal accumulated motion
/// energy; a time coordinate; two joint views (end effectors + hip centre,
/// and adding neck, elbows and ankles) fused. `up` is +y for the real3d
/// files and -y in a camera frame.
[[nodiscard]] inline EigenJointsClassifierOptions tuned_msr20_options(const Eigen::Vector3f& up = {0.f, 1.f, 0.f}) {
  const auto L = JointLayout::msr20();
  EigenJointsClassifierOptions o;
  auto& f = o.features;
  f.fcn = true;
  f.normalisation = Normalisation::minmax;
  f.sampling = TemporalSampling::motion_energy;
  f.frames = 20;
  f.time_weight = 1.f;
  f.scale_from = L.hip_centre;
  f.scale_to = L.neck;
  f.align_from = L.left_hip;
  f.align_to = L.right_hip;
  f.up = up;
  o.views = {{L.hip_centre, L.left_hand, L.right_hand, L.head},
             {L.neck, L.hip_centre, 7, 8, L.left_hand, L.right_hand, L.head, 15, 16}};
  o.layout = L;
  o.layout.up = up;
  return o;
}

/// eigenJoints + NBNN (seed 6.2). Train with fit(); classify with operator().
template <NearestNeighbourBackend Backend = BruteForceNN>
class EigenJointsClassifier {
 public:
  using BackendOptions = typename Backend::Options;

  EigenJointsClassifier() = default;

  /// Trains on repaired, labelled sequences with labels in [0, classes).
  static EigenJointsClassifier fit(std::span<const JointSequence> train, int classes,
                                   const EigenJointsClassifierOptions& opt = {}, const BackendOptions& nn = {},
                                   const Progress& progress = {}) {
    if (train.empty()) throw InputError("EigenJointsClassifier: no training sequences");
    if (classes < 1) throw ConfigError("classes", "at least one class");
    opt.validate(train.front().joints, classes);
    EigenJointsClassifier m;
    m.opt_ = opt;
    m.classes_ = classes;
    std::vector<JointSequence> data(train.begin(), train.end());
    if (opt.mirror_training)
      for (const auto& s : train) data.push_back(mirrored(s, opt.layout));
    m.mean_frames_.assign(std::size_t(classes), 0.0);
    std::vector<int> count(std::size_t(classes), 0);
    for (const auto& s : train) {
      if (s.label < 0 || s.label >= classes)
        throw InputError("EigenJointsClassifier: sequence '" + s.name + "' has label " + std::to_string(s.label) +
                         ", expected [0, " + std::to_string(classes) + ")");
      m.mean_frames_[std::size_t(s.label)] += double(s.frames());
      ++count[std::size_t(s.label)];
    }
    for (int c = 0; c < classes; ++c)
      if (count[std::size_t(c)]) m.mean_frames_[std::size_t(c)] /= count[std::size_t(c)];
    const bool per_class = !opt.class_joints.empty();
    if (per_class) {
      // One descriptor model per distinct joint subset; one view.
      m.class_model_.assign(std::size_t(classes), 0);
      std::map<std::vector<int>, int> seen;
      for (int c = 0; c < classes; ++c) {
        auto fo = opt.features;
        fo.joints = opt.class_joints[std::size_t(c)];
        auto [it, fresh] = seen.emplace(fo.joints, int(m.models_.size()));
        if (fresh) m.models_.push_back(EigenJoints::fit(data, fo));
        m.class_model_[std::size_t(c)] = it->second;
        report(progress, std::size_t(c + 1), std::size_t(2 * classes), "eigenJoints fit");
      }
      m.views_ = 1;
    } else {
      const auto views = opt.views.empty() ? std::vector<std::vector<int>>{opt.features.joints} : opt.views;
      for (const auto& v : views) {
        auto fo = opt.features;
        fo.joints = v;
        m.models_.push_back(EigenJoints::fit(data, fo));
      }
      m.views_ = int(views.size());
    }
    // Class descriptor sets per (view, class).
    m.index_.resize(std::size_t(m.views_));
    m.norm_.assign(std::size_t(classes), 1.f);
    for (int v = 0; v < m.views_; ++v) {
      m.index_[std::size_t(v)].resize(std::size_t(classes));
      for (int c = 0; c < classes; ++c) {
        const auto& model = m.models_[std::size_t(per_class ? m.class_model_[std::size_t(c)] : v)];
        std::vector<Descriptors> parts;
        Eigen::Index rows = 0;
        for (const auto& s : data)
          if (s.label == c) {
            parts.push_back(model(s));
            rows += parts.back().rows();
          }
        if (rows > 0) {
          Descriptors all(rows, model.dimension());
          Eigen::Index r = 0;
          for (const auto& d : parts) { all.middleRows(r, d.rows()) = d; r += d.rows(); }
          m.index_[std::size_t(v)][std::size_t(c)] = std::make_unique<typename Backend::Index>(all, nn);
        }
        if (per_class) m.norm_[std::size_t(c)] = 1.f / std::max(model.total_variance(), 1e-12f);
        report(progress, std::size_t(v * classes + c + 1), std::size_t(m.views_ * classes), "eigenJoints index");
      }
    }
    return m;
  }

  /// Classifies a repaired sequence (any length >= 1 frame).
  [[nodiscard]] Prediction operator()(const JointSequence& s) const {
    HAMON_ASSERT(classes_ > 0, "EigenJointsClassifier used before fit()");
    if (s.frames() == 0) throw InputError("EigenJointsClassifier: sequence '" + s.name + "' has no frames");
    std::vector<Descriptors> q(models_.size());
    for (std::size_t k = 0; k < models_.size(); ++k) q[k] = models_[k](s);
    return classify_descriptors(q);
  }

  /// As operator() restricted to `allowed` classes (others get +inf).
  [[nodiscard]] Prediction classify_among(const JointSequence& s, std::span<const int> allowed) const {
    std::vector<Descriptors> q(models_.size());
    for (std::size_t k = 0; k < models_.size(); ++k) q[k] = models_[k](s);
    return classify_descriptors(q, allowed);
  }

  [[nodiscard]] int classes() const noexcept { return classes_; }
  /// Mean training length (frames) of class c: the streaming segment length (seed 6.2.1).
  [[nodiscard]] double mean_frames(int c) const { return mean_frames_.at(std::size_t(c)); }
  /// The descriptor model of view v (or, with per-class joints, of class v).
  [[nodiscard]] const EigenJoints& model(int v = 0) const {
    return models_.at(class_model_.empty() ? std::size_t(v) : std::size_t(class_model_.at(std::size_t(v))));
  }
  [[nodiscard]] int views() const noexcept { return views_; }
  [[nodiscard]] const EigenJointsClassifierOptions& options() const noexcept { return opt_; }

 private:
  [[nodiscard]] Prediction classify_descriptors(const std::vector<Descriptors>& q, std::span<const int> allowed = {}) const {
    std::vector<int> cls(allowed.begin(), allowed.end());
    if (cls.empty())
      for (int c = 0; c < classes_; ++c) cls.push_back(c);
    for (int c : cls) HAMON_ASSERT(c >= 0 && c < classes_, "class " << c << " of " << classes_);
    Prediction p;
    p.distances.assign(std::size_t(classes_), std::numeric_limits<float>::infinity());
    const bool per_class = !class_model_.empty();
    std::vector<float> sum(std::size_t(classes_), 0.f);
    for (int v = 0; v < views_; ++v) {
      std::vector<float> d(std::size_t(classes_), std::numeric_limits<float>::infinity());
      double mean = 0;
      int n = 0;
      for (int c : cls) {
        const auto& idx = index_[std::size_t(v)][std::size_t(c)];
        if (!idx) continue;
        const auto& qd = q[std::size_t(per_class ? class_model_[std::size_t(c)] : v)];
        d[std::size_t(c)] = idx->nearest_sq(qd).sum() * norm_[std::size_t(c)];
        mean += d[std::size_t(c)];
        ++n;
      }
      // One view: plain NBNN distances. Several: each relative to its mean.
      const float scale = views_ > 1 && n > 0 && mean > 0 ? float(n / mean) : 1.f;
      for (int c : cls) sum[std::size_t(c)] += d[std::size_t(c)] * scale;
    }
    float best = std::numeric_limits<float>::infinity();
    for (int c : cls) {
      p.distances[std::size_t(c)] = sum[std::size_t(c)];
      if (sum[std::size_t(c)] < best) { best = sum[std::size_t(c)]; p.label = c; }
    }
    return p;
  }

  EigenJointsClassifierOptions opt_;
  int classes_ = 0;
  std::vector<EigenJoints> models_;
  std::vector<int> class_model_;
  int views_ = 0;
  std::vector<std::vector<std::unique_ptr<typename Backend::Index>>> index_;  // [view][class]
  std::vector<float> norm_;
  std::vector<double> mean_frames_;
};

}  // namespace hamon::action
