#pragma once
/// \file
/// Nearest-neighbour backends for NBNN (seed section 6.2: the seed uses FLANN).
/// A backend is a type with nested `Options` and an `Index` built from a
/// row-major point matrix; `Index::nearest_sq(queries)` returns, for every
/// query row, the squared Euclidean distance to its nearest point. The
/// backends are:
///  - BruteForceNN: exact, blocked matrix products (the reference);
///  - NanoflannNN:  nanoflann kd-tree, exact for eps = 0 (header-only);
///  - FlannNN:      FLANN randomised kd-tree forest (approximate; the seed's choice).
/// FLANN and nanoflann need the hamon::flann component (HAMON_HAVE_FLANN).
#include <Eigen/Core>
#include <algorithm>
#include <concepts>
#include <limits>
#include <memory>
#include <string>

#include "hamon/action/eigen_joints.hpp"
#include "hamon/core/error.hpp"

#if defined(HAMON_HAVE_FLANN)
#include <flann/flann.hpp>
#include <nanoflann.hpp>
#endif

namespace hamon::action {

/// A nearest-neighbour backend: `typename B::Options`, `typename B::Index`
/// constructible from (const Descriptors&, const Options&), with
/// `nearest_sq(const Descriptors&) const -> Eigen::VectorXf`.
template <class B>
concept NearestNeighbourBackend = requires(const Descriptors& pts, const typename B::Options& o) {
  typename B::Index;
  { typename B::Index(pts, o).nearest_sq(pts) } -> std::convertible_to<Eigen::VectorXf>;
  { B::name() } -> std::convertible_to<std::string>;
};

/// Exact search by matrix products: |q|^2 + |x|^2 - 2 q.x, blocked so memory
/// stays bounded.
struct BruteForceNN {
  struct Options {
    int block = 2048;  ///< points per product block
  };
  static std::string name() { return "brute-force"; }
  class Index {
   public:
    Index(const Descriptors& points, const Options& opt) : pts_(points), block_(std::max(opt.block, 1)) {
      if (points.rows() == 0) throw InputError("nearest-neighbour index over no points");
      norms_ = pts_.rowwise().squaredNorm();
    }
    [[nodiscard]] Eigen::VectorXf nearest_sq(const Descriptors& q) const {
      HAMON_ASSERT(q.cols() == pts_.cols(), "query dimension " << q.cols() << " vs " << pts_.cols());
      Eigen::VectorXf best = Eigen::VectorXf::Constant(q.rows(), std::numeric_limits<float>::infinity());
      const Eigen::VectorXf qn = q.rowwise().squaredNorm();
      for (Eigen::Index s = 0; s < pts_.rows(); s += block_) {
        const Eigen::Index m = std::min<Eigen::Index>(block_, pts_.rows() - s);
        Eigen::MatrixXf d = -2.f * (q * pts_.middleRows(s, m).transpose());
        d.rowwise() += norms_.segment(s, m).transpose();
        best = best.cwiseMin(d.rowwise().minCoeff());
      }
      return (best + qn).cwiseMax(0.f);
    }
    [[nodiscard]] Eigen::Index size() const noexcept { return pts_.rows(); }

   private:
    Descriptors pts_;
    Eigen::VectorXf norms_;
    Eigen::Index block_;
  };
};

#if defined(HAMON_HAVE_FLANN)

/// nanoflann kd-tree (single tree; exact when eps = 0).
struct NanoflannNN {
  struct Options {
    int leaf_size = 16;  ///< points per leaf
    float eps = 0.f;     ///< approximation: a returned neighbour is within (1+eps) of the nearest
  };
  static std::string name() { return "nanoflann"; }
  class Index {
   public:
    Index(const Descriptors& points, const Options& opt) : data_(std::make_unique<Adaptor>(Adaptor{points})), eps_(opt.eps) {
      if (points.rows() == 0) throw InputError("nearest-neighbour index over no points");
      if (opt.leaf_size < 1) throw ConfigError("NanoflannNN::Options.leaf_size", "a positive leaf size");
      tree_ = std::make_unique<Tree>(int(points.cols()), *data_,
                                     nanoflann::KDTreeSingleIndexAdaptorParams(std::size_t(opt.leaf_size)));
      tree_->buildIndex();
    }
    [[nodiscard]] Eigen::VectorXf nearest_sq(const Descriptors& q) const {
      HAMON_ASSERT(q.cols() == data_->pts.cols(), "query dimension " << q.cols() << " vs " << data_->pts.cols());
      Eigen::VectorXf out(q.rows());
      const nanoflann::SearchParams params(0, eps_, false);
      for (Eigen::Index i = 0; i < q.rows(); ++i) {
        std::size_t idx = 0;
        float d = 0;
        nanoflann::KNNResultSet<float, std::size_t> rs(1);
        rs.init(&idx, &d);
        tree_->findNeighbors(rs, q.row(i).data(), params);
        out(i) = d;
      }
      return out;
    }

   private:
    struct Adaptor {
      Descriptors pts;
      [[nodiscard]] std::size_t kdtree_get_point_count() const { return std::size_t(pts.rows()); }
      [[nodiscard]] float kdtree_get_pt(std::size_t i, std::size_t d) const { return pts(Eigen::Index(i), Eigen::Index(d)); }
      template <class BBox>
      bool kdtree_get_bbox(BBox&) const { return false; }
    };
    using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, Adaptor>, Adaptor, -1, std::size_t>;
    std::unique_ptr<Adaptor> data_;  // on the heap: the tree keeps a reference
    float eps_;
    std::unique_ptr<Tree> tree_;
  };
};

/// FLANN randomised kd-tree forest (Muja & Lowe), the seed's backend.
struct FlannNN {
  struct Options {
    int trees = 4;     ///< randomised kd-trees
    int checks = 128;  ///< leaves visited per query (more: slower, closer to exact)
    unsigned seed = 1; ///< FLANN's tree randomisation seed
  };
  static std::string name() { return "flann"; }
  class Index {
   public:
    Index(const Descriptors& points, const Options& opt) : pts_(points), checks_(opt.checks) {
      if (points.rows() == 0) throw InputError("nearest-neighbour index over no points");
      if (opt.trees < 1) throw ConfigError("FlannNN::Options.trees", "at least one tree");
      if (opt.checks < 1) throw ConfigError("FlannNN::Options.checks", "a positive number of checks");
      flann::seed_random(opt.seed);
      index_ = std::make_unique<flann::Index<flann::L2<float>>>(
          flann::Matrix<float>(pts_.data(), std::size_t(pts_.rows()), std::size_t(pts_.cols())),
          flann::KDTreeIndexParams(opt.trees));
      index_->buildIndex();
    }
    [[nodiscard]] Eigen::VectorXf nearest_sq(const Descriptors& q) const {
      HAMON_ASSERT(q.cols() == pts_.cols(), "query dimension " << q.cols() << " vs " << pts_.cols());
      Eigen::VectorXf out(q.rows());
      std::vector<std::size_t> idx(std::size_t(q.rows()));
      flann::Matrix<float> qm(const_cast<float*>(q.data()), std::size_t(q.rows()), std::size_t(q.cols()));
      flann::Matrix<std::size_t> im(idx.data(), idx.size(), 1);
      flann::Matrix<float> dm(out.data(), std::size_t(q.rows()), 1);
      flann::SearchParams sp(checks_);
      sp.cores = 1;
      index_->knnSearch(qm, im, dm, 1, sp);
      return out;
    }

   private:
    Descriptors pts_;  // FLANN keeps a pointer to the points
    int checks_;
    std::unique_ptr<flann::Index<flann::L2<float>>> index_;
  };
};

#endif  // HAMON_HAVE_FLANN

}  // namespace hamon::action
