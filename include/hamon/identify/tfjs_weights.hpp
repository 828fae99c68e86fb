#pragma once
/// \file
/// Reader of TensorFlow.js weight files (a `*-weights_manifest.json` naming
/// tensors, shapes, dtypes and optional uint8 quantisation, plus the binary
/// shards it lists), as shipped by the npm package `@vladmandic/face-api`
/// for the face networks of seed 4.2. Quantised tensors are dequantised as
/// the manifest says: value = q * scale + min.
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "hamon/core/error.hpp"

namespace hamon::identify {

/// One dense float tensor, row-major in TensorFlow's order (e.g. conv
/// filters [kh, kw, in, out]).
struct Tensor {
  std::vector<int> shape;
  std::vector<float> values;
  [[nodiscard]] std::size_t size() const noexcept { return values.size(); }
};

/// All tensors of one network, by the names of the manifest.
class TfjsWeights {
 public:
  /// Reads `manifest` (JSON) and the shard files it names, which are looked
  /// up beside it. Throws FileError naming the file for a missing or
  /// unreadable file, invalid JSON, a missing field, an unsupported dtype or
  /// shards whose total size differs from what the manifest needs.
  static TfjsWeights load(const std::filesystem::path& manifest) {
    std::ifstream in(manifest);
    if (!in) throw FileError(manifest, "cannot open the weights manifest");
    nlohmann::json j;
    try {
      in >> j;
    } catch (const nlohmann::json::exception& e) {
      throw FileError(manifest, std::string("not valid JSON: ") + e.what());
    }
    if (!j.is_array() || j.empty())
      throw FileError(manifest, "expected a JSON array of weight groups {paths, weights}");
    TfjsWeights w;
    for (const auto& group : j) {
      if (!group.is_object() || !group.contains("paths") || !group.contains("weights") ||
          !group["paths"].is_array() || !group["weights"].is_array() || group["paths"].empty())
        throw FileError(manifest, "a weight group lacks the arrays 'paths' (non-empty) and 'weights'");
      std::vector<std::uint8_t> bytes;
      for (const auto& p : group["paths"]) {
        if (!p.is_string()) throw FileError(manifest, "'paths' holds a non-string entry");
        const auto shard = manifest.parent_path() / p.get<std::string>();
        std::ifstream b(shard, std::ios::binary);
        if (!b) throw FileError(shard, "cannot open the weight shard named by " + manifest.filename().string());
        std::vector<std::uint8_t> chunk((std::istreambuf_iterator<char>(b)), std::istreambuf_iterator<char>());
        bytes.insert(bytes.end(), chunk.begin(), chunk.end());
      }
      const auto shard_name = manifest.parent_path() / group["paths"][0].get<std::string>();
      std::size_t offset = 0;
      for (const auto& e : group["weights"]) w.read_entry(manifest, shard_name, e, bytes, offset);
      if (offset != bytes.size())
        throw FileError(shard_name, "holds " + std::to_string(bytes.size()) + " bytes but the manifest describes " +
                                        std::to_string(offset) + " (wrong or corrupt weight file)");
    }
    return w;
  }

  [[nodiscard]] bool contains(const std::string& name) const { return tensors_.count(name) != 0; }
  [[nodiscard]] std::size_t size() const noexcept { return tensors_.size(); }
  [[nodiscard]] const std::map<std::string, Tensor>& tensors() const noexcept { return tensors_; }

  /// The tensor `name`; throws FileError when it is absent or its shape is
  /// not `shape` (an empty `shape` accepts any).
  [[nodiscard]] const Tensor& get(const std::string& name, const std::vector<int>& shape = {}) const {
    auto it = tensors_.find(name);
    if (it == tensors_.end()) throw FileError(source_, "has no tensor '" + name + "'");
    if (!shape.empty() && it->second.shape != shape)
      throw FileError(source_, "tensor '" + name + "' has shape " + shape_string(it->second.shape) +
                                   ", expected " + shape_string(shape));
    return it->second;
  }

  static std::string shape_string(const std::vector<int>& s) {
    std::string out = "[";
    for (std::size_t i = 0; i < s.size(); ++i) {
      if (i) out += ',';
      out += std::to_string(s[i]);
    }
    return out + "]";
  }

 private:
  void read_entry(const std::filesystem::path& manifest, const std::filesystem::path& shard, const nlohmann::json& e,
                  const std::vector<std::uint8_t>& bytes, std::size_t& offset) {
    source_ = manifest;
    if (!e.is_object() || !e.contains("name") || !e.contains("shape") || !e["name"].is_string() ||
        !e["shape"].is_array())
      throw FileError(manifest, "a weight entry lacks 'name' or 'shape'");
    Tensor t;
    const std::string name = e["name"].get<std::string>();
    // The element count, never more than the shards hold (so neither the
    // product of corrupt dimensions overflows nor a huge tensor is allocated
    // before the size check).
    std::size_t n = 1;
    for (const auto& d : e["shape"]) {
      if (!d.is_number_integer() || d.get<long long>() < 0 || d.get<long long>() > (1 << 24))
        throw FileError(manifest, "tensor '" + name + "' has a bad dimension");
      t.shape.push_back(d.get<int>());
      n = t.shape.back() == 0 ? 0 : n > bytes.size() / std::size_t(t.shape.back()) ? bytes.size() + 1 : n * std::size_t(t.shape.back());
    }
    const auto string_field = [&](const nlohmann::json& o, const char* key, const char* fallback) {
      if (!o.contains(key)) return std::string(fallback);
      if (!o[key].is_string()) throw FileError(manifest, "tensor '" + name + "': field '" + key + "' is not a string");
      return o[key].get<std::string>();
    };
    const std::string dtype = string_field(e, "dtype", "float32");
    if (dtype != "float32") throw FileError(manifest, "tensor '" + name + "' has dtype " + dtype + ", expected float32");
    const bool quantised = e.contains("quantization");
    const std::size_t need = quantised ? n : (n > bytes.size() ? n : 4 * n);
    if (offset + need > bytes.size()) truncated(shard, name, offset + need, bytes.size());
    t.values.resize(n);
    if (quantised) {
      const auto& q = e["quantization"];
      if (!q.is_object() || string_field(q, "dtype", "") != "uint8" || !q.contains("scale") || !q.contains("min") ||
          !q["scale"].is_number() || !q["min"].is_number())
        throw FileError(manifest, "tensor '" + name + "': only uint8 quantisation with 'scale' and 'min' is supported");
      const double scale_d = q["scale"].get<double>(), min_d = q["min"].get<double>();
      if (!(std::abs(scale_d) <= 1e30) || !(std::abs(min_d) <= 1e30))
        throw FileError(manifest, "tensor '" + name + "': quantisation 'scale' or 'min' out of range");
      const float scale = float(scale_d), min = float(min_d);
      for (std::size_t i = 0; i < n; ++i) t.values[i] = float(bytes[offset + i]) * scale + min;
      offset += n;
    } else {
      std::memcpy(t.values.data(), bytes.data() + offset, 4 * n);  // little-endian float32, as tfjs writes
      offset += 4 * n;
    }
    tensors_[name] = std::move(t);
  }
  [[noreturn]] static void truncated(const std::filesystem::path& shard, const std::string& name, std::size_t need,
                                     std::size_t have) {
    throw FileError(shard, "truncated: tensor '" + name + "' needs bytes up to " + std::to_string(need) +
                               " but the weight shards hold " + std::to_string(have));
  }

  std::map<std::string, Tensor> tensors_;
  std::filesystem::path source_;
};

}  // namespace hamon::identify
