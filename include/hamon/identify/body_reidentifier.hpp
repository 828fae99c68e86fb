#pragma once
/// \file
/// Body-based re-identification of seed 4.3: anthropometric and clothing
/// colour features and `cv::ml::SVM`s (a multi-class one-vs-one SVM for the
/// label, one one-vs-rest SVM per person for the scores), trained from a
/// single frame per person and retrained whenever a person is enrolled.
///
/// Feature scaling: one frame per person says nothing about a person's own
/// variation, so features are divided by fixed nominal per-feature noise
/// levels (options below, in metres or saturation units) instead of
/// statistics of the training set. Each enrolled frame is augmented with
/// seeded jittered copies at that noise level, which gives the SVM a
/// margin to learn.
#include <Eigen/Core>
#include <opencv2/ml.hpp>
#include <algorithm>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "hamon/core/error.hpp"
#include "hamon/core/random.hpp"
#include "hamon/identify/anthropometrics.hpp"
#include "hamon/identify/body_colour.hpp"

namespace hamon::identify {

/// What one frame shows of a person.
struct BodySignature {
  std::optional<Anthropometrics> anthropometrics;
  std::optional<BodyColour> colour;
};

/// Which features the re-identifier uses (seed Table 14's three columns).
enum class BodyFeatures { anthropometrics, colour, both };

/// Options of BodyReidentifier.
struct BodyReidentifierOptions {
  BodyFeatures features = BodyFeatures::both;
  float length_noise_m = 0.03f;  ///< nominal per-frame noise of a body length, metres
  float ratio_noise = 0.05f;     ///< of the leg/torso ratio
  float colour_noise = 0.08f;    ///< of a saturation-weighted hue coordinate (saturation units)
  int augment = 15;              ///< jittered copies per enrolled frame
  double svm_c = 10.0;           ///< SVM soft-margin constant
  /// RBF kernel width, 1 / scaled-units^2; 0 = 1 / (8 dim), a kernel about
  /// two noise levels wide per feature, since test frames stray beyond the
  /// nominal noise (other places, other light).
  double rbf_gamma = 0.0;
  /// A prediction scoring below this is "unknown". The default answers the
  /// closed-set question of the seed (always the best person); the
  /// integrated pipeline (seed 4.4) sets e.g. 0 to fall back to the face.
  float min_score = -std::numeric_limits<float>::infinity();
  std::uint64_t seed = 1;        ///< of the augmentation
  void validate() const {
    if (!(length_noise_m > 0) || !(ratio_noise > 0) || !(colour_noise > 0))
      throw ConfigError("length_noise_m/ratio_noise/colour_noise", "positive noise levels");
    if (augment < 0 || augment > 1000) throw ConfigError("augment", "a count in [0, 1000]");
    if (!(svm_c > 0)) throw ConfigError("svm_c", "a positive constant");
    if (!(rbf_gamma >= 0)) throw ConfigError("rbf_gamma", "a kernel width >= 0 (0 = automatic)");
  }
};

/// The answer for one frame.
struct BodyMatch {
  int person = -1;                    ///< best person, -1 = unknown (or nobody enrolled)
  float score = -1e30f;               ///< its SVM decision value (> 0: inside its class)
  std::vector<float> scores;          ///< every person's decision value
  [[nodiscard]] bool known() const noexcept { return person >= 0; }
};

/// Scaled feature vector of a signature, or nothing when a needed part is missing.
[[nodiscard]] inline std::optional<Eigen::VectorXf> body_features(const BodySignature& s,
                                                                  const BodyReidentifierOptions& o) {
  std::vector<float> f;
  if (o.features != BodyFeatures::colour) {
    if (!s.anthropometrics) return std::nullopt;
    const auto a = s.anthropometrics->vector();
    for (int i = 0; i < 5; ++i) f.push_back(a[i] / o.length_noise_m);
    f.push_back(a[5] / o.ratio_noise);
  }
  if (o.features != BodyFeatures::anthropometrics) {
    if (!s.colour) return std::nullopt;
    // Hue is an angle and means little for grey clothes: each mode becomes
    // (sat cos h, sat sin h, sat).
    for (const HueSatMode& m : {s.colour->torso[0], s.colour->torso[1], s.colour->legs}) {
      const float h = m.hue_deg * float(M_PI) / 180.0f;
      f.push_back(m.saturation * std::cos(h) / o.colour_noise);
      f.push_back(m.saturation * std::sin(h) / o.colour_noise);
      f.push_back(m.saturation / o.colour_noise);
    }
  }
  return Eigen::Map<Eigen::VectorXf>(f.data(), Eigen::Index(f.size()));
}

/// One-vs-rest SVM re-identifier over enrolled persons.
class BodyReidentifier {
 public:
  explicit BodyReidentifier(BodyReidentifierOptions opt = {}) : opt_(opt) { opt_.validate(); }

  /// Enrols (or re-enrols, replacing the old frame) `name` from one frame
  /// and retrains. Returns the person's index. Throws InputError when the
  /// signature lacks the features in use.
  int enrol(const std::string& name, const BodySignature& s) {
    const auto f = body_features(s, opt_);
    if (!f) throw InputError("BodyReidentifier::enrol: the signature of '" + name + "' lacks the features in use");
    int i = find(name);
    if (i < 0) {
      names_.push_back(name);
      samples_.push_back(*f);
      i = int(names_.size()) - 1;
    } else {
      samples_[std::size_t(i)] = *f;
    }
    retrain();
    return i;
  }

  /// Predicts who `s` is. With one person enrolled there is no "rest" to
  /// train against: the score is then 1 - distance / (3 sqrt(dim)) in
  /// scaled units (> 0 within three noise levels per feature).
  [[nodiscard]] BodyMatch operator()(const BodySignature& s) const {
    BodyMatch m;
    const auto f = body_features(s, opt_);
    if (!f || names_.empty()) return m;
    if (names_.size() == 1) {
      const float d = (*f - samples_[0]).norm();
      m.scores = {1.0f - d / (3.0f * std::sqrt(float(f->size())))};
    } else {
      cv::Mat x(1, int(f->size()), CV_32F);
      for (int j = 0; j < x.cols; ++j) x.at<float>(0, j) = (*f)[j];
      for (std::size_t p = 0; p < svms_.size(); ++p)
        m.scores.push_back(sign_[p] * svms_[p]->predict(x, cv::noArray(), cv::ml::StatModel::RAW_OUTPUT));
      // The label comes from the one-vs-one multi-class SVM (pairwise votes
      // do not compare uncalibrated one-vs-rest margins); the score is that
      // person's one-vs-rest margin.
      m.person = std::clamp(int(std::lround(multi_->predict(x))), 0, int(names_.size()) - 1);
      m.score = m.scores[std::size_t(m.person)];
    }
    if (names_.size() == 1) m.person = 0, m.score = m.scores[0];
    if (!(m.score >= opt_.min_score)) m.person = -1;
    return m;
  }

  [[nodiscard]] int find(const std::string& name) const {
    for (std::size_t i = 0; i < names_.size(); ++i)
      if (names_[i] == name) return int(i);
    return -1;
  }
  [[nodiscard]] std::size_t size() const noexcept { return names_.size(); }
  [[nodiscard]] const std::string& name(int i) const { return names_.at(std::size_t(i)); }
  [[nodiscard]] const BodyReidentifierOptions& options() const noexcept { return opt_; }
  void clear() {
    names_.clear();
    samples_.clear();
    svms_.clear();
    sign_.clear();
    multi_.release();
  }

 private:
  void retrain() {
    svms_.clear();
    sign_.clear();
    if (names_.size() < 2) return;
    const int dim = int(samples_[0].size()), per = opt_.augment + 1, n = int(names_.size()) * per;
    cv::Mat X(n, dim, CV_32F);
    std::vector<int> owner(static_cast<std::size_t>(n), 0);
    Rng rng(opt_.seed);
    for (int p = 0, row = 0; p < int(names_.size()); ++p)
      for (int k = 0; k < per; ++k, ++row) {
        owner[std::size_t(row)] = p;
        for (int j = 0; j < dim; ++j)
          X.at<float>(row, j) = samples_[std::size_t(p)][j] + (k == 0 ? 0.0f : float(rng.normal()));
      }
    auto make_svm = [&] {
      auto svm = cv::ml::SVM::create();
      svm->setType(cv::ml::SVM::C_SVC);
      svm->setKernel(cv::ml::SVM::RBF);
      svm->setC(opt_.svm_c);
      svm->setGamma(opt_.rbf_gamma > 0 ? opt_.rbf_gamma : 1.0 / (8.0 * dim));
      svm->setTermCriteria(cv::TermCriteria(cv::TermCriteria::MAX_ITER + cv::TermCriteria::EPS, 1000, 1e-6));
      return svm;
    };
    {
      cv::Mat y(n, 1, CV_32S);
      for (int r = 0; r < n; ++r) y.at<int>(r, 0) = owner[std::size_t(r)];
      multi_ = make_svm();
      multi_->train(X, cv::ml::ROW_SAMPLE, y);
    }
    for (int p = 0; p < int(names_.size()); ++p) {
      cv::Mat y(n, 1, CV_32S);
      for (int r = 0; r < n; ++r) y.at<int>(r, 0) = owner[std::size_t(r)] == p ? 1 : -1;
      auto svm = make_svm();
      svm->train(X, cv::ml::ROW_SAMPLE, y);
      // OpenCV's raw output sign depends on the label order it met first:
      // orient it so that the person's own frame scores positive.
      cv::Mat own = X.row(p * per);
      const float raw = svm->predict(own, cv::noArray(), cv::ml::StatModel::RAW_OUTPUT);
      sign_.push_back(raw >= 0 ? 1.0f : -1.0f);
      svms_.push_back(svm);
    }
  }

  BodyReidentifierOptions opt_;
  std::vector<std::string> names_;
  std::vector<Eigen::VectorXf> samples_;
  std::vector<cv::Ptr<cv::ml::SVM>> svms_;
  cv::Ptr<cv::ml::SVM> multi_;
  std::vector<float> sign_;
};

}  // namespace hamon::identify
