#pragma once
/// \file
/// People tracking from leg detections (seed 3.6): legs are paired into
/// people, and every person carries a constant-velocity Kalman filter
/// (state x, y, vx, vy in metres and m/s) with Mahalanobis gating and track
/// management: a track is born tentative from an unmatched leg pair (or a
/// lone leg), is confirmed once its evidence is strong enough, and dies
/// after `max_coast_s` seconds without an update (tentative tracks after
/// `tentative_coast_s`).
///
/// Confirmation (`ConfirmRule::score`, the default) needs `confirm_hits`
/// updates and enough evidence from them, in the manner of a sequential
/// likelihood-ratio test: a leg counts its log-odds `log(p / (1 - p))`
/// (with classes weighted to equal total weight in training, as
/// `LegClassifier::train` does by default, the forest's odds estimate the
/// likelihood ratio of leg to non-leg) plus `leg_evidence_bias` (1.5), a lone leg
/// pays `lone_leg_penalty` (2.5), and the sum must reach `confirm_score` (7). A pair
/// always brings at least 2 x 1.5 = 3, so a person seen on both legs is
/// confirmed after three scans as with the hits rule; a track that lone
/// legs update (one leg hidden, or a clutter leg) needs confident ones, and
/// a lone leg may start a track (its partner hidden) but confirms it only
/// when it is confident and lasts. `ConfirmRule::hits` is the earlier rule:
/// `confirm_hits` updates of any kind. For a forest trained without class
/// weights the odds are not likelihood ratios: measure both rules there
/// (docs/legs.md: with the features before v3 the score rule then lost
/// every person; with v3 it is the better one).
#include <Eigen/Core>
#include <Eigen/Cholesky>

#include <algorithm>
#include <cmath>
#include <span>
#include <vector>

#include "hamon/core/error.hpp"
#include "hamon/detect/leg_detector.hpp"

namespace hamon::detect {

/// Tracker options.
struct PeopleTrackerOptions {
  double pair_max_m = 0.8;          ///< two legs closer than this form a person
  double accel_sigma = 2.0;         ///< process noise: white acceleration, m/s^2
  double pair_sigma_m = 0.10;       ///< measurement noise of a leg pair's midpoint, m
  double single_sigma_m = 0.25;     ///< measurement noise of a lone leg (and a track born from one), m
  double gate_chi2 = 9.21;          ///< gate on the squared Mahalanobis distance (99 % for 2 dof)
  enum class ConfirmRule { score, hits };
  ConfirmRule confirm_rule = ConfirmRule::score;  ///< how a tentative track is confirmed (see the file comment)
  double confirm_score = 7.0;       ///< score rule: ... and the summed evidence reaches this
  double leg_evidence_bias = 1.5;   ///< score rule: a leg's evidence is its log-odds plus this
  double lone_leg_penalty = 2.5;    ///< score rule: subtracted from a lone leg's evidence (a person shows two)
  bool lone_leg_births = true;      ///< a lone leg may start a tentative track (use_hits_rule() turns it off)
  int confirm_hits = 3;             ///< both rules: updates to confirm a track
  double max_coast_s = 1.0;         ///< a confirmed track dies after this long without an update
  double tentative_coast_s = 0.3;   ///< a tentative track dies after this long without an update
  double initial_speed_sigma = 1.0; ///< initial velocity uncertainty, m/s
  /// The earlier tracker: confirmed after `confirm_hits` updates of any kind,
  /// and only leg pairs start tracks. Returns *this.
  PeopleTrackerOptions& use_hits_rule() {
    confirm_rule = ConfirmRule::hits;
    lone_leg_births = false;
    return *this;
  }
  void validate() const {
    if (!(pair_max_m > 0)) throw ConfigError("pair_max_m", "positive metres");
    if (!(accel_sigma > 0 && pair_sigma_m > 0 && single_sigma_m > 0)) throw ConfigError("accel_sigma/pair_sigma_m/single_sigma_m", "positive");
    if (!(gate_chi2 > 0)) throw ConfigError("gate_chi2", "positive");
    if (confirm_hits < 1) throw ConfigError("confirm_hits", ">= 1");
    if (!std::isfinite(confirm_score) || !std::isfinite(leg_evidence_bias) || !std::isfinite(lone_leg_penalty))
      throw ConfigError("confirm_score/leg_evidence_bias/lone_leg_penalty", "finite");
    if (!(max_coast_s > 0 && tentative_coast_s > 0)) throw ConfigError("max_coast_s/tentative_coast_s", "positive seconds");
  }
};

/// One tracked person.
struct PersonTrack {
  int id = 0;
  Eigen::Vector4d state = Eigen::Vector4d::Zero();        ///< x, y (m), vx, vy (m/s)
  Eigen::Matrix4d covariance = Eigen::Matrix4d::Identity();
  int hits = 0;
  double score = 0;  ///< summed evidence of its updates (PeopleTrackerOptions::ConfirmRule::score)
  bool confirmed = false;
  double born_s = 0, last_update_s = 0;
  [[nodiscard]] Eigen::Vector2d position() const { return state.head<2>(); }
  [[nodiscard]] Eigen::Vector2d velocity() const { return state.tail<2>(); }
};

/// A person measurement: a leg pair's midpoint or a lone leg.
struct PersonMeasurement {
  Eigen::Vector2d position;
  bool pair = true;
  double log_odds = 0;  ///< sum of its legs' log(p / (1 - p)), p clamped to [0.01, 0.99]
};

/// A leg probability as log-odds, clamped to [0.01, 0.99] (forests say 1.0).
[[nodiscard]] inline double leg_log_odds(double p) {
  p = std::clamp(std::isfinite(p) ? p : 0.5, 0.01, 0.99);
  return std::log(p / (1 - p));
}

/// Pairs legs greedily by distance (closest pairs first); unpaired legs are
/// lone measurements. A leg with a non-finite position is no measurement.
inline std::vector<PersonMeasurement> pair_legs(std::span<const LegDetection> legs, double pair_max_m) {
  struct P { double d; std::size_t i, j; };
  std::vector<P> pairs;
  std::vector<bool> used(legs.size(), false);
  for (std::size_t i = 0; i < legs.size(); ++i) used[i] = !legs[i].position.allFinite();
  for (std::size_t i = 0; i < legs.size(); ++i)
    for (std::size_t j = i + 1; j < legs.size(); ++j)
      if (const double d = (legs[i].position - legs[j].position).norm(); !used[i] && !used[j] && d <= pair_max_m) pairs.push_back({d, i, j});
  std::sort(pairs.begin(), pairs.end(), [](const P& a, const P& b) { return a.d < b.d; });
  std::vector<PersonMeasurement> out;
  for (const auto& p : pairs) {
    if (used[p.i] || used[p.j]) continue;
    used[p.i] = used[p.j] = true;
    out.push_back({0.5 * (legs[p.i].position + legs[p.j].position), true,
                   leg_log_odds(legs[p.i].probability) + leg_log_odds(legs[p.j].probability)});
  }
  for (std::size_t i = 0; i < legs.size(); ++i)
    if (!used[i]) out.push_back({legs[i].position, false, leg_log_odds(legs[i].probability)});
  return out;
}

/// Multi-person tracker over leg detections in a fixed frame.
class PeopleTracker {
 public:
  explicit PeopleTracker(PeopleTrackerOptions opt = {}) : opt_(opt) { opt_.validate(); }

  /// Advances all tracks to time `t_s` and updates them with the legs of one
  /// (merged) scan. Returns the confirmed tracks.
  std::vector<PersonTrack> update(double t_s, std::span<const LegDetection> legs) {
    if (!std::isfinite(t_s)) throw InputError("PeopleTracker::update: time must be finite");
    if (has_time_ && t_s < time_s_) throw InputError("PeopleTracker::update: time went backwards");
    const double dt = has_time_ ? t_s - time_s_ : 0.0;
    time_s_ = t_s;
    has_time_ = true;
    for (auto& tr : tracks_) predict(tr, dt);
    auto meas = pair_legs(legs, opt_.pair_max_m);
    // Greedy global-nearest assignment on the gated Mahalanobis distance.
    struct C { double d2; std::size_t t, m; };
    std::vector<C> cand;
    for (std::size_t t = 0; t < tracks_.size(); ++t)
      for (std::size_t m = 0; m < meas.size(); ++m) {
        const double d2 = mahalanobis2(tracks_[t], meas[m]);
        if (d2 <= opt_.gate_chi2) cand.push_back({d2 + (meas[m].pair ? 0.0 : 1.0), t, m});
      }
    std::sort(cand.begin(), cand.end(), [](const C& a, const C& b) { return a.d2 < b.d2; });
    std::vector<bool> track_used(tracks_.size(), false), meas_used(meas.size(), false);
    for (const auto& c : cand) {
      if (track_used[c.t] || meas_used[c.m]) continue;
      track_used[c.t] = meas_used[c.m] = true;
      correct(tracks_[c.t], meas[c.m]);
    }
    // Births from unmatched pairs (and lone legs).
    for (std::size_t m = 0; m < meas.size(); ++m) {
      if (meas_used[m] || (!meas[m].pair && !opt_.lone_leg_births)) continue;
      PersonTrack tr;
      tr.id = next_id_++;
      tr.state << meas[m].position, 0, 0;
      tr.covariance.setZero();
      const double s = meas[m].pair ? opt_.pair_sigma_m : opt_.single_sigma_m;
      tr.covariance.topLeftCorner<2, 2>().diagonal().setConstant(s * s);
      tr.covariance.bottomRightCorner<2, 2>().diagonal().setConstant(opt_.initial_speed_sigma * opt_.initial_speed_sigma);
      tr.hits = 1;
      tr.score = evidence(meas[m]);
      tr.confirmed = confirmable(tr);
      tr.born_s = tr.last_update_s = t_s;
      tracks_.push_back(tr);
    }
    // Deaths.
    std::erase_if(tracks_, [&](const PersonTrack& tr) {
      return t_s - tr.last_update_s > (tr.confirmed ? opt_.max_coast_s : opt_.tentative_coast_s);
    });
    return confirmed();
  }
  [[nodiscard]] std::vector<PersonTrack> confirmed() const {
    std::vector<PersonTrack> out;
    for (const auto& t : tracks_)
      if (t.confirmed) out.push_back(t);
    return out;
  }
  [[nodiscard]] const std::vector<PersonTrack>& all_tracks() const noexcept { return tracks_; }

 private:
  [[nodiscard]] double evidence(const PersonMeasurement& m) const {
    return m.log_odds + (m.pair ? 2 * opt_.leg_evidence_bias : opt_.leg_evidence_bias - opt_.lone_leg_penalty);
  }
  [[nodiscard]] bool confirmable(const PersonTrack& tr) const {
    return tr.hits >= opt_.confirm_hits && (opt_.confirm_rule == PeopleTrackerOptions::ConfirmRule::hits || tr.score >= opt_.confirm_score);
  }
  void predict(PersonTrack& tr, double dt) const {
    if (dt <= 0) return;
    Eigen::Matrix4d F = Eigen::Matrix4d::Identity();
    F(0, 2) = F(1, 3) = dt;
    const double q = opt_.accel_sigma * opt_.accel_sigma;
    Eigen::Matrix4d Q = Eigen::Matrix4d::Zero();
    const double dt2 = dt * dt, dt3 = dt2 * dt / 2, dt4 = dt2 * dt2 / 4;
    for (int k = 0; k < 2; ++k) {
      Q(k, k) = dt4 * q;
      Q(k, k + 2) = Q(k + 2, k) = dt3 * q;
      Q(k + 2, k + 2) = dt2 * q;
    }
    tr.state = F * tr.state;
    tr.covariance = F * tr.covariance * F.transpose() + Q;
  }
  [[nodiscard]] Eigen::Matrix2d innovation_cov(const PersonTrack& tr, const PersonMeasurement& m) const {
    const double s = m.pair ? opt_.pair_sigma_m : opt_.single_sigma_m;
    return tr.covariance.topLeftCorner<2, 2>() + Eigen::Matrix2d::Identity() * (s * s);
  }
  [[nodiscard]] double mahalanobis2(const PersonTrack& tr, const PersonMeasurement& m) const {
    const Eigen::Vector2d r = m.position - tr.position();
    return r.dot(innovation_cov(tr, m).ldlt().solve(r));
  }
  void correct(PersonTrack& tr, const PersonMeasurement& m) const {
    const Eigen::Matrix2d S = innovation_cov(tr, m);
    const Eigen::Matrix<double, 4, 2> K = tr.covariance.leftCols<2>() * S.inverse();
    tr.state += K * (m.position - tr.position());
    tr.covariance = (Eigen::Matrix4d::Identity() - K * Eigen::Matrix<double, 2, 4>::Identity()) * tr.covariance;
    tr.covariance = 0.5 * (tr.covariance + tr.covariance.transpose());
    ++tr.hits;
    tr.score += evidence(m);
    tr.last_update_s = time_s_;
    if (confirmable(tr)) tr.confirmed = true;
  }

  PeopleTrackerOptions opt_;
  std::vector<PersonTrack> tracks_;
  double time_s_ = 0;
  bool has_time_ = false;
  int next_id_ = 1;
};

}  // namespace hamon::detect
