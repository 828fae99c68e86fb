#pragma once
/// \file
/// Renders persons (posed skinned meshes, `PosedBody`) and scene objects into
/// what a depth camera and its registered colour camera would see: depth in
/// metres and millimetres, a per-pixel label image (labels.hpp), the person
/// index of each pixel, the subject's silhouette, a shaded colour image with
/// per-part clothing colours, camera-frame normals, and the ground-truth 15
/// joints of every person in camera coordinates. Synthetic training and test
/// data for the body part classifier (seed 5.2) and the tracker (seed 5.3).
///
/// Shading is Lambert with an ambient term: a key light fixed in the world
/// plus a headlight at the camera, per-vertex (smooth) on the mesh's own
/// vertex normals; `gain` scales everything to simulate lighting changes.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "hamon/core/error.hpp"
#include "hamon/core/image.hpp"
#include "hamon/core/intrinsics.hpp"
#include "hamon/core/pose.hpp"
#include "hamon/core/posed_body.hpp"
#include "hamon/core/skeleton.hpp"
#include "hamon/render/appearance.hpp"
#include "hamon/render/camera_placement.hpp"
#include "hamon/render/labels.hpp"
#include "hamon/render/rasterizer.hpp"
#include "hamon/render/scene.hpp"

namespace hamon::render {

/// Lighting of the colour image (dimensionless factors).
struct LightingOptions {
  Eigen::Vector3f to_light_world{0.35f, -0.45f, 1.0f};  ///< direction towards the key light, world frame
  float ambient = 0.40f;    ///< shade of surfaces facing away from every light
  float diffuse = 0.50f;    ///< key light strength (Lambert)
  float headlight = 0.20f;  ///< light at the camera (Lambert)
  float gain = 1.0f;        ///< overall exposure; < 1 darker room, > 1 brighter (lighting changes)

  void validate() const {
    if (!to_light_world.allFinite() || !(to_light_world.norm() > 0))
      throw ConfigError("LightingOptions::to_light_world", "a finite non-zero direction");
    if (!(ambient >= 0) || !(diffuse >= 0) || !(headlight >= 0))
      throw ConfigError("LightingOptions::ambient/diffuse/headlight", "non-negative factors");
    if (!(gain > 0) || !std::isfinite(gain)) throw ConfigError("LightingOptions::gain", "a positive factor");
  }
};

/// Options of the renderer.
struct RenderOptions {
  Intrinsics intrinsics = Intrinsics::kinect_qvga();  ///< depth camera; colour is registered to it
  RasterOptions raster;
  LightingOptions lighting;
  Rgb8 background{0, 0, 0};  ///< colour where no surface is hit

  void validate() const {
    intrinsics.validate();
    raster.validate();
    lighting.validate();
  }
};

/// One person to draw: posed body and clothing colours (one per part).
struct PersonInstance {
  PosedBody body;
  PartPalette palette;
};

/// Everything to draw; `persons[0]` (if any) is the subject whose
/// silhouette is the mask.
struct RenderScene {
  std::vector<PersonInstance> persons;
  Scene scene;
};

/// A rendered view. Depth is the camera z coordinate (not the ray length),
/// as a Kinect reports it.
struct RenderResult {
  Intrinsics intrinsics;
  Transformd world_T_camera;
  DepthImageM depth_m;        ///< metres, 0 = no surface
  DepthImageMm depth_mm;      ///< millimetres (rounded), 0 = no surface or beyond 65.535 m
  LabelImage labels;          ///< see labels.hpp
  Image<std::uint8_t> person; ///< 0 = none, k = persons[k-1]
  Mask mask;                  ///< 255 where the subject (persons[0]) is visible
  ColorImage color;           ///< shaded colour
  Image<Eigen::Vector3f> normals;  ///< unit normals (camera frame, towards the camera), 0 where empty
  std::vector<Skeleton> joints_cam;  ///< per person, camera frame, metres
  Eigen::Vector4f floor_plane_cam = Eigen::Vector4f::Zero();  ///< (n, d), n . p + d = 0, n up

  /// The subject's joints (all-unknown when there is no person).
  [[nodiscard]] Skeleton subject_joints() const { return joints_cam.empty() ? Skeleton{} : joints_cam.front(); }

  RasterTarget target;  ///< raster buffers kept between renders to reuse their memory (contents unspecified)
};

namespace detail {
struct ShadeScratch {
  Eigen::Matrix3Xf vcam, vnormal;
  std::vector<float> front, back;
  std::vector<Rgb8> tri_color;
  std::vector<std::uint8_t> tri_label;
};

/// Camera-frame vertices, smooth vertex normals and front/back shading factors.
inline void shade_mesh(const TriangleMeshf& mesh, const Eigen::Matrix3f& R, const Eigen::Vector3f& t,
                       const Eigen::Vector3f& to_light_cam, const LightingOptions& L, ShadeScratch& s) {
  const Eigen::Index nv = mesh.vertices.cols();
  s.vcam.noalias() = R * mesh.vertices;
  s.vcam.colwise() += t;
  s.vnormal.setZero(3, nv);
  const auto& T = mesh.triangles;
  for (Eigen::Index k = 0; k < T.cols(); ++k) {
    const int a = T(0, k), b = T(1, k), c = T(2, k);
    // Area-weighted: the cross product's length is twice the area.
    const Eigen::Vector3f n = (s.vcam.col(b) - s.vcam.col(a)).cross(s.vcam.col(c) - s.vcam.col(a));
    s.vnormal.col(a) += n;
    s.vnormal.col(b) += n;
    s.vnormal.col(c) += n;
  }
  s.front.resize(std::size_t(nv));
  s.back.resize(std::size_t(nv));
  for (Eigen::Index i = 0; i < nv; ++i) {
    const float len = s.vnormal.col(i).norm();
    const Eigen::Vector3f n = len > 0 ? Eigen::Vector3f(s.vnormal.col(i) / len) : Eigen::Vector3f::Zero();
    const float pl = s.vcam.col(i).norm();
    const Eigen::Vector3f to_cam = pl > 0 ? Eigen::Vector3f(-s.vcam.col(i) / pl) : Eigen::Vector3f::Zero();
    const float dl = n.dot(to_light_cam), dh = n.dot(to_cam);
    s.front[i] = L.gain * (L.ambient + L.diffuse * std::max(0.0f, dl) + L.headlight * std::max(0.0f, dh));
    s.back[i] = L.gain * (L.ambient + L.diffuse * std::max(0.0f, -dl) + L.headlight * std::max(0.0f, -dh));
  }
}
}  // namespace detail

/// The renderer (validated options; `render` is const and thread-safe when
/// each thread uses its own RenderResult).
class Renderer {
 public:
  explicit Renderer(RenderOptions opt = {}) : opt_(std::move(opt)), raster_((opt_.validate(), opt_.intrinsics), opt_.raster) {}

  [[nodiscard]] const RenderOptions& options() const noexcept { return opt_; }

  /// Renders `scene` seen from `world_T_camera`.
  [[nodiscard]] RenderResult render(const RenderScene& scene, const Transformd& world_T_camera) const {
    RenderResult r;
    render(scene, world_T_camera, r);
    return r;
  }

  /// Renders into `out`, reusing its buffers. Throws InputError for a
  /// person whose part labels do not match its mesh or palette, and
  /// ConfigError for a scene object with a label outside the scene range.
  void render(const RenderScene& scene, const Transformd& world_T_camera, RenderResult& out) const {
    const auto& K = opt_.intrinsics;
    out.intrinsics = K;
    out.world_T_camera = world_T_camera;
    out.floor_plane_cam = floor_plane_in_camera(world_T_camera);
    out.target.reset(K.width, K.height, opt_.background);
    const Transformf camera_T_world = world_T_camera.inverse().cast<float>();
    const Eigen::Matrix3f Rcw = camera_T_world.rotation.toRotationMatrix();
    const Eigen::Vector3f to_light_cam = (Rcw * opt_.lighting.to_light_world).normalized();
    detail::ShadeScratch& s = scratch_for(out);

    out.joints_cam.clear();
    for (std::size_t p = 0; p < scene.persons.size(); ++p) {
      const auto& person = scene.persons[p];
      const auto& body = person.body;
      check_person(person, p);
      detail::shade_mesh(body.mesh, Rcw, camera_T_world.translation, to_light_cam, opt_.lighting, s);
      const auto& T = body.mesh.triangles;
      s.tri_color.resize(std::size_t(T.cols()));
      s.tri_label.resize(std::size_t(T.cols()));
      for (Eigen::Index k = 0; k < T.cols(); ++k) {
        const int pa = body.vertex_part[T(0, k)], pb = body.vertex_part[T(1, k)], pc = body.vertex_part[T(2, k)];
        const int part = (pb == pc) ? pb : pa;  // the majority of the three vertices
        s.tri_color[k] = person.palette.colors[std::size_t(part)];
        s.tri_label[k] = part_label(part);
      }
      DrawCall dc;
      dc.vertices_cam = &s.vcam;
      dc.triangles = &T;
      dc.shade_front = s.front.data();
      dc.triangle_color = s.tri_color.data();
      dc.triangle_label = s.tri_label.data();
      dc.person = std::uint8_t(p + 1);
      raster_.draw(dc, out.target);

      Skeleton j = body.joints;
      for (std::size_t i = 0; i < kJointCount; ++i) j.positions[i] = camera_T_world * body.joints.positions[i];
      out.joints_cam.push_back(j);
    }
    for (const auto& o : scene.scene.objects) {
      o.validate();
      const Transformf cTo = camera_T_world * o.world_T_object;
      detail::shade_mesh(o.mesh, cTo.rotation.toRotationMatrix(), cTo.translation, to_light_cam, opt_.lighting, s);
      DrawCall dc;
      dc.vertices_cam = &s.vcam;
      dc.triangles = &o.mesh.triangles;
      dc.shade_front = s.front.data();
      dc.shade_back = s.back.data();
      dc.color = o.color;
      dc.label = o.label;
      dc.two_sided = o.two_sided;
      raster_.draw(dc, out.target);
    }
    finish(out);
  }

 private:
  static detail::ShadeScratch& scratch_for(const RenderResult&) {
    // Per-thread scratch: render() stays const and safe across threads.
    thread_local detail::ShadeScratch s;
    return s;
  }

  static void check_person(const PersonInstance& person, std::size_t p) {
    const auto& body = person.body;
    const std::string who = "person " + std::to_string(p);
    if (std::size_t(body.mesh.vertices.cols()) != body.vertex_part.size())
      throw InputError(who + ": PosedBody has " + std::to_string(body.mesh.vertices.cols()) + " vertices but " +
                       std::to_string(body.vertex_part.size()) + " part indices");
    for (Eigen::Index k = 0; k < body.mesh.triangles.cols(); ++k)
      for (int c = 0; c < 3; ++c)
        if (body.mesh.triangles(c, k) < 0 || body.mesh.triangles(c, k) >= body.mesh.vertices.cols())
          throw InputError(who + ": triangle " + std::to_string(k) + " names a vertex outside the mesh");
    for (auto part : body.vertex_part) {
      if (int(part) >= kMaxBodyParts)
        throw InputError(who + ": part index " + std::to_string(part) + " exceeds the label range (at most 127 parts)");
      if (std::size_t(part) >= person.palette.colors.size())
        throw InputError(who + ": part " + std::to_string(part) + " has no colour in a palette of " +
                         std::to_string(person.palette.colors.size()));
    }
  }

  static void finish(RenderResult& out) {
    auto& t = out.target;
    const int w = t.width, h = t.height;
    if (out.depth_m.width() != w || out.depth_m.height() != h) {
      out.depth_m = DepthImageM(w, h);
      out.depth_mm = DepthImageMm(w, h);
      out.mask = Mask(w, h);
    }
    for (std::size_t i = 0; i < t.inv_depth.size(); ++i) {
      const float iz = t.inv_depth[i];
      const float z = iz > 0 ? 1.0f / iz : 0.0f;
      out.depth_m.data()[i] = z;
      const float mm = z * 1000.0f + 0.5f;
      out.depth_mm.data()[i] = mm < 65535.5f ? std::uint16_t(mm) : std::uint16_t(0);
      out.mask.data()[i] = t.person.data()[i] == 1 ? 255 : 0;
    }
    // Swapped, not copied: the target gets the previous frame's buffers back
    // (same size, cleared by the next reset), so nothing is allocated per frame.
    std::swap(out.labels, t.labels);
    std::swap(out.person, t.person);
    std::swap(out.color, t.color);
    std::swap(out.normals, t.normals);
  }

  RenderOptions opt_;
  Rasterizer raster_;
};

}  // namespace hamon::render
