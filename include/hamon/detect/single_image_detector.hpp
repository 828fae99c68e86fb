#pragma once
/// \file
/// The single-image human detector of seed 3.4 composed: top-down head
/// candidates, segmentation from each head, head-and-shoulders verification
/// and the human-size check. Works on one depth frame, with no background
/// model, so a completely still person is found.
#include "hamon/detect/graph_segmentation.hpp"
#include "hamon/detect/head_detector.hpp"
#include "hamon/detect/head_verifier.hpp"
#include "hamon/detect/human_blob.hpp"
#include "hamon/detect/person.hpp"
#include "hamon/detect/planes.hpp"

namespace hamon::detect {

struct SingleImageOptions {
  HeadDetectorOptions heads;
  GraphSegmentationOptions segmentation;
  HeadShoulderOptions verification;
  HumanCriteria human;
  PlaneOptions planes;
  bool remove_planes = true;  ///< keep large flat surfaces (furniture faces) out of the masks
  int max_candidates = 24; ///< verify at most this many head candidates (highest occupancy first)
};

/// The detector over a head verifier policy `Verifier` (head_verifier.hpp):
/// `SingleImageDetector` uses the geometric head-and-shoulders test built
/// from `SingleImageOptions::verification`; `BasicSingleImageDetector<LinemodVerifier>`
/// (linemod_verifier.hpp) the seed's template matching.
template <HeadVerifierFor Verifier = GeometricHeadVerifier>
class BasicSingleImageDetector {
 public:
  /// The geometric policy takes its options from `opt.verification`.
  explicit BasicSingleImageDetector(SingleImageOptions opt = {})
    requires std::same_as<Verifier, GeometricHeadVerifier>
      : BasicSingleImageDetector(opt, GeometricHeadVerifier{opt.verification}) {}
  BasicSingleImageDetector(SingleImageOptions opt, Verifier verifier)
      : opt_(opt), heads_(opt.heads), verifier_(std::move(verifier)) {}

  [[nodiscard]] const Verifier& verifier() const noexcept { return verifier_; }

  [[nodiscard]] DetectResult operator()(DepthViewMm depth_mm, const Intrinsics& K, const GroundPlane& ground) const {
    DetectResult res;
    if (count_valid_depth(depth_mm) < depth_mm.size() / 50) {
      res.status = DetectStatus::no_depth;
      return res;
    }
    const auto det = heads_(depth_mm, K, ground);
    const Mask planes = opt_.remove_planes && !det.candidates.empty() ? large_planes(depth_mm, K, ground.normal, opt_.planes) : Mask{};
    Mask taken(depth_mm.width(), depth_mm.height(), 0);
    int tried = 0;
    for (const auto& c : det.candidates) {
      if (tried++ >= opt_.max_candidates) break;
      if (taken(c.u, c.v)) continue;  // inside a person already found
      Mask m = segment_from_head(depth_mm, K, ground, c.u, c.v, opt_.segmentation, planes.view());
      const auto geom = measure_blob(depth_mm, K, m.view(), ground);
      const auto kind = classify_blob(geom, opt_.human);
      if (kind != BlobKind::upright) continue;  // lying people have no head-and-shoulders profile from above
      const HeadVerdict hs = verifier_(depth_mm, K, ground, m.view(), c);
      if (!hs.ok) continue;
      for (std::size_t i = 0; i < m.size(); ++i) taken.pixels()[i] |= m.pixels()[i];
      PersonDetection p;
      p.mask = std::move(m);
      p.geometry = geom;
      p.kind = kind;
      p.head_camera = c.head_camera;
      p.method = DetectionMethod::single_image;
      p.score = hs.score;
      res.people.push_back(std::move(p));
    }
    return res;
  }

 private:
  SingleImageOptions opt_;
  HeadDetector heads_;
  Verifier verifier_;
};

/// The single-image detector with the geometric head-and-shoulders test.
using SingleImageDetector = BasicSingleImageDetector<GeometricHeadVerifier>;

}  // namespace hamon::detect
