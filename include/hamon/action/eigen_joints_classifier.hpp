#pragma once
/// \file
/// The seed's action classifier (section 6.2): eigenJoints descriptors + NBNN
/// with the video-to-class distance, optional per-class joint selection and
/// optional mirrored training copies. The nearest-neighbour backend is the
/// template parameter.
#include <algorithm>
#include <cstring>
#include <limits>
#include <filesystem>
#include <fstream>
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
  /// Local NBNN (McCann & Lowe, CVPR 2012): a frame's squared distance to a
  /// class is capped at its distance to the (local_k+1)-th nearest class, so
  /// a frame far from a class adds a constant instead of dominating the sum
  /// (a hub class with varied frames, e.g. jogging, then wins less often).
  /// 0 = plain NBNN (the seed).
  int local_k = 0;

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
    if (local_k < 0) throw ConfigError("EigenJointsClassifierOptions.local_k", "0 (off) or a positive class count");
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
    m.descriptors_.assign(std::size_t(m.views_), std::vector<Descriptors>(std::size_t(classes)));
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
          m.descriptors_[std::size_t(v)][std::size_t(c)] = std::move(all);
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

  /// Writes the trained classifier (options, every view's normalisation and
  /// PCA, the class descriptor sets, mean class lengths) to a versioned
  /// binary file (native little-endian). The nearest-neighbour index is
  /// rebuilt on load, so a model saved with one backend loads into any.
  void save(const std::filesystem::path& path) const {
    HAMON_ASSERT(classes_ > 0, "EigenJointsClassifier::save before fit()");
    std::ofstream out(path, std::ios::binary);
    if (!out) throw FileError(path, "cannot open for writing");
    detail::ModelWriter w(out);
    w.bytes(kMagic, sizeof kMagic);
    w.pod(kVersion);
    EigenJoints::write_options(w, opt_.features);
    w.pod(std::uint32_t(opt_.class_joints.size()));
    for (const auto& j : opt_.class_joints) w.ints(j);
    w.pod(std::uint32_t(opt_.views.size()));
    for (const auto& j : opt_.views) w.ints(j);
    w.pod(std::uint8_t(opt_.mirror_training));
    w.pod(std::int32_t(opt_.local_k));
    write_layout(w, opt_.layout);
    w.pod(std::int32_t(classes_));
    w.pod(std::int32_t(views_));
    w.pod(std::uint32_t(models_.size()));
    for (const auto& m : models_) m.write(w);
    w.ints(class_model_);
    for (float x : norm_) w.pod(x);
    for (double x : mean_frames_) w.pod(x);
    for (const auto& per_view : descriptors_)
      for (const auto& d : per_view) w.matrix(d);
    w.bytes(kEnd, sizeof kEnd);
    out.flush();
    if (!out) throw FileError(path, "write failed");
  }

  /// Reads a model written by save(). A missing, truncated, foreign,
  /// wrong-version or inconsistent file throws FileError.
  static EigenJointsClassifier load(const std::filesystem::path& path, const BackendOptions& nn = {}) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw FileError(path, "cannot open the action model");
    std::error_code ec;
    const auto size = std::filesystem::file_size(path, ec);
    if (ec) throw FileError(path, "cannot read the file size: " + ec.message());
    detail::ModelReader r(in, path, size);
    char magic[sizeof kMagic];
    r.bytes(magic, sizeof magic, "magic");
    if (std::memcmp(magic, kMagic, sizeof magic) != 0) r.fail("not a hamon eigenJoints action model (bad magic)");
    const auto version = r.pod<std::uint32_t>("version");
    if (version != kVersion)
      r.fail("action model version " + std::to_string(version) + ", expected " + std::to_string(kVersion));
    EigenJointsClassifier m;
    auto& o = m.opt_;
    o.features = EigenJoints::read_options(r);
    const auto ncj = r.pod<std::uint32_t>("class joint lists");
    if (ncj > r.left() / 4) r.fail("corrupt class joint list count");
    for (std::uint32_t i = 0; i < ncj; ++i) o.class_joints.push_back(r.ints("class joints"));
    const auto nv = r.pod<std::uint32_t>("view count");
    if (nv > r.left() / 4) r.fail("corrupt view count");
    for (std::uint32_t i = 0; i < nv; ++i) o.views.push_back(r.ints("view joints"));
    o.mirror_training = r.boolean("mirror_training");
    o.local_k = r.pod<std::int32_t>("local_k");
    o.layout = read_layout(r);
    m.classes_ = r.pod<std::int32_t>("class count");
    m.views_ = r.pod<std::int32_t>("view count");
    if (m.classes_ < 1 || m.classes_ > 100000 || m.views_ < 1 || m.views_ > 1024) r.fail("corrupt class or view count");
    const auto nm = r.pod<std::uint32_t>("model count");
    if (nm < 1 || nm > 100000) r.fail("corrupt model count");
    for (std::uint32_t i = 0; i < nm; ++i) m.models_.push_back(EigenJoints::read(r));
    m.class_model_ = r.ints("class models");
    const bool per_class = !m.class_model_.empty();
    if (per_class ? (int(m.class_model_.size()) != m.classes_ || m.views_ != 1) : int(nm) != m.views_)
      r.fail("inconsistent views, models and classes");
    for (int k : m.class_model_)
      if (k < 0 || k >= int(nm)) r.fail("corrupt class model index");
    try {
      o.validate(m.models_.front().joints_in(), m.classes_);
    } catch (const ConfigError& e) {
      r.fail(std::string("corrupt classifier options: ") + e.what());
    }
    for (const auto& mm : m.models_)
      if (mm.joints_in() != m.models_.front().joints_in()) r.fail("views with different joint counts");
    m.norm_.resize(std::size_t(m.classes_));
    for (auto& x : m.norm_) x = r.pod<float>("class norms");
    m.mean_frames_.resize(std::size_t(m.classes_));
    for (auto& x : m.mean_frames_) x = r.pod<double>("class lengths");
    m.index_.resize(std::size_t(m.views_));
    m.descriptors_.assign(std::size_t(m.views_), std::vector<Descriptors>(std::size_t(m.classes_)));
    bool any = false;
    for (int v = 0; v < m.views_; ++v) {
      m.index_[std::size_t(v)].resize(std::size_t(m.classes_));
      for (int c = 0; c < m.classes_; ++c) {
        const Eigen::MatrixXf d = r.matrix("class descriptors");
        if (d.rows() == 0) continue;
        const auto& model = m.models_[std::size_t(per_class ? m.class_model_[std::size_t(c)] : v)];
        if (d.cols() != model.dimension()) r.fail("class descriptors of the wrong dimension");
        if (!d.allFinite()) r.fail("non-finite class descriptors");
        Descriptors dd = d;
        m.index_[std::size_t(v)][std::size_t(c)] = std::make_unique<typename Backend::Index>(dd, nn);
        m.descriptors_[std::size_t(v)][std::size_t(c)] = std::move(dd);
        any = true;
      }
    }
    if (!any) r.fail("no class descriptors");
    char end[sizeof kEnd];
    r.bytes(end, sizeof end, "end marker");
    if (std::memcmp(end, kEnd, sizeof end) != 0) r.fail("corrupt end marker");
    if (r.left() != 0) r.fail("trailing bytes after the end marker");
    return m;
  }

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
      std::vector<Eigen::VectorXf> frame_d(static_cast<std::size_t>(classes_));
      for (int c : cls) {
        const auto& idx = index_[std::size_t(v)][std::size_t(c)];
        if (!idx) continue;
        const auto& qd = q[std::size_t(per_class ? class_model_[std::size_t(c)] : v)];
        frame_d[std::size_t(c)] = idx->nearest_sq(qd) * norm_[std::size_t(c)];
      }
      if (opt_.local_k > 0) {
        // Per frame: the (k+1)-th smallest class distance is the cap.
        Eigen::Index T = 0;
        for (int c : cls) T = std::max(T, frame_d[std::size_t(c)].size());
        std::vector<float> col;
        for (Eigen::Index t = 0; t < T; ++t) {
          col.clear();
          for (int c : cls)
            if (frame_d[std::size_t(c)].size()) col.push_back(frame_d[std::size_t(c)](t));
          if (int(col.size()) <= opt_.local_k) continue;
          std::nth_element(col.begin(), col.begin() + opt_.local_k, col.end());
          const float cap = col[std::size_t(opt_.local_k)];
          for (int c : cls)
            if (frame_d[std::size_t(c)].size()) frame_d[std::size_t(c)](t) = std::min(frame_d[std::size_t(c)](t), cap);
        }
      }
      double mean = 0;
      int n = 0;
      for (int c : cls) {
        if (!frame_d[std::size_t(c)].size()) continue;
        d[std::size_t(c)] = frame_d[std::size_t(c)].sum();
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

  static constexpr char kMagic[8] = {'H', 'A', 'M', 'O', 'N', 'E', 'J', '\n'};
  static constexpr std::uint32_t kVersion = 1;
  static constexpr char kEnd[4] = {'E', 'N', 'D', '!'};

  static void write_layout(detail::ModelWriter& w, const JointLayout& l) {
    for (int v : {l.joints, l.head, l.neck, l.torso, l.hip_centre, l.left_hand, l.right_hand, l.left_hip, l.right_hip})
      w.pod(std::int32_t(v));
    std::vector<int> pairs;
    for (auto [a, b] : l.mirror_pairs) pairs.push_back(a), pairs.push_back(b);
    w.ints(pairs);
    for (float v : {l.up.x(), l.up.y(), l.up.z()}) w.pod(v);
    w.pod(std::uint32_t(l.names.size()));
    for (const auto& n : l.names) w.string(n);
  }
  static JointLayout read_layout(detail::ModelReader& r) {
    JointLayout l;
    int* f[] = {&l.joints, &l.head, &l.neck, &l.torso, &l.hip_centre, &l.left_hand, &l.right_hand, &l.left_hip, &l.right_hip};
    for (int* p : f) *p = r.pod<std::int32_t>("layout");
    if (l.joints < 1 || l.joints > 4096) r.fail("corrupt layout joint count");
    const auto pairs = r.ints("layout mirror pairs");
    if (pairs.size() % 2) r.fail("corrupt layout mirror pairs");
    for (std::size_t i = 0; i < pairs.size(); i += 2) {
      if (pairs[i] < 0 || pairs[i] >= l.joints || pairs[i + 1] < 0 || pairs[i + 1] >= l.joints)
        r.fail("corrupt layout mirror pairs");
      l.mirror_pairs.emplace_back(pairs[i], pairs[i + 1]);
    }
    float u[3];
    for (auto& v : u) v = r.pod<float>("layout up");
    l.up = {u[0], u[1], u[2]};
    const auto nn = r.pod<std::uint32_t>("layout names");
    if (nn > 4096) r.fail("corrupt layout name count");
    for (std::uint32_t i = 0; i < nn; ++i) l.names.push_back(r.string("layout name"));
    return l;
  }

  EigenJointsClassifierOptions opt_;
  int classes_ = 0;
  std::vector<EigenJoints> models_;
  std::vector<int> class_model_;
  int views_ = 0;
  std::vector<std::vector<std::unique_ptr<typename Backend::Index>>> index_;  // [view][class]
  std::vector<std::vector<Descriptors>> descriptors_;  // [view][class]: kept for save()
  std::vector<float> norm_;
  std::vector<double> mean_frames_;
};

}  // namespace hamon::action
