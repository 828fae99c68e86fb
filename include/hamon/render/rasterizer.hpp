#pragma once
/// \file
/// A z-buffer triangle rasteriser for one CPU core: camera-frame triangles
/// are clipped against the near plane (and a guard band around the image),
/// snapped to 1/256 pixel, filled with integer edge functions under the
/// top-left rule (a pixel on an edge shared by two triangles is drawn
/// exactly once, so closed meshes have neither cracks nor double hits), and
/// depth-tested on 1/z, which is linear in screen space; 1/z comes from the
/// triangle's unsnapped 3D plane, so depth is perspective-correct and exact
/// to float precision. Back faces are culled
/// with a 3D test (normal . view ray), which is exact for closed meshes;
/// open surfaces are drawn two-sided with their own back shading.
///
/// Pixel (u, v) samples the image point (u, v) in the `Intrinsics`
/// convention (u = fx x / z + cx), i.e. pixel centres at integer coordinates.
#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <type_traits>
#include <vector>

#include "hamon/core/error.hpp"
#include "hamon/core/image.hpp"
#include "hamon/core/intrinsics.hpp"

namespace hamon::render {

/// Options of the rasteriser (metres, pixels).
struct RasterOptions {
  float near_m = 0.05f;   ///< near clipping plane (z, metres)
  float far_m = 20.0f;    ///< surfaces beyond this depth are not drawn
  int guard_px = 256;     ///< guard band around the image before side clipping is needed

  void validate() const {
    if (!(near_m > 0) || !std::isfinite(near_m)) throw ConfigError("RasterOptions::near_m", "a positive distance in metres");
    if (!(far_m > near_m) || !std::isfinite(far_m)) throw ConfigError("RasterOptions::far_m", "a finite distance above near_m");
    if (guard_px < 1 || guard_px > 4096) throw ConfigError("RasterOptions::guard_px", "pixels in [1, 4096]");
  }
};

/// The per-pixel buffers a rasteriser writes into.
struct RasterTarget {
  int width = 0, height = 0;
  std::vector<float> inv_depth;  ///< 1 / z (1/metres) per pixel, 0 = empty
  LabelImage labels;             ///< see labels.hpp
  Image<std::uint8_t> person;    ///< 0 = no person, k = person k (1-based)
  ColorImage color;              ///< shaded colour
  Image<Eigen::Vector3f> normals;  ///< unit surface normal, camera frame, facing the camera; 0 where empty

  /// Allocates (if the size changed) and clears every buffer.
  void reset(int w, int h, Rgb8 background) {
    width = w;
    height = h;
    // Each buffer is checked on its own: a caller may have swapped one out.
    if (inv_depth.size() != std::size_t(w) * std::size_t(h)) inv_depth.assign(std::size_t(w) * std::size_t(h), 0.0f);
    else std::fill(inv_depth.begin(), inv_depth.end(), 0.0f);
    auto fit = [&](auto& img, const auto& value) {
      using Img = std::decay_t<decltype(img)>;
      if (img.width() != w || img.height() != h) img = Img(w, h, value);
      else img.fill(value);
    };
    fit(labels, std::uint8_t(0));
    fit(person, std::uint8_t(0));
    fit(color, background);
    fit(normals, Eigen::Vector3f::Zero().eval());
  }

  // Per-draw scratch, kept here so repeated renders do not allocate.
  std::vector<float> scratch_sx, scratch_sy, scratch_iz;
  std::vector<std::uint8_t> scratch_out;
};

/// What to draw: camera-frame vertices and triangles plus what each covered
/// pixel receives. Per-vertex shading factors multiply the base colour
/// (perspective-correct interpolation); per-triangle arrays override the
/// uniform colour and label when given.
struct DrawCall {
  const Eigen::Matrix3Xf* vertices_cam = nullptr;                        ///< metres, camera frame
  const Eigen::Matrix<std::int32_t, 3, Eigen::Dynamic>* triangles = nullptr;  ///< CCW seen from outside
  const float* shade_front = nullptr;  ///< per vertex, >= 0
  const float* shade_back = nullptr;   ///< per vertex, two-sided draws only
  const Rgb8* triangle_color = nullptr;          ///< per triangle, or null for `color`
  const std::uint8_t* triangle_label = nullptr;  ///< per triangle, or null for `label`
  Rgb8 color{128, 128, 128};
  std::uint8_t label = 0;
  std::uint8_t person = 0;
  bool two_sided = false;
};

/// The rasteriser: stateless apart from its options, so `draw` is const.
class Rasterizer {
 public:
  explicit Rasterizer(const Intrinsics& K, RasterOptions opt = {}) : K_(K), opt_(opt) {
    K_.validate();
    opt_.validate();
  }
  [[nodiscard]] const Intrinsics& intrinsics() const noexcept { return K_; }
  [[nodiscard]] const RasterOptions& options() const noexcept { return opt_; }

  /// Draws a triangle list into `t` (which must be K's size).
  void draw(const DrawCall& dc, RasterTarget& t) const {
    HAMON_ASSERT(dc.vertices_cam && dc.triangles && dc.shade_front, "DrawCall needs vertices, triangles and shading");
    HAMON_ASSERT(!dc.two_sided || dc.shade_back, "a two-sided DrawCall needs back shading");
    HAMON_ASSERT(t.width == K_.width && t.height == K_.height,
                 "target " << t.width << 'x' << t.height << " differs from intrinsics " << K_.width << 'x' << K_.height);
    const auto& V = *dc.vertices_cam;
    const auto& T = *dc.triangles;
    const Eigen::Index nv = V.cols();
    t.scratch_sx.resize(std::size_t(nv));
    t.scratch_sy.resize(std::size_t(nv));
    t.scratch_iz.resize(std::size_t(nv));
    t.scratch_out.resize(std::size_t(nv));
    const float fx = float(K_.fx), fy = float(K_.fy), cx = float(K_.cx), cy = float(K_.cy);
    const float umin = -float(opt_.guard_px), umax = float(K_.width - 1 + opt_.guard_px);
    const float vmin = -float(opt_.guard_px), vmax = float(K_.height - 1 + opt_.guard_px);
    // Outcode per vertex: bit 0 near, 1..4 guard sides, 5 beyond far.
    for (Eigen::Index i = 0; i < nv; ++i) {
      const float x = V(0, i), y = V(1, i), z = V(2, i);
      std::uint8_t code = 0;
      if (z < opt_.near_m) {
        code = 1;
      } else {
        const float iz = 1.0f / z, sx = fx * x * iz + cx, sy = fy * y * iz + cy;
        t.scratch_sx[i] = sx;
        t.scratch_sy[i] = sy;
        t.scratch_iz[i] = iz;
        code = std::uint8_t((sx < umin) << 1 | (sx > umax) << 2 | (sy < vmin) << 3 | (sy > vmax) << 4 |
                            (z > opt_.far_m) << 5);
      }
      t.scratch_out[i] = code;
    }
    for (Eigen::Index k = 0; k < T.cols(); ++k) {
      const int i0 = T(0, k), i1 = T(1, k), i2 = T(2, k);
      const std::uint8_t c0 = t.scratch_out[i0], c1 = t.scratch_out[i1], c2 = t.scratch_out[i2];
      if (c0 & c1 & c2 & 0x21) continue;  // entirely before near or beyond far
      const Eigen::Vector3f a = V.col(i0), b = V.col(i1), c = V.col(i2);
      Eigen::Vector3f n = (b - a).cross(c - a);
      const float facing = n.dot(a);  // < 0: front face (normal towards the camera at the origin)
      const bool front = facing < 0;
      if (!front && !dc.two_sided) continue;
      const float nn = n.norm();
      if (!(nn > 0)) continue;
      n *= (front ? 1.0f : -1.0f) / nn;
      Tri tri;
      tri.normal = n;
      set_plane(tri, n, a);
      tri.color = dc.triangle_color ? dc.triangle_color[k] : dc.color;
      tri.label = dc.triangle_label ? dc.triangle_label[k] : dc.label;
      tri.person = dc.person;
      const float* shade = front ? dc.shade_front : dc.shade_back;
      if (((c0 | c1 | c2) & 0x1f) == 0) {
        raster(screen(t, i0, shade[i0]), screen(t, i1, shade[i1]), screen(t, i2, shade[i2]), tri, t);
        continue;
      }
      if (c0 & c1 & c2 & 0x1e) continue;  // all outside one guard side
      clip_and_raster({{{a, shade[i0]}, {b, shade[i1]}, {c, shade[i2]}}}, tri, t);
    }
  }

 private:
  static constexpr int kSubBits = 8;
  static constexpr std::int64_t kSub = std::int64_t(1) << kSubBits;

  struct Tri {
    Eigen::Vector3f normal;
    Rgb8 color;
    std::uint8_t label, person;
    bool use_plane;
    float pa, pb, pc;  // 1/z = pa u + pb v + pc on the triangle's plane
  };

  // 1/z at pixel (u, v) from the triangle's 3D plane n . p = n . a with
  // p = z ((u - cx) / fx, (v - cy) / fy, 1): exact whatever the vertex
  // snapping, so depth is as accurate as float allows. Nearly edge-on
  // triangles (n . a ~ 0) fall back to interpolating the vertices' 1/z.
  void set_plane(Tri& tri, const Eigen::Vector3f& n, const Eigen::Vector3f& a) const {
    const double na = double(n.dot(a));
    tri.use_plane = std::abs(na) > 1e-4 * double(a.norm());
    if (!tri.use_plane) return;
    const double ax = n.x() / K_.fx, ay = n.y() / K_.fy;
    tri.pa = float(ax / na);
    tri.pb = float(ay / na);
    tri.pc = float((n.z() - ax * K_.cx - ay * K_.cy) / na);
  }
  struct ScreenVert {
    std::int64_t x, y;  // 1/256 pixel
    float iz;           // 1/z
    float shade_iz;     // shade / z (for perspective-correct interpolation)
  };
  struct ClipVert {
    Eigen::Vector3f p;
    float shade;
  };

  static ScreenVert screen(const RasterTarget& t, int i, float shade) {
    return {std::int64_t(std::lrint(t.scratch_sx[i] * float(kSub))), std::int64_t(std::lrint(t.scratch_sy[i] * float(kSub))),
            t.scratch_iz[i], shade * t.scratch_iz[i]};
  }
  // The same float arithmetic as the per-vertex projection in draw(), so an
  // unclipped vertex of a clipped triangle snaps to exactly the position it
  // has in its unclipped neighbours (no cracks along their shared edges).
  ScreenVert project(const ClipVert& c) const {
    const float fx = float(K_.fx), fy = float(K_.fy), cx = float(K_.cx), cy = float(K_.cy);
    const float z = std::max(c.p.z(), opt_.near_m);
    const float iz = 1.0f / z;
    const float sx = fx * c.p.x() * iz + cx, sy = fy * c.p.y() * iz + cy;
    return {std::int64_t(std::lrint(sx * float(kSub))), std::int64_t(std::lrint(sy * float(kSub))), iz, c.shade * iz};
  }

  // Sutherland-Hodgman against the near plane and the four guard-band planes.
  void clip_and_raster(const std::array<ClipVert, 3>& in, const Tri& tri, RasterTarget& t) const {
    const float fx = float(K_.fx), fy = float(K_.fy), cx = float(K_.cx), cy = float(K_.cy);
    const float g = float(opt_.guard_px);
    const std::array<Eigen::Vector4f, 5> planes = {{
        {0, 0, 1, -opt_.near_m},
        {fx, 0, cx + g, 0},                          // u >= -g
        {-fx, 0, float(K_.width - 1) + g - cx, 0},   // u <= W - 1 + g
        {0, fy, cy + g, 0},                          // v >= -g
        {0, -fy, float(K_.height - 1) + g - cy, 0},  // v <= H - 1 + g
    }};
    std::array<ClipVert, 12> buf_a{}, buf_b{};
    int n = 3;
    for (int i = 0; i < 3; ++i) buf_a[i] = in[i];
    ClipVert* src = buf_a.data();
    ClipVert* dst = buf_b.data();
    for (const auto& pl : planes) {
      int m = 0;
      for (int i = 0; i < n; ++i) {
        const ClipVert& p = src[i];
        const ClipVert& q = src[(i + 1) % n];
        const float dp = pl.head<3>().dot(p.p) + pl[3], dq = pl.head<3>().dot(q.p) + pl[3];
        if (dp >= 0) dst[m++] = p;
        if ((dp >= 0) != (dq >= 0)) {
          const float s = dp / (dp - dq);
          dst[m++] = {p.p + s * (q.p - p.p), p.shade + s * (q.shade - p.shade)};
        }
      }
      n = m;
      if (n < 3) return;
      std::swap(src, dst);
    }
    const ScreenVert s0 = project(src[0]);
    ScreenVert prev = project(src[1]);
    for (int i = 2; i < n; ++i) {
      const ScreenVert cur = project(src[i]);
      raster(s0, prev, cur, tri, t);
      prev = cur;
    }
  }

  static bool top_left(const ScreenVert& p, const ScreenVert& q) {
    const std::int64_t dy = q.y - p.y, dx = q.x - p.x;
    return dy < 0 || (dy == 0 && dx > 0);
  }

  void raster(ScreenVert a, ScreenVert b, ScreenVert c, const Tri& tri, RasterTarget& t) const {
    std::int64_t area = (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
    if (area == 0) return;
    if (area < 0) {
      std::swap(b, c);
      area = -area;
    }
    const std::int64_t minx = std::min({a.x, b.x, c.x}), maxx = std::max({a.x, b.x, c.x});
    const std::int64_t miny = std::min({a.y, b.y, c.y}), maxy = std::max({a.y, b.y, c.y});
    const int u0 = int(std::max<std::int64_t>(0, -((-minx) >> kSubBits)));
    const int u1 = int(std::min<std::int64_t>(t.width - 1, maxx >> kSubBits));
    const int v0 = int(std::max<std::int64_t>(0, -((-miny) >> kSubBits)));
    const int v1 = int(std::min<std::int64_t>(t.height - 1, maxy >> kSubBits));
    if (u0 > u1 || v0 > v1) return;
    // Edge function of p->q at pixel centre (u, v): (q.x-p.x)(v*S-p.y) - (q.y-p.y)(u*S-p.x).
    struct Edge {
      std::int64_t row, du, dv;
    };
    auto edge = [&](const ScreenVert& p, const ScreenVert& q) {
      Edge e;
      e.du = -(q.y - p.y) * kSub;
      e.dv = (q.x - p.x) * kSub;
      e.row = (q.x - p.x) * (std::int64_t(v0) * kSub - p.y) - (q.y - p.y) * (std::int64_t(u0) * kSub - p.x) -
              (top_left(p, q) ? 0 : 1);  // bias: a pixel exactly on a non-top-left edge is excluded
      return e;
    };
    Edge ea = edge(b, c), eb = edge(c, a), ec = edge(a, b);  // weights of a, b, c
    const float inv_area = 1.0f / float(area);
    const float inv_far = 1.0f / opt_.far_m;
    const Eigen::Vector3f n = tri.normal;
    const float cr = tri.color.r, cg = tri.color.g, cb = tri.color.b;
    for (int v = v0; v <= v1; ++v) {
      std::int64_t wa = ea.row, wb = eb.row, wc = ec.row;
      const float plane_row = tri.pb * float(v) + tri.pc;
      const std::size_t rowi = std::size_t(v) * std::size_t(t.width);
      for (int u = u0; u <= u1; ++u, wa += ea.du, wb += eb.du, wc += ec.du) {
        if ((wa | wb | wc) < 0) continue;
        // Undo the bias for interpolation (it only decides ties).
        const float la = float(wa), lb = float(wb), lc = float(wc);
        const float iz = tri.use_plane ? plane_row + tri.pa * float(u) : (la * a.iz + lb * b.iz + lc * c.iz) * inv_area;
        const std::size_t idx = rowi + std::size_t(u);
        if (iz <= t.inv_depth[idx] || iz < inv_far) continue;
        t.inv_depth[idx] = iz;
        const float s = (la * a.shade_iz + lb * b.shade_iz + lc * c.shade_iz) * inv_area / iz;
        Rgb8& px = t.color.data()[idx];
        px.r = std::uint8_t(std::min(255.0f, cr * s + 0.5f));
        px.g = std::uint8_t(std::min(255.0f, cg * s + 0.5f));
        px.b = std::uint8_t(std::min(255.0f, cb * s + 0.5f));
        t.labels.data()[idx] = tri.label;
        t.person.data()[idx] = tri.person;
        t.normals.data()[idx] = n;
      }
      ea.row += ea.dv;
      eb.row += eb.dv;
      ec.row += ec.dv;
    }
  }

  Intrinsics K_;
  RasterOptions opt_;
};

}  // namespace hamon::render
