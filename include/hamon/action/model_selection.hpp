#pragma once
/// \file
/// Choosing EigenJointsClassifier settings without the test set (seed section
/// 6.2 / 8.6 protocols): every candidate is scored by leave-one-subject-out
/// cross-validation over the TRAINING sequences only, and the best one (the
/// earliest on ties, so the list's order is the prior) is refitted on all of
/// them. The eval programs apply the same candidate list to every protocol.
#include <algorithm>
#include <set>
#include <span>
#include <string>
#include <vector>

#include "hamon/action/eigen_joints_classifier.hpp"

namespace hamon::action {

/// A named candidate configuration.
struct NamedOptions {
  std::string name;
  EigenJointsClassifierOptions options;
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
      const auto clf = EigenJointsClassifier<Backend>::fit(tr, classes, candidates[k].options);
      for (const auto& s : te) r.correct[k] += clf(s).label == s.label;
    }
  }
  r.best = int(std::max_element(r.correct.begin(), r.correct.end()) - r.correct.begin());  // first maximum
  return r;
}

/// The candidates hamon selects among on 20-joint MSR-style skeletons: the
/// tuned settings first (the prior on ties), then single changes of them
/// (extra joint views, temporal resolution, time weight, PCA size,
/// normalisation, mirrored training copies, local NBNN). `up` as in
/// tuned_msr20_options().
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
  return c;
}

}  // namespace hamon::action
