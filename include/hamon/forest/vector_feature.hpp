#pragma once
/// \file
/// Axis-aligned splits on a feature vector, for tabular data such as the
/// laser cluster features of seed 3.6 (Table 1): the response of feature
/// `dim` on a row is the row's value in that column.
#include <cstdint>
#include <span>
#include <string_view>

#include "hamon/core/assert.hpp"
#include "hamon/core/error.hpp"
#include "hamon/core/random.hpp"

namespace hamon::forest {

/// The vector feature family: `Query` is a pointer to a row of `num_dims` floats.
class VectorFeature {
 public:
  static constexpr std::string_view kName = "hamon.vector.v1";
  struct Options {
    std::uint32_t num_dims = 1;  ///< length of a feature row
  };
  static_assert(sizeof(Options) == 4, "VectorFeature::Options is written as raw bytes: no padding");
  struct Params {
    std::uint32_t dim = 0;  ///< the column tested
  };
  using Query = const float*;

  VectorFeature() = default;
  explicit VectorFeature(Options o) : opt_(o) {
    if (opt_.num_dims < 1) throw ConfigError("num_dims", ">= 1");
  }
  [[nodiscard]] Options options() const { return opt_; }
  [[nodiscard]] Params sample(Rng& rng) const { return {std::uint32_t(rng.uniform_int(0, std::int64_t(opt_.num_dims) - 1))}; }
  [[nodiscard]] float response(const Params& p, Query row) const { return row[p.dim]; }

 private:
  Options opt_{};
};

/// Samples as rows of a row-major matrix (`rows` x `cols` floats); the data must outlive training.
struct MatrixSamples {
  std::span<const float> data;
  std::size_t cols = 1;
  MatrixSamples(std::span<const float> d, std::size_t c) : data(d), cols(c) {
    if (cols < 1 || data.size() % cols != 0) throw ConfigError("cols", "a divisor of the matrix size");
  }
  [[nodiscard]] std::size_t size() const { return data.size() / cols; }
  [[nodiscard]] const float* query(std::size_t i) const { return data.data() + i * cols; }
};

}  // namespace hamon::forest
