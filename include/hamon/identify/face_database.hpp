#pragma once
/// \file
/// The enrolment database of seed 4.2/4.4: several 128-D signatures per
/// known person, nearest-neighbour matching, and a versioned binary file.
///
/// File layout (little-endian): magic "HAMONFDB", u32 version (1), u32
/// descriptor dimension (128), u32 person count; per person a u32 name
/// length, the UTF-8 name, a u32 signature count and the float32 values;
/// last a u64 FNV-1a hash of everything before it.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include "hamon/core/error.hpp"
#include "hamon/identify/face_recognition_net.hpp"

namespace hamon::identify {

/// Nearest enrolled signature of one person.
struct PersonMatch {
  int person = -1;                                        ///< index in the database, -1 = none
  float distance = std::numeric_limits<float>::infinity();  ///< Euclidean, descriptor units
};

/// Pair distances of an enrolment set and the threshold that separates them.
struct ThresholdCalibration {
  float threshold = 0;          ///< descriptor distance
  float same_below_pct = 0;     ///< same-person pairs closer than the threshold, %
  float other_above_pct = 0;    ///< different-person pairs at or beyond it, %
  std::size_t same_pairs = 0, other_pairs = 0;
};

/// Known persons and their face signatures.
class FaceDatabase {
 public:
  static constexpr std::uint32_t kVersion = 1;
  struct Person {
    std::string name;
    std::vector<FaceEmbedding> signatures;
  };

  /// Adds a signature to the person called `name` (created when new);
  /// returns the person's index. Throws InputError for an empty name or a
  /// non-finite signature.
  int enrol(const std::string& name, const FaceEmbedding& signature) {
    if (name.empty()) throw InputError("FaceDatabase::enrol: empty person name");
    if (!signature.allFinite()) throw InputError("FaceDatabase::enrol: signature of '" + name + "' is not finite");
    int i = find(name);
    if (i < 0) {
      persons_.push_back({name, {}});
      i = int(persons_.size()) - 1;
    }
    persons_[std::size_t(i)].signatures.push_back(signature);
    return i;
  }

  /// Index of the person called `name`, or -1.
  [[nodiscard]] int find(const std::string& name) const {
    for (std::size_t i = 0; i < persons_.size(); ++i)
      if (persons_[i].name == name) return int(i);
    return -1;
  }
  [[nodiscard]] std::size_t size() const noexcept { return persons_.size(); }
  [[nodiscard]] bool empty() const noexcept { return persons_.empty(); }
  [[nodiscard]] const Person& person(int i) const { return persons_.at(std::size_t(i)); }
  [[nodiscard]] const std::string& name(int i) const { return persons_.at(std::size_t(i)).name; }
  [[nodiscard]] std::size_t signature_count() const noexcept {
    std::size_t n = 0;
    for (const auto& p : persons_) n += p.signatures.size();
    return n;
  }

  /// Per person, the distance from `q` to the nearest of its signatures.
  [[nodiscard]] std::vector<float> person_distances(const FaceEmbedding& q) const {
    std::vector<float> d(persons_.size(), std::numeric_limits<float>::infinity());
    for (std::size_t i = 0; i < persons_.size(); ++i)
      for (const auto& s : persons_[i].signatures) d[i] = std::min(d[i], (s - q).norm());
    return d;
  }
  /// The nearest person (person = -1 when the database is empty).
  [[nodiscard]] PersonMatch nearest(const FaceEmbedding& q) const {
    PersonMatch m;
    const auto d = person_distances(q);
    for (std::size_t i = 0; i < d.size(); ++i)
      if (d[i] < m.distance) m = {int(i), d[i]};
    return m;
  }

  /// Chooses a match threshold from the enrolment data alone (no test
  /// image), for the open-set question "is this face someone enrolled?":
  /// each signature plays once a genuine query (its distance to the nearest
  /// other signature of the same person) and once an intruder (its distance
  /// to the nearest signature of anybody else, as if its person were not
  /// enrolled); the threshold is where both error rates meet. Needs two
  /// persons and a person with two signatures; throws InputError otherwise.
  [[nodiscard]] ThresholdCalibration calibrate_threshold() const {
    std::vector<float> same, other;
    for (std::size_t i = 0; i < persons_.size(); ++i)
      for (std::size_t a = 0; a < persons_[i].signatures.size(); ++a) {
        const auto& sa = persons_[i].signatures[a];
        float ds = std::numeric_limits<float>::infinity(), dother = ds;
        for (std::size_t b = 0; b < persons_[i].signatures.size(); ++b)
          if (b != a) ds = std::min(ds, (sa - persons_[i].signatures[b]).norm());
        for (std::size_t j = 0; j < persons_.size(); ++j)
          if (j != i)
            for (const auto& sb : persons_[j].signatures) dother = std::min(dother, (sa - sb).norm());
        if (std::isfinite(ds)) same.push_back(ds);
        if (std::isfinite(dother)) other.push_back(dother);
      }
    if (same.empty() || other.empty())
      throw InputError("calibrate_threshold needs two persons and a person with two signatures");
    std::sort(same.begin(), same.end());
    std::sort(other.begin(), other.end());
    // Error rates on a fine grid; the answer is the middle of the run of
    // grid points with the smallest |FRR - FAR| (+ a small push towards a
    // low total), so that a clean separation lands mid-gap.
    ThresholdCalibration best;
    constexpr int kSteps = 1500;
    std::vector<float> cost(kSteps + 1);
    auto rate_below = [](const std::vector<float>& v, float t) {
      return float(std::lower_bound(v.begin(), v.end(), t) - v.begin()) / float(v.size());
    };
    float best_cost = 1e9f;
    for (int k = 0; k <= kSteps; ++k) {
      const float t = 1.5f * float(k) / kSteps;
      const float frr = 1.0f - rate_below(same, t), far = rate_below(other, t);
      cost[std::size_t(k)] = std::abs(frr - far) + 0.01f * (frr + far);
      best_cost = std::min(best_cost, cost[std::size_t(k)]);
    }
    int first = -1, last = -1;
    for (int k = 0; k <= kSteps; ++k)
      if (cost[std::size_t(k)] <= best_cost + 1e-6f) {
        if (first < 0) first = k;
        last = k;
      } else if (first >= 0) {
        break;
      }
    best.threshold = 1.5f * 0.5f * float(first + last) / kSteps;
    const float t = best.threshold;
    best.same_below_pct = 100.0f * float(std::lower_bound(same.begin(), same.end(), t) - same.begin()) / float(same.size());
    best.other_above_pct = 100.0f - 100.0f * float(std::lower_bound(other.begin(), other.end(), t) - other.begin()) / float(other.size());
    best.same_pairs = same.size();
    best.other_pairs = other.size();
    return best;
  }

  /// Writes the database; throws FileError when the file cannot be written.
  void save(const std::filesystem::path& file) const {
    std::string buf = "HAMONFDB";
    put(buf, kVersion);
    put(buf, std::uint32_t(128));
    put(buf, std::uint32_t(persons_.size()));
    for (const auto& p : persons_) {
      put(buf, std::uint32_t(p.name.size()));
      buf += p.name;
      put(buf, std::uint32_t(p.signatures.size()));
      for (const auto& s : p.signatures) buf.append(reinterpret_cast<const char*>(s.data()), sizeof(float) * 128);
    }
    put(buf, fnv1a(buf));
    if (file.has_parent_path()) std::filesystem::create_directories(file.parent_path());
    std::ofstream out(file, std::ios::binary | std::ios::trunc);
    if (!out) throw FileError(file, "cannot open for writing");
    out.write(buf.data(), std::streamsize(buf.size()));
    if (!out) throw FileError(file, "write failed");
  }

  /// Reads a database written by `save`. Throws FileError naming the file
  /// for a missing file, a wrong magic or version, a truncated body or a
  /// hash mismatch (corruption).
  static FaceDatabase load(const std::filesystem::path& file) {
    std::ifstream in(file, std::ios::binary);
    if (!in) throw FileError(file, "cannot open the face database");
    const std::string buf((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (buf.size() < 8 || buf.compare(0, 8, "HAMONFDB") != 0)
      throw FileError(file, "not a hamon face database (bad magic)");
    std::size_t at = 8;
    auto need = [&](std::size_t n) {
      if (at + n > buf.size()) throw FileError(file, "truncated face database");
    };
    auto u32 = [&] {
      need(4);
      std::uint32_t v;
      std::memcpy(&v, buf.data() + at, 4);
      at += 4;
      return v;
    };
    const auto version = u32();
    if (version != kVersion)
      throw FileError(file, "face database version " + std::to_string(version) + ", expected " + std::to_string(kVersion));
    const auto dim = u32();
    if (dim != 128) throw FileError(file, "signatures of dimension " + std::to_string(dim) + ", expected 128");
    if (buf.size() < 8 + 8) throw FileError(file, "truncated face database");
    std::uint64_t stored;
    std::memcpy(&stored, buf.data() + buf.size() - 8, 8);
    if (stored != fnv1a(std::string_view(buf.data(), buf.size() - 8)))
      throw FileError(file, "face database is corrupt (hash mismatch)");
    FaceDatabase db;
    const auto n = u32();
    for (std::uint32_t i = 0; i < n; ++i) {
      Person p;
      const auto len = u32();
      need(len);
      p.name.assign(buf.data() + at, len);
      at += len;
      const auto k = u32();
      need(std::size_t(k) * 128 * sizeof(float));
      p.signatures.resize(k);
      for (auto& s : p.signatures) {
        std::memcpy(s.data(), buf.data() + at, 128 * sizeof(float));
        at += 128 * sizeof(float);
      }
      db.persons_.push_back(std::move(p));
    }
    if (at + 8 != buf.size()) throw FileError(file, "face database has trailing bytes");
    return db;
  }

 private:
  template <class T>
  static void put(std::string& b, T v) {
    b.append(reinterpret_cast<const char*>(&v), sizeof v);
  }
  static std::uint64_t fnv1a(std::string_view s) {
    std::uint64_t h = 1469598103934665603ull;
    for (unsigned char c : s) h = (h ^ c) * 1099511628211ull;
    return h;
  }

  std::vector<Person> persons_;
};

}  // namespace hamon::identify
