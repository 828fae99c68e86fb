#pragma once
/// \file
/// Choosing EigenJointsClassifier settings without the test set (seed section
/// 6.2 / 8.6 protocols): every candidate is scored by leave-one-subject-out
/// cross-validation over the TRAINING sequences only, and the best one (the
/// earliest on ties, so the list's order is the prior) is refitted on all of
/// them. The eval programs apply the same candidate list to every protocol.
///
/// A candidate is one of three classifier families (CandidateKind): eigenJoints
/// + NBNN (the seed's), relative joint positions + Fourier temporal pyramid +
/// linear SVMs (Wang et al. 2012, fourier_pyramid.hpp), or the fusion of the
/// two; CandidateClassifier fits and applies any of them.
#include <algorithm>
#include <cmath>
#include <set>
#include <span>
#include <string>
#include <vector>

#include "hamon/action/eigen_joints_classifier.hpp"
#include "hamon/action/fourier_pyramid.hpp"

namespace hamon::action {

/// Which classifier family a candidate is.
enum class CandidateKind {
  nbnn,     ///< EigenJointsClassifier with `options` (the seed's method)
  ftp_svm,  ///< FtpSvmClassifier with `ftp`
  fusion,   ///< both; per class the sum of their z-scored class scores (below)
};

/// A named candidate configuration. `options` is used by nbnn and fusion,
/// `ftp` by ftp_svm and fusion.
struct NamedOptions {
  std::string name;
  EigenJointsClassifierOptions options;
  CandidateKind kind = CandidateKind::nbnn;
  FtpSvmOptions ftp = {};
  /// Fusion: weight of the SVM's standardised scores (NBNN's weigh 1).
  float fusion_weight = 1.f;
};

/// Any candidate's classifier (a SequenceClassifier). Fusion: each member's
/// class distances (NBNN's video-to-class distances, the SVM's negated
/// decision values) are standardised over the classes compared (zero mean,
/// unit standard deviation), so neither family's scale dominates, and summed,
/// the SVM's weighted by NamedOptions::fusion_weight (candidates with
/// different weights are compared by the inner cross-validation, never on
/// test data); the smallest sum wins.
template <NearestNeighbourBackend Backend = BruteForceNN>
class CandidateClassifier {
 public:
  CandidateClassifier() = default;

  static CandidateClassifier fit(std::span<const JointSequence> train, int classes, const NamedOptions& c,
                                 const typename Backend::Options& nn = {}) {
    CandidateClassifier m;
    m.kind_ = c.kind;
    if (!(c.fusion_weight >= 0) || !std::isfinite(c.fusion_weight))
      throw ConfigError("NamedOptions.fusion_weight", "a finite non-negative weight");
    m.w_ = c.fusion_weight;
    if (c.kind != CandidateKind::ftp_svm) m.nbnn_ = EigenJointsClassifier<Backend>::fit(train, classes, c.options, nn);
    if (c.kind != CandidateKind::nbnn) m.ftp_ = FtpSvmClassifier::fit(train, classes, c.ftp);
    return m;
  }

  [[nodiscard]] Prediction operator()(const JointSequence& s) const { return classify_among(s, {}); }

  [[nodiscard]] Prediction classify_among(const JointSequence& s, std::span<const int> allowed) const {
    if (kind_ == CandidateKind::nbnn) return nbnn_.classify_among(s, allowed);
    if (kind_ == CandidateKind::ftp_svm) return ftp_.classify_among(s, allowed);
    const auto a = nbnn_.classify_among(s, allowed), b = ftp_.classify_among(s, allowed);
    Prediction p;
    p.distances.assign(a.distances.size(), std::numeric_limits<float>::infinity());
    const auto za = standardised(a.distances), zb = standardised(b.distances);
    float best = std::numeric_limits<float>::infinity();
    for (std::size_t k = 0; k < p.distances.size(); ++k) {
      if (!std::isfinite(za[k]) || !std::isfinite(zb[k])) continue;
      p.distances[k] = za[k] + w_ * zb[k];
      if (p.distances[k] < best) { best = p.distances[k]; p.label = int(k); }
    }
    return p;
  }

  [[nodiscard]] int classes() const { return kind_ == CandidateKind::ftp_svm ? ftp_.classes() : nbnn_.classes(); }
  [[nodiscard]] double mean_frames(int c) const {
    return kind_ == CandidateKind::ftp_svm ? ftp_.mean_frames(c) : nbnn_.mean_frames(c);
  }
  [[nodiscard]] CandidateKind kind() const noexcept { return kind_; }

 private:
  // (d - mean) / std over the finite entries; infinite ones stay infinite.
  static std::vector<float> standardised(const std::vector<float>& d) {
    double sum = 0, sq = 0;
    int n = 0;
    for (float x : d)
      if (std::isfinite(x)) { sum += x; sq += double(x) * x; ++n; }
    std::vector<float> z(d.size(), std::numeric_limits<float>::infinity());
    if (n == 0) return z;
    const double mean = sum / n, sd = std::sqrt(std::max(sq / n - mean * mean, 0.0));
    for (std::size_t k = 0; k < d.size(); ++k)
      if (std::isfinite(d[k])) z[k] = sd > 0 ? float((d[k] - mean) / sd) : 0.f;
    return z;
  }

  CandidateKind kind_ = CandidateKind::nbnn;
  float w_ = 1.f;
  EigenJointsClassifier<Backend> nbnn_;
  FtpSvmClassifier ftp_;
};

/// Scores of a selection: correct counts per candidate over the inner folds.
struct SelectionResult {
  int best = 0;
  std::vector<int> correct;  ///< per candidate, summed over the inner folds
  int total = 0;             ///< inner test sequences (the same for every candidate)
};

/// Leave-one-subject-out over the subjects of `train` (sequence.subject,
/// which must be known and take at least 2 values): each candidate is trained
/// on all but one subject and tested on that subject. Throws InputError when
/// there are fewer than two subjects, ConfigError for an empty candidate list.
template <NearestNeighbourBackend Backend = BruteForceNN>
[[nodiscard]] SelectionResult select_by_subject_cv(std::span<const JointSequence> train, int classes,
                                                   std::span<const NamedOptions> candidates) {
  if (candidates.empty()) throw ConfigError("select_by_subject_cv candidates", "at least one candidate");
  std::set<int> subjects;
  for (const auto& s : train) {
    if (s.subject < 0) throw InputError("select_by_subject_cv: sequence '" + s.name + "' has no subject");
    subjects.insert(s.subject);
  }
  if (subjects.size() < 2) throw InputError("select_by_subject_cv: fewer than two training subjects");
  SelectionResult r;
  r.correct.assign(candidates.size(), 0);
  for (int held : subjects) {
    std::vector<JointSequence> tr, te;
    for (const auto& s : train) (s.subject == held ? te : tr).push_back(s);
    r.total += int(te.size());
    for (std::size_t k = 0; k < candidates.size(); ++k) {
      const auto clf = CandidateClassifier<Backend>::fit(tr, classes, candidates[k]);
      for (const auto& s : te) r.correct[k] += clf(s).label == s.label;
    }
  }
  r.best = int(std::max_element(r.correct.begin(), r.correct.end()) - r.correct.begin());  // first maximum
  return r;
}

/// The candidates hamon selects among on 20-joint MSR-style skeletons: the
/// tuned settings first (the prior on ties), then single changes of them
/// (extra joint views, temporal resolution, time weight, PCA size,
/// normalisation, mirrored training copies, local NBNN), then the second
/// family, relative joint positions + Fourier temporal pyramid + linear SVM
/// (msr20_ftp_options()), alone and fused with the tuned and "+arm view"
/// NBNN settings. `up` as in tuned_msr20_options().
[[nodiscard]] inline std::vector<NamedOptions> msr20_candidates(const Eigen::Vector3f& up = {0.f, 1.f, 0.f}) {
  const auto base = tuned_msr20_options(up);
  const auto L = JointLayout::msr20();
  std::vector<NamedOptions> c;
  c.push_back({"tuned", base});
  auto v = base;
  v.views.push_back({L.neck, L.hip_centre, 7, 8, 9, 10, L.left_hand, L.right_hand, L.head});
  c.push_back({"+arm view", v});
  v = base;
  v.views.push_back({L.hip_centre, 13, 14, 15, 16, 17, 18, L.left_hand, L.right_hand});
  c.push_back({"+leg view", v});
  v = base;
  v.views.push_back({});
  c.push_back({"+all-joint view", v});
  v = base;
  v.features.frames = 30;
  c.push_back({"30 frames", v});
  v = base;
  v.features.time_weight = 0.5f;
  c.push_back({"time weight 0.5", v});
  v = base;
  v.features.time_weight = 2.f;
  c.push_back({"time weight 2", v});
  v = base;
  v.features.pca_components = 32;
  c.push_back({"PCA 32", v});
  v = base;
  v.features.normalisation = Normalisation::zscore;
  c.push_back({"z-score", v});
  v = base;
  v.mirror_training = true;
  c.push_back({"mirrored training", v});
  v = base;
  v.local_k = 2;
  c.push_back({"local NBNN k 2", v});
  v = base;
  v.local_k = 5;
  c.push_back({"local NBNN k 5", v});
  // The second family (Wang et al. 2012) with the literature's settings.
  const auto ftp = msr20_ftp_options(up);
  c.push_back({"FTP + SVM", base, CandidateKind::ftp_svm, ftp});
  auto soft = ftp;
  soft.svm.C = 0.1;
  c.push_back({"FTP + SVM C 0.1", base, CandidateKind::ftp_svm, soft});
  auto hard = ftp;
  hard.svm.C = 10;
  c.push_back({"FTP + SVM C 10", base, CandidateKind::ftp_svm, hard});
  // Fusions with the SVM's scores at equal, half and quarter weight.
  const auto arm = c[1].options;
  for (float w : {1.f, 0.5f, 0.25f}) {
    const std::string tag = w == 1.f ? "" : w == 0.5f ? " w 0.5" : " w 0.25";
    c.push_back({"tuned + FTP" + tag, base, CandidateKind::fusion, ftp, w});
    c.push_back({"+arm view + FTP" + tag, arm, CandidateKind::fusion, ftp, w});
  }
  return c;
}

}  // namespace hamon::action
