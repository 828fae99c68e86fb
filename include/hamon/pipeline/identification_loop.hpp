#pragma once
/// \file
/// The integrated identification of seed 4.4: a person seen by the robot is
/// first compared by body and clothing colour (4.3) with the temporary
/// database of people identified earlier that day; when that fails, the face
/// is identified (4.2); a face that names an enrolled person creates (or
/// renews) that person's body/colour model, so the next frames are
/// identified by the body even from behind; a face that matches nobody
/// raises an unknown-person alert.
///
/// The body/colour database is temporary because clothes change: models
/// expire after `body_model_lifetime_s` seconds and are then learnt again
/// from the face. Components are template parameters (the re-identifier and
/// the face identifier), so either can be swapped at compile time.
#include <algorithm>
#include <cmath>
#include <concepts>
#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "hamon/core/error.hpp"
#include "hamon/core/image.hpp"
#include "hamon/core/intrinsics.hpp"
#include "hamon/core/skeleton.hpp"
#include "hamon/identify/anthropometrics.hpp"
#include "hamon/identify/body_colour.hpp"
#include "hamon/identify/body_reidentifier.hpp"
#include "hamon/identify/face_database.hpp"
#include "hamon/identify/face_encoder.hpp"
#include "hamon/identify/identity_fusion.hpp"

namespace hamon::pipeline {

/// What the face identifier says about one frame.
struct FaceAnswer {
  enum class Kind {
    known,    ///< an enrolled person (`name`)
    unknown,  ///< a face that matches nobody enrolled: an intruder
    pending,  ///< faces seen, but the vote is not decided yet
    no_face,  ///< no face in the image
  };
  Kind kind = Kind::no_face;
  std::string name;
  float distance = std::numeric_limits<float>::infinity();  ///< descriptor distance of the frame's match
};

[[nodiscard]] inline const char* to_string(FaceAnswer::Kind k) noexcept {
  switch (k) {
    case FaceAnswer::Kind::known: return "known";
    case FaceAnswer::Kind::unknown: return "unknown";
    case FaceAnswer::Kind::pending: return "pending";
    case FaceAnswer::Kind::no_face: return "no_face";
  }
  return "?";
}

/// A face identifier: `FaceAnswer operator()(ImageView<const Rgb8>)` and `new_track()`.
template <class T>
concept FaceIdentifierFor = requires(T& t, ImageView<const Rgb8> img) {
  { t(img) } -> std::convertible_to<FaceAnswer>;
  t.new_track();
};

/// The face identifier of a system without a face channel: there is never a face.
struct NoFaceIdentifier {
  FaceAnswer operator()(ImageView<const Rgb8>) const { return {}; }
  void new_track() const {}
};

/// A body re-identifier like identify::BodyReidentifier.
template <class T>
concept BodyReidentifierFor = requires(T& t, const T& ct, const identify::BodySignature& s, const std::string& n) {
  { ct(s) } -> std::convertible_to<identify::BodyMatch>;
  t.enrol(n, s);
  t.clear();
  { ct.name(0) } -> std::convertible_to<std::string>;
  { ct.size() } -> std::convertible_to<std::size_t>;
};

/// Options of FaceIdentifier.
struct FaceIdentifierOptions {
  identify::IdentityFusionOptions fusion;  ///< threshold, voting window, memory
  /// An unknown-person answer needs at least this many face frames in the
  /// window (one bad frame should not raise an alarm); before, `pending`.
  int min_frames_for_unknown = 3;
  void validate() const {
    fusion.validate();
    if (min_frames_for_unknown < 1 || min_frames_for_unknown > fusion.window)
      throw ConfigError("FaceIdentifierOptions::min_frames_for_unknown", "a count in [1, fusion.window]");
  }
};

/// Seed 4.2 as one component: encode the largest face, compare it with the
/// enrolment database, fuse over the track's frames (voting, memory).
/// `Encoder` is any callable `FaceObservation(ImageView<const Rgb8>)`
/// (identify::FaceEncoder); it is held by reference (the networks are big).
template <class Encoder = identify::FaceEncoder>
class FaceIdentifier {
 public:
  FaceIdentifier(const Encoder& encoder, identify::FaceDatabase db, FaceIdentifierOptions opt = {})
      : enc_(&encoder), db_(std::move(db)), opt_((opt.validate(), opt)), fusion_(opt_.fusion) {
    if (db_.empty()) throw ConfigError("FaceIdentifier database", "at least one enrolled person");
  }

  FaceAnswer operator()(ImageView<const Rgb8> img) {
    FaceAnswer a;
    const identify::FaceObservation obs = (*enc_)(img);
    if (!obs.ok()) return a;  // empty image or no face: no_face
    const auto fused = fusion_.observe(db_.person_distances(obs.embedding));
    a.distance = fused.frame_distance;
    if (fused.person >= 0) {
      a.kind = FaceAnswer::Kind::known;
      a.name = db_.name(fused.person);
    } else {
      a.kind = fused.frames >= opt_.min_frames_for_unknown ? FaceAnswer::Kind::unknown : FaceAnswer::Kind::pending;
    }
    return a;
  }
  /// Another person entered the view: the vote starts again (memory stays).
  void new_track() { fusion_.new_track(); }
  [[nodiscard]] const identify::FaceDatabase& database() const noexcept { return db_; }

 private:
  const Encoder* enc_;
  identify::FaceDatabase db_;
  FaceIdentifierOptions opt_;
  identify::IdentityFusion fusion_;
};

/// What the loop sees of one person in one frame.
struct PersonView {
  ImageView<const Rgb8> color;   ///< colour image registered with the skeleton's camera
  MaskView silhouette;           ///< the person's mask on `color` (may be empty: polygons only)
  Skeleton skeleton;             ///< camera frame, metres (from the tracker or a single-shot estimate)
  Intrinsics intrinsics;         ///< of `color`
  /// Image for the face identifier; empty = `color` (a higher-resolution
  /// head crop or a second camera may be given instead).
  ImageView<const Rgb8> face;
  double timestamp_s = 0;        ///< seconds; drives the expiry of body models
  /// The body's orientation relative to the camera in degrees (0: facing
  /// it, +-90: in profile), e.g. from the orientation forest; empty when
  /// unknown. In profile a body that matches nobody alerts only by its
  /// colour (IdentificationLoopOptions::side_view_deg).
  std::optional<float> orientation_deg;
};

/// Outcome of one frame.
enum class IdentificationStatus {
  by_body,         ///< the body/colour model named the person
  by_face,         ///< the body failed and the face named an enrolled person (body model created or renewed)
  unknown_person,  ///< the body failed and the face matches nobody: an alert
  undetermined,    ///< the body failed and no face decision yet (no face visible, or the vote is pending)
  bad_input,       ///< nothing usable: empty image, or neither body features nor a face image
};

[[nodiscard]] inline const char* to_string(IdentificationStatus s) noexcept {
  switch (s) {
    case IdentificationStatus::by_body: return "by_body";
    case IdentificationStatus::by_face: return "by_face";
    case IdentificationStatus::unknown_person: return "unknown_person";
    case IdentificationStatus::undetermined: return "undetermined";
    case IdentificationStatus::bad_input: return "bad_input";
  }
  return "?";
}

/// The per-frame output.
struct IdentificationOutput {
  IdentificationStatus status = IdentificationStatus::bad_input;
  std::string name;                         ///< the person, for by_body and by_face
  identify::BodySignature signature;        ///< this frame's body features (parts may be missing)
  identify::BodyMatch body;                 ///< the body/colour answer (person -1: no model matched)
  float body_rms = std::numeric_limits<float>::quiet_NaN();  ///< RMS distance to the matched model (noise units)
  std::optional<float> orientation_deg;     ///< PersonView::orientation_deg of the frame
  bool side_view = false;                   ///< seen in profile (side_view_deg): alerts by colour alone, no body model
  float colour_rms = std::numeric_limits<float>::quiet_NaN();  ///< in profile: colour RMS distance to the nearest model
  std::optional<FaceAnswer> face;           ///< set when the face was consulted
  bool body_model_created = false;          ///< by_face: a new body model for `name`
  bool body_model_renewed = false;          ///< by_face: `name`'s body model replaced by this frame
  int expired_models = 0;                   ///< body models dropped this frame (too old)
  std::string message;                      ///< why, for bad_input
  [[nodiscard]] bool alert() const noexcept { return status == IdentificationStatus::unknown_person; }
  [[nodiscard]] bool identified() const noexcept {
    return status == IdentificationStatus::by_body || status == IdentificationStatus::by_face;
  }
};

/// Options of IdentificationLoop.
struct IdentificationLoopOptions {
  identify::BodyColourOptions colour;
  /// A body match is accepted at or above this score (the re-identifier's
  /// one-vs-rest SVM margin; 0 = inside the person's class).
  float body_min_score = 0.0f;
  /// Open-set gate of a body match: the frame's features must lie within
  /// this RMS distance of the named person's model, in the re-identifier's
  /// noise units per feature. A discriminative SVM puts every stranger on
  /// some person's side of its boundaries; the distance says "none of them".
  float body_max_rms = 4.0f;
  /// Body/colour models are forgotten this long (seconds) after they were
  /// learnt: clothes change, the face decides again. Infinity: never.
  double body_model_lifetime_s = 12 * 3600.0;
  /// Skeleton joints at or below this confidence are unknown.
  float min_joint_confidence = 0.0f;
  /// With no face channel (a depth-only robot, rendered scenes, a face
  /// identifier that answers no_face): a complete body that none of the body
  /// models accepts is an unknown person (the alert) instead of
  /// `undetermined`. Off by default: with a face camera the face decides.
  bool alert_without_face = false;
  /// A person seen within this many degrees of a profile view (|orientation|
  /// near 90, PersonView::orientation_deg) is named by the body as usual, but
  /// body measurements that match nobody in profile are no evidence of a
  /// stranger: the shoulders and hips of a skeleton estimated from one side
  /// collapse (the user's shoulders 20-35 cm narrower than seen from the
  /// front). Without a face decision such a frame alerts only when the
  /// clothing colour alone is farther than side_view_colour_max_rms from
  /// every model; otherwise it is `undetermined`. A profile view never
  /// creates or renews a body model. 0 = profile views are judged like any
  /// other.
  float side_view_deg = 40.f;
  /// The colour gate of a profile view (noise units, as body_max_rms). From
  /// the side the colour regions hold the flank and an arm across the torso,
  /// not the front the models were learnt from: in eval-pipeline the user
  /// walking across the view was 4.3-5.8 units from the user's own model
  /// (0.3 from the front), the stranger 7.4-9.7 units from it.
  float side_view_colour_max_rms = 6.0f;
  void validate() const {
    colour.validate();
    if (!(side_view_deg >= 0 && side_view_deg <= 90))
      throw ConfigError("IdentificationLoopOptions::side_view_deg", "degrees in [0, 90]");
    if (!std::isfinite(body_min_score)) throw ConfigError("IdentificationLoopOptions::body_min_score", "a finite score");
    if (!(body_max_rms > 0)) throw ConfigError("IdentificationLoopOptions::body_max_rms", "a positive distance in noise units");
    if (!(side_view_colour_max_rms > 0))
      throw ConfigError("IdentificationLoopOptions::side_view_colour_max_rms", "a positive distance in noise units");
    if (!(body_model_lifetime_s > 0)) throw ConfigError("IdentificationLoopOptions::body_model_lifetime_s", "positive seconds");
  }
};

/// Seed 4.4 over a body re-identifier and a face identifier.
template <FaceIdentifierFor Face, BodyReidentifierFor Body = identify::BodyReidentifier>
class IdentificationLoop {
 public:
  explicit IdentificationLoop(Face face, IdentificationLoopOptions opt = {}, Body body = Body())
      : opt_((opt.validate(), opt)), face_(std::move(face)), body_(std::move(body)) {}

  /// Identifies the person of one frame.
  IdentificationOutput operator()(const PersonView& v) {
    IdentificationOutput out;
    if (!std::isfinite(v.timestamp_s)) {
      out.message = "time stamp is not finite";
      return out;
    }
    out.expired_models = expire(v.timestamp_s);
    if (!v.color.empty()) {
      out.signature.anthropometrics = identify::anthropometrics(v.skeleton, opt_.min_joint_confidence);
      out.signature.colour = identify::body_colour(v.color, v.silhouette, v.skeleton, v.intrinsics, opt_.colour);
    }
    out.orientation_deg = v.orientation_deg;
    out.side_view = opt_.side_view_deg > 0 && v.orientation_deg && std::isfinite(*v.orientation_deg) &&
                    std::abs(std::abs(*v.orientation_deg) - 90.f) < opt_.side_view_deg;
    const bool complete = out.signature.anthropometrics && out.signature.colour;
    const ImageView<const Rgb8> face_img = v.face.empty() ? v.color : v.face;
    if (!complete && face_img.empty()) {
      out.message = "no colour image and no face image";
      return out;
    }
    // 1. Body and colour against the temporary database.
    if (complete && body_.size() > 0) {
      out.body = body_(out.signature);
      if (out.body.person >= 0 && out.body.score >= opt_.body_min_score && near_model(out)) {
        out.status = IdentificationStatus::by_body;
        out.name = body_.name(out.body.person);
        return out;
      }
      out.body.person = -1;
    }
    // 2. The face.
    out.face = face_(face_img);
    switch (out.face->kind) {
      case FaceAnswer::Kind::known: {
        out.status = IdentificationStatus::by_face;
        out.name = out.face->name;
        // 3. Create or renew the body/colour model from this frame.
        if (complete && !out.side_view) {
          const auto it = std::find_if(models_.begin(), models_.end(), [&](const Model& m) { return m.name == out.name; });
          if (it == models_.end()) {
            models_.push_back({out.name, out.signature, v.timestamp_s});
            out.body_model_created = true;
          } else {
            *it = {out.name, out.signature, v.timestamp_s};
            out.body_model_renewed = true;
          }
          body_.enrol(out.name, out.signature);
        }
        break;
      }
      case FaceAnswer::Kind::unknown: out.status = IdentificationStatus::unknown_person; break;
      case FaceAnswer::Kind::pending: out.status = IdentificationStatus::undetermined; break;
      case FaceAnswer::Kind::no_face:
        out.status = opt_.alert_without_face && complete && !models_.empty() && (!out.side_view || colour_unlike_all(out))
                         ? IdentificationStatus::unknown_person
                         : IdentificationStatus::undetermined;
        break;
    }
    return out;
  }

  /// Enrols (or renews) `name`'s body/colour model directly, e.g. from an
  /// enrolment frame at the door, without a face; `time_s` starts its lifetime.
  void enrol_body(const std::string& name, const identify::BodySignature& signature, double time_s) {
    if (!signature.anthropometrics || !signature.colour)
      throw InputError("IdentificationLoop::enrol_body: '" + name + "' needs both anthropometrics and colour");
    const auto it = std::find_if(models_.begin(), models_.end(), [&](const Model& m) { return m.name == name; });
    if (it == models_.end()) models_.push_back({name, signature, time_s});
    else *it = {name, signature, time_s};
    body_.enrol(name, signature);
  }

  /// Another person entered the view (a new track): restarts the face vote.
  void new_track() { face_.new_track(); }
  /// Forgets every body model (e.g. a new day).
  void forget_bodies() {
    models_.clear();
    body_.clear();
  }
  /// Names of the people with a body model, oldest model first.
  [[nodiscard]] std::vector<std::string> body_models() const {
    std::vector<std::string> out;
    for (const auto& m : models_) out.push_back(m.name);
    return out;
  }
  [[nodiscard]] const Body& body_reidentifier() const noexcept { return body_; }
  Face& face_identifier() noexcept { return face_; }
  [[nodiscard]] const IdentificationLoopOptions& options() const noexcept { return opt_; }

 private:
  struct Model {
    std::string name;
    identify::BodySignature signature;
    double learnt_s = 0;
  };

  // The open-set gate (when the re-identifier exposes its feature scaling).
  bool near_model(IdentificationOutput& out) const {
    if constexpr (requires { identify::body_features(out.signature, body_.options()); }) {
      const std::string& name = body_.name(out.body.person);
      const auto it = std::find_if(models_.begin(), models_.end(), [&](const Model& m) { return m.name == name; });
      if (it == models_.end()) return true;
      const auto a = identify::body_features(out.signature, body_.options());
      const auto b = identify::body_features(it->signature, body_.options());
      if (!a || !b || a->size() != b->size() || a->size() == 0) return false;
      out.body_rms = (*a - *b).norm() / std::sqrt(float(a->size()));
      return out.body_rms <= opt_.body_max_rms;
    } else {
      return true;
    }
  }

  // In profile: the clothing colour alone is farther than body_max_rms (RMS,
  // noise units) from every model. Without the re-identifier's feature
  // scaling, profile views never alert.
  bool colour_unlike_all(IdentificationOutput& out) const {
    if constexpr (requires { identify::body_features(out.signature, body_.options()); }) {
      auto o = body_.options();
      o.features = identify::BodyFeatures::colour;
      const auto a = identify::body_features(out.signature, o);
      if (!a || a->size() == 0) return false;
      float best = std::numeric_limits<float>::infinity();
      for (const auto& m : models_)
        if (const auto b = identify::body_features(m.signature, o); b && b->size() == a->size())
          best = std::min(best, (*a - *b).norm() / std::sqrt(float(a->size())));
      out.colour_rms = best;
      return best > opt_.side_view_colour_max_rms;
    } else {
      return false;
    }
  }

  // Drops models older than the lifetime; the re-identifier has no removal,
  // so it is rebuilt from the models that remain.
  int expire(double now_s) {
    const auto before = models_.size();
    std::erase_if(models_, [&](const Model& m) { return now_s - m.learnt_s > opt_.body_model_lifetime_s; });
    const int dropped = int(before - models_.size());
    if (dropped > 0) {
      body_.clear();
      for (const auto& m : models_) body_.enrol(m.name, m.signature);
    }
    return dropped;
  }

  IdentificationLoopOptions opt_;
  Face face_;
  Body body_;
  std::vector<Model> models_;
};

}  // namespace hamon::pipeline
