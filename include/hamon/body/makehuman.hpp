#pragma once
/// \file
/// The MakeHuman template (seed 5.3.1.1: the seed built its template with
/// MakeHuman): loads the base mesh, the default skeleton and its skinning
/// weights from a MakeHuman data folder (../shared/data/makehuman/:
/// base.obj, default.mhskel, default_weights.mhw) and folds the 163 bones into
/// the seed's 10 rigid parts (Human10Layout). A bone belongs to the part of its
/// nearest ancestor-or-self among root (torso), neck01 (head), upperarm01,
/// lowerarm01, upperleg01 and lowerleg01 (.L/.R); the weights of a part are the
/// sums over its bones (top 4 kept, renormalised).
///
/// Joint centres are the means of the `joint-*` helper cube vertices named in
/// the skeleton's `joints` table. Coordinates: MakeHuman's y-up decimetres
/// become hamon's template frame (metres, x right, y forward, z up, soles on
/// z = 0). Part meshes (for SDFs) are the skin triangles dominated by each
/// part, the cuts closed by fan caps.
///
/// Needs nlohmann_json (link hamon::opencv, hamon::pcl or nlohmann_json::nlohmann_json).
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "hamon/body/body_template.hpp"
#include "hamon/body/detail/mesh_tools.hpp"
#include "hamon/body/human10_layout.hpp"
#include "hamon/core/error.hpp"
#include "hamon/core/pose.hpp"

namespace hamon::body {

class MakeHuman10 {
 public:
  using Vec3 = Eigen::Vector3f;

  /// Reads `dir`/base.obj, `dir`/default.mhskel and `dir`/default_weights.mhw.
  /// Throws FileError naming the file and what is wrong.
  [[nodiscard]] static MakeHuman10 load(const std::filesystem::path& dir) {
    MakeHuman10 m;
    m.read_obj(dir / "base.obj");
    const nlohmann::json skel = read_json(dir / "default.mhskel");
    const nlohmann::json weights = read_json(dir / "default_weights.mhw");
    m.build(dir / "default.mhskel", skel, dir / "default_weights.mhw", weights);
    return m;
  }

  [[nodiscard]] const Vec3& rest_origin(std::size_t i) const { return origin_.at(i); }
  [[nodiscard]] const Eigen::Quaternionf& rest_rotation(std::size_t i) const { return rotation_.at(i); }
  [[nodiscard]] const Vec3& joint_position(Joint j) const { return joints_[index(j)]; }
  [[nodiscard]] const TriangleMeshf& skin() const noexcept { return skin_; }
  [[nodiscard]] const SkinWeights& skin_weights() const noexcept { return weights_; }
  [[nodiscard]] const TriangleMeshf& part_mesh(std::size_t i) const { return part_mesh_.at(i); }
  [[nodiscard]] std::array<LegSphere, kSpheresPerLegPart> leg_spheres(std::size_t s) const { return spheres_.at(s); }
  /// Centre of a `joint-*` helper group of base.obj (template frame), e.g. "joint-l-knee".
  [[nodiscard]] Vec3 helper_centre(const std::string& group) const {
    auto it = helpers_.find(group);
    if (it == helpers_.end()) throw InputError("MakeHuman: no helper group '" + group + "'");
    return it->second;
  }
  /// The 10-part index of each MakeHuman bone name.
  [[nodiscard]] const std::map<std::string, int>& bone_parts() const noexcept { return bone_part_; }

 private:
  static nlohmann::json read_json(const std::filesystem::path& file) {
    std::ifstream in(file);
    if (!in) throw FileError(file, "cannot open (expected a MakeHuman JSON file)");
    try {
      return nlohmann::json::parse(in);
    } catch (const nlohmann::json::exception& e) {
      throw FileError(file, std::string("malformed JSON: ") + e.what());
    }
  }
  // MakeHuman: decimetres, y up, z forward, +x the body's left
  static Vec3 convert(float x, float y, float z) { return Vec3(-x, z, y) * 0.1f; }

  void read_obj(const std::filesystem::path& file) {
    std::ifstream in(file);
    if (!in) throw FileError(file, "cannot open (expected MakeHuman base.obj)");
    std::string line, group;
    std::vector<std::array<int, 3>> body_tris;
    std::map<std::string, std::vector<int>> group_vertices;
    std::size_t lineno = 0;
    while (std::getline(in, line)) {
      ++lineno;
      if (line.size() < 2) continue;
      std::istringstream ls(line);
      std::string tag;
      ls >> tag;
      if (tag == "v") {
        float x, y, z;
        if (!(ls >> x >> y >> z)) throw FileError(file, "line " + std::to_string(lineno) + ": expected 'v x y z'");
        all_vertices_.push_back(convert(x, y, z));
      } else if (tag == "g") {
        ls >> group;
      } else if (tag == "f") {
        std::vector<int> idx;
        std::string tok;
        while (ls >> tok) {
          int i = 0;
          try {
            i = std::stoi(tok.substr(0, tok.find('/')));
          } catch (const std::exception&) {
            throw FileError(file, "line " + std::to_string(lineno) + ": bad face index '" + tok + "'");
          }
          i = i < 0 ? int(all_vertices_.size()) + i : i - 1;
          if (i < 0 || i >= int(all_vertices_.size()))
            throw FileError(file, "line " + std::to_string(lineno) + ": face index " + tok + " out of range");
          idx.push_back(i);
        }
        if (idx.size() < 3) throw FileError(file, "line " + std::to_string(lineno) + ": face with fewer than 3 vertices");
        if (group == "body")
          for (std::size_t k = 1; k + 1 < idx.size(); ++k) body_tris.push_back({idx[0], idx[k], idx[k + 1]});
        if (group.rfind("joint-", 0) == 0)
          for (int i : idx) group_vertices[group].push_back(i);
      }
    }
    if (body_tris.empty()) throw FileError(file, "no faces in group 'body'");
    if (group_vertices.empty()) throw FileError(file, "no 'joint-*' helper groups");
    for (auto& [g, vs] : group_vertices) {
      std::sort(vs.begin(), vs.end());
      vs.erase(std::unique(vs.begin(), vs.end()), vs.end());
      Vec3 c = Vec3::Zero();
      for (int v : vs) c += all_vertices_[std::size_t(v)];
      helpers_[g] = c / float(vs.size());
    }
    // the skin: body-group vertices only, original order kept (weights index them)
    std::vector<int> remap(all_vertices_.size(), -1);
    for (const auto& t : body_tris)
      for (int v : t) remap[std::size_t(v)] = 0;
    int n = 0;
    for (std::size_t v = 0; v < remap.size(); ++v)
      if (remap[v] == 0) remap[v] = n++, skin_source_.push_back(int(v));
    skin_.vertices.resize(3, n);
    for (int v = 0; v < n; ++v) skin_.vertices.col(v) = all_vertices_[std::size_t(skin_source_[std::size_t(v)])];
    skin_.triangles.resize(3, Eigen::Index(body_tris.size()));
    for (std::size_t t = 0; t < body_tris.size(); ++t)
      for (int k = 0; k < 3; ++k) skin_.triangles(k, Eigen::Index(t)) = remap[std::size_t(body_tris[t][std::size_t(k)])];
    skin_remap_ = std::move(remap);
  }

  void build(const std::filesystem::path& skel_file, const nlohmann::json& skel, const std::filesystem::path& w_file,
             const nlohmann::json& wj) {
    // soles on z = 0
    const float floor = skin_.vertices.row(2).minCoeff();
    for (auto& v : all_vertices_) v.z() -= floor;
    skin_.vertices.row(2).array() -= floor;
    for (auto& [g, c] : helpers_) c.z() -= floor;

    if (!skel.contains("bones") || !skel["bones"].is_object() || !skel.contains("joints") || !skel["joints"].is_object())
      throw FileError(skel_file, "expected objects 'bones' and 'joints'");
    const auto& bones = skel["bones"];
    const auto& jt = skel["joints"];
    auto joint = [&](const std::string& name) -> Vec3 {
      if (!jt.contains(name) || !jt[name].is_array() || jt[name].empty())
        throw FileError(skel_file, "joint '" + name + "' missing or empty");
      Vec3 c = Vec3::Zero();
      for (const auto& v : jt[name]) {
        if (!v.is_number_integer() || v.get<int>() < 0 || v.get<std::size_t>() >= all_vertices_.size())
          throw FileError(skel_file, "joint '" + name + "' names a vertex outside base.obj");
        c += all_vertices_[v.get<std::size_t>()];
      }
      return c / float(jt[name].size());
    };
    auto bone_end = [&](const std::string& bone, const char* end) -> Vec3 {
      if (!bones.contains(bone)) throw FileError(skel_file, "bone '" + bone + "' missing");
      const auto& b = bones[bone];
      if (!b.contains(end) || !b[end].is_string()) throw FileError(skel_file, "bone '" + bone + "' has no " + end);
      return joint(b[end].get<std::string>());
    };
    // bones to parts by ancestry
    const std::map<std::string, int> keys = {
        {"root", 0}, {"neck01", 1}, {"upperarm01.L", 2}, {"lowerarm01.L", 3}, {"upperarm01.R", 4},
        {"lowerarm01.R", 5}, {"upperleg01.L", 6}, {"lowerleg01.L", 7}, {"upperleg01.R", 8}, {"lowerleg01.R", 9}};
    for (const auto& [k, p] : keys)
      if (!bones.contains(k)) throw FileError(skel_file, "bone '" + k + "' missing (not the MakeHuman default skeleton?)");
    for (auto it = bones.begin(); it != bones.end(); ++it) {
      std::string b = it.key();
      int depth = 0;
      while (!keys.count(b)) {
        const auto& node = bones[b];
        if (!node.contains("parent") || !node["parent"].is_string() || ++depth > 200)
          throw FileError(skel_file, "bone '" + it.key() + "' is not below the root");
        b = node["parent"].get<std::string>();
        if (!bones.contains(b)) throw FileError(skel_file, "bone '" + it.key() + "' has unknown parent '" + b + "'");
      }
      bone_part_[it.key()] = keys.at(b);
    }
    // joints and part origins
    const Vec3 hip_l = bone_end("upperleg01.L", "head"), hip_r = bone_end("upperleg01.R", "head");
    origin_[0] = 0.5f * (hip_l + hip_r);
    origin_[1] = bone_end("neck01", "head");
    origin_[2] = bone_end("upperarm01.L", "head");
    origin_[3] = bone_end("lowerarm01.L", "head");
    origin_[4] = bone_end("upperarm01.R", "head");
    origin_[5] = bone_end("lowerarm01.R", "head");
    origin_[6] = hip_l;
    origin_[7] = bone_end("lowerleg01.L", "head");
    origin_[8] = hip_r;
    origin_[9] = bone_end("lowerleg01.R", "head");
    joints_[index(Joint::head)] = 0.5f * (bone_end("head", "head") + bone_end("head", "tail"));
    joints_[index(Joint::neck)] = origin_[1];
    joints_[index(Joint::torso)] = 0.5f * (origin_[0] + origin_[1]);
    for (int side = 0; side < 2; ++side) {
      const std::string s = side == 0 ? ".L" : ".R";
      const std::size_t ua = side == 0 ? 2 : 4, th = side == 0 ? 6 : 8;
      const std::size_t sh = index(side == 0 ? Joint::left_shoulder : Joint::right_shoulder);
      const std::size_t hp = index(side == 0 ? Joint::left_hip : Joint::right_hip);
      joints_[sh] = origin_[ua];
      joints_[sh + 1] = origin_[ua + 1];
      joints_[sh + 2] = 0.5f * (bone_end("wrist" + s, "head") + bone_end("finger3-1" + s, "head"));  // palm
      joints_[hp] = origin_[th];
      joints_[hp + 1] = origin_[th + 1];
      joints_[hp + 2] = bone_end("foot" + s, "head");  // ankle
    }
    // rest rotations: canonical bones point up (torso, head) or down (limbs)
    std::array<Vec3, 10> tip;
    tip[0] = origin_[1];
    tip[1] = joints_[index(Joint::head)];
    tip[2] = origin_[3], tip[3] = joints_[index(Joint::left_hand)];
    tip[4] = origin_[5], tip[5] = joints_[index(Joint::right_hand)];
    tip[6] = origin_[7], tip[7] = joints_[index(Joint::left_foot)];
    tip[8] = origin_[9], tip[9] = joints_[index(Joint::right_foot)];
    for (std::size_t i = 0; i < 10; ++i) {
      const Vec3 axis = i < 2 ? Vec3::UnitZ() : Vec3(-Vec3::UnitZ());
      rotation_[i] = rotation_between(axis, tip[i] - origin_[i]);
      bone_len_[i] = (tip[i] - origin_[i]).norm();
    }
    // weights, merged per part
    if (!wj.contains("weights") || !wj["weights"].is_object()) throw FileError(w_file, "expected object 'weights'");
    const Eigen::Index n = skin_.vertex_count();
    Eigen::Matrix<float, 10, Eigen::Dynamic> acc = Eigen::Matrix<float, 10, Eigen::Dynamic>::Zero(10, n);
    for (auto it = wj["weights"].begin(); it != wj["weights"].end(); ++it) {
      auto bp = bone_part_.find(it.key());
      if (bp == bone_part_.end()) throw FileError(w_file, "weights for unknown bone '" + it.key() + "'");
      if (!it.value().is_array()) throw FileError(w_file, "weights of '" + it.key() + "' are not a list");
      for (const auto& pair : it.value()) {
        if (!pair.is_array() || pair.size() != 2 || !pair[0].is_number_integer() || !pair[1].is_number())
          throw FileError(w_file, "weights of '" + it.key() + "': expected [vertex, weight] pairs");
        const auto v = pair[0].get<long>();
        if (v < 0 || std::size_t(v) >= skin_remap_.size())
          throw FileError(w_file, "weights of '" + it.key() + "' name vertex " + std::to_string(v) + " outside base.obj");
        const int sv = skin_remap_[std::size_t(v)];
        const double w = pair[1].get<double>();
        if (!(w >= 0 && w <= 1e6))  // also NaN (and no out-of-range cast to float)
          throw FileError(w_file, "weights of '" + it.key() + "': weight " + std::to_string(w) + " of vertex " +
                                      std::to_string(v) + " is not in [0, 1e6]");
        if (sv >= 0) acc(bp->second, sv) += float(w);
      }
    }
    weights_.parts.setZero(4, n);
    weights_.weights.setZero(4, n);
    for (Eigen::Index v = 0; v < n; ++v) {
      if (acc.col(v).sum() <= 0) acc(nearest_bone(skin_.vertices.col(v), tip), v) = 1;  // unweighted: nearest bone
      std::array<std::pair<float, int>, 10> order;
      for (int p = 0; p < 10; ++p) order[std::size_t(p)] = {-acc(p, v), p};
      std::sort(order.begin(), order.end());
      float sum = 0;
      for (int k = 0; k < 4; ++k) sum += -order[std::size_t(k)].first;
      for (int k = 0; k < 4; ++k) {
        weights_.parts(k, v) = std::uint8_t(order[std::size_t(k)].second);
        weights_.weights(k, v) = -order[std::size_t(k)].first / sum;
      }
    }
    // part meshes: dominated triangles, part frame, caps on the cuts
    std::vector<std::uint8_t> dom(static_cast<std::size_t>(n));
    for (Eigen::Index v = 0; v < n; ++v) dom[std::size_t(v)] = weights_.dominant(v);
    for (std::size_t i = 0; i < 10; ++i) {
      std::vector<bool> keep(std::size_t(skin_.triangle_count()));
      for (Eigen::Index t = 0; t < skin_.triangle_count(); ++t) {
        int c = 0;
        for (int k = 0; k < 3; ++k) c += dom[std::size_t(skin_.triangles(k, t))] == i;
        keep[std::size_t(t)] = c >= 2;
      }
      TriangleMeshf pm = detail::cap_holes(detail::submesh(skin_, keep));
      pm.vertices = (rotation_[i].conjugate().toRotationMatrix() * (pm.vertices.colwise() - origin_[i])).eval();
      part_mesh_[i] = std::move(pm);
    }
    // leg spheres: 7 along each leg bone, 75 % of the smallest local radius
    for (std::size_t s = 0; s < 4; ++s) {
      const std::size_t part = std::size_t(Human10Layout::leg_parts[s]);
      const Eigen::Matrix3f Rt = rotation_[part].conjugate().toRotationMatrix();
      const float len = bone_len_[part], slab = len / float(2 * kSpheresPerLegPart);
      for (std::size_t k = 0; k < kSpheresPerLegPart; ++k) {
        const float z = -(float(k) + 0.5f) / float(kSpheresPerLegPart) * len;
        float rmin = 1e9f;
        for (Eigen::Index v = 0; v < n; ++v) {
          if (dom[std::size_t(v)] != part) continue;
          const Vec3 p = Rt * (skin_.vertices.col(v) - origin_[part]);
          if (std::abs(p.z() - z) < slab) rmin = std::min(rmin, p.head<2>().norm());
        }
        if (rmin > 1) rmin = 0.02f;  // no vertex in the slab: a small safe sphere
        spheres_[s][k] = {Vec3(0, 0, z), 0.75f * rmin};
      }
    }
  }

  [[nodiscard]] int nearest_bone(const Vec3& x, const std::array<Vec3, 10>& tip) const {
    int best = 0;
    float bd = 1e9f;
    for (int i = 0; i < 10; ++i) {
      const Vec3 a = origin_[std::size_t(i)], ab = tip[std::size_t(i)] - a;
      const float t = std::clamp((x - a).dot(ab) / std::max(ab.squaredNorm(), 1e-9f), 0.0f, 1.0f);
      const float d = (x - (a + t * ab)).norm();
      if (d < bd) bd = d, best = i;
    }
    return best;
  }

  std::vector<Vec3> all_vertices_;
  std::vector<int> skin_source_, skin_remap_;
  std::map<std::string, Vec3> helpers_;
  std::map<std::string, int> bone_part_;
  std::array<Vec3, 10> origin_;
  std::array<Eigen::Quaternionf, 10> rotation_;
  std::array<float, 10> bone_len_{};
  std::array<Vec3, kJointCount> joints_;
  TriangleMeshf skin_;
  SkinWeights weights_;
  std::array<TriangleMeshf, 10> part_mesh_;
  std::array<std::array<LegSphere, kSpheresPerLegPart>, 4> spheres_;
};

template <>
struct body_traits<MakeHuman10> : member_body_traits<MakeHuman10, Human10Layout> {
  static kinematics::JointLimits<10, double> joint_limits(const MakeHuman10&) { return human_limits(); }
};

static_assert(BodyTemplate<MakeHuman10>);

}  // namespace hamon::body
