#pragma once
/// \file
/// Naive-Bayes nearest-neighbour classification with the video-to-class
/// distance (Boiman et al. 2008; Yang & Tian 2012; seed section 6.2): a test
/// sequence's distance to class c is the sum over its frames of the squared
/// distance from the frame's descriptor to the nearest descriptor of class c;
/// the class with the smallest distance wins. The nearest-neighbour search is
/// the template parameter (BruteForceNN, NanoflannNN, FlannNN).
#include <algorithm>
#include <span>
#include <string>
#include <vector>

#include "hamon/action/eigen_joints.hpp"
#include "hamon/action/nearest_neighbour.hpp"

namespace hamon::action {

/// Classification result: the winning class and the distance to every class.
struct Prediction {
  int label = -1;
  std::vector<float> distances;  ///< per class; +inf for a class without training data
  /// Distance ratio of the best to the second-best class (in [0, 1], small = confident).
  [[nodiscard]] float ratio() const {
    if (distances.size() < 2 || label < 0) return 1.f;
    float second = std::numeric_limits<float>::infinity();
    for (std::size_t c = 0; c < distances.size(); ++c)
      if (int(c) != label) second = std::min(second, distances[c]);
    return second > 0 ? distances[std::size_t(label)] / second : 1.f;
  }
};

/// One nearest-neighbour index per class over its training descriptors.
template <NearestNeighbourBackend Backend = BruteForceNN>
class Nbnn {
 public:
  using Options = typename Backend::Options;

  Nbnn() = default;
  /// `per_class[c]` holds the training descriptors (rows) of class c; a class may be empty.
  Nbnn(std::span<const Descriptors> per_class, const Options& opt = {}) {
    bool any = false;
    for (const auto& d : per_class) {
      if (d.rows() > 0) {
        indices_.emplace_back(std::make_unique<typename Backend::Index>(d, opt));
        any = true;
      } else {
        indices_.emplace_back(nullptr);
      }
    }
    if (!any) throw InputError("NBNN: no training descriptors in any class");
  }

  /// Video-to-class distance of `q` (frames x dimension) to class c.
  [[nodiscard]] float distance(const Descriptors& q, int c) const {
    HAMON_ASSERT(c >= 0 && c < classes(), "class " << c << " of " << classes());
    const auto& idx = indices_[std::size_t(c)];
    if (!idx) return std::numeric_limits<float>::infinity();
    return idx->nearest_sq(q).sum();
  }
  [[nodiscard]] Prediction operator()(const Descriptors& q) const {
    if (q.rows() == 0) throw InputError("NBNN: a query sequence without descriptors");
    Prediction p;
    p.distances.resize(std::size_t(classes()));
    float best = std::numeric_limits<float>::infinity();
    for (int c = 0; c < classes(); ++c) {
      p.distances[std::size_t(c)] = distance(q, c);
      if (p.distances[std::size_t(c)] < best) { best = p.distances[std::size_t(c)]; p.label = c; }
    }
    return p;
  }
  [[nodiscard]] int classes() const noexcept { return int(indices_.size()); }

 private:
  std::vector<std::unique_ptr<typename Backend::Index>> indices_;
};

}  // namespace hamon::action
