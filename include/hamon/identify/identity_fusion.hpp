#pragma once
/// \file
/// Temporal score fusion of seed 4.2 step e and 8.4.1: a per-frame
/// nearest-neighbour decision with an unknown-person (intruder) threshold,
/// the seed's memory module (a small boost for identities matched in the
/// last few samples), and majority voting over a window of frames.
#include <algorithm>
#include <deque>
#include <limits>
#include <vector>

#include "hamon/core/error.hpp"

namespace hamon::identify {

/// Options of IdentityFusion.
struct IdentityFusionOptions {
  /// A frame matches a person when its nearest signature is closer than this
  /// (descriptor units; dlib's network separates people at about 0.6).
  float match_threshold = 0.55f;
  int window = 10;                ///< frames in the majority vote (seed: 10)
  /// The voted person is reported when it holds more than this fraction of
  /// the frames in the window; otherwise the track is an unknown person.
  float min_vote_fraction = 0.5f;
  bool voting = true;             ///< false: the fused answer is the frame's own
  int memory_length = 20;         ///< frame decisions the memory remembers (0 = no memory)
  /// Distance (descriptor units) taken off a person's distance when all
  /// remembered decisions were that person; proportionally less otherwise.
  float memory_boost = 0.06f;
  void validate() const {
    if (!(match_threshold > 0)) throw ConfigError("match_threshold", "a positive descriptor distance");
    if (window < 1 || window > 1000) throw ConfigError("window", "a frame count in [1, 1000]");
    if (!(min_vote_fraction >= 0 && min_vote_fraction <= 1)) throw ConfigError("min_vote_fraction", "a fraction in [0, 1]");
    if (memory_length < 0 || memory_length > 100000) throw ConfigError("memory_length", "a count in [0, 100000]");
    if (!(memory_boost >= 0 && memory_boost < match_threshold))
      throw ConfigError("memory_boost", "a distance in [0, match_threshold)");
  }
};

/// What one frame contributed and what the track's answer now is.
struct FusedIdentity {
  int frame_person = -1;  ///< this frame's decision, -1 = unknown
  float frame_distance = std::numeric_limits<float>::infinity();  ///< its (memory-boosted) distance
  int person = -1;        ///< fused decision over the window, -1 = unknown person
  int votes = 0;          ///< frames of the window that voted for `person` (or for unknown)
  int frames = 0;         ///< frames in the window
  [[nodiscard]] bool intruder() const noexcept { return person < 0; }
};

/// Fuses per-frame person distances over time. The window belongs to one
/// track (call `new_track` when another person appears); the memory spans
/// tracks, as in the seed, where the robot's household is small.
class IdentityFusion {
 public:
  explicit IdentityFusion(IdentityFusionOptions opt = {}) : opt_(opt) { opt_.validate(); }

  /// Feeds the distances of one frame to every enrolled person (as from
  /// FaceDatabase::person_distances).
  FusedIdentity observe(const std::vector<float>& person_distances) {
    FusedIdentity out;
    const int n = int(person_distances.size());
    std::vector<int> mem_count(std::size_t(n), 0);
    for (int p : memory_)
      if (p >= 0 && p < n) ++mem_count[std::size_t(p)];
    for (int p = 0; p < n; ++p) {
      float d = person_distances[std::size_t(p)];
      if (opt_.memory_length > 0) d -= opt_.memory_boost * float(mem_count[std::size_t(p)]) / float(opt_.memory_length);
      if (d < out.frame_distance) {
        out.frame_distance = d;
        out.frame_person = p;
      }
    }
    if (!(out.frame_distance < opt_.match_threshold)) out.frame_person = -1;
    if (opt_.memory_length > 0 && out.frame_person >= 0) {
      memory_.push_back(out.frame_person);
      while (int(memory_.size()) > opt_.memory_length) memory_.pop_front();
    }
    window_.push_back(out.frame_person);
    while (int(window_.size()) > opt_.window) window_.pop_front();
    if (!opt_.voting) {
      out.person = out.frame_person;
      out.votes = out.frames = 1;
      return out;
    }
    out.frames = int(window_.size());
    std::vector<int> votes(std::size_t(n), 0);
    for (int p : window_)
      if (p >= 0) ++votes[std::size_t(p)];
    int best = -1, best_votes = 0;
    // Ties go to the person seen most recently: the newest frames matter most.
    for (auto it = window_.rbegin(); it != window_.rend(); ++it)
      if (*it >= 0 && votes[std::size_t(*it)] > best_votes) best = *it, best_votes = votes[std::size_t(*it)];
    if (best >= 0 && float(best_votes) > opt_.min_vote_fraction * float(out.frames)) {
      out.person = best;
      out.votes = best_votes;
    } else {
      out.person = -1;
      out.votes = int(std::count(window_.begin(), window_.end(), -1));
    }
    return out;
  }

  /// Forgets the window (a new person entered the view).
  void new_track() { window_.clear(); }
  /// Forgets the memory too.
  void reset() {
    window_.clear();
    memory_.clear();
  }
  [[nodiscard]] const IdentityFusionOptions& options() const noexcept { return opt_; }

 private:
  IdentityFusionOptions opt_;
  std::deque<int> window_, memory_;
};

}  // namespace hamon::identify
