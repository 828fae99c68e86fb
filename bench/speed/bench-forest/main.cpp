// bench-forest: per-frame body-part classification time of PCL's three
// depth-20 people trees on a QVGA depth image with a person-sized foreground
// (one core, median), hamon's own depth-comparison forest of the same shape
// trained on synthetic people, and hamon's forest against cv::ml::RTrees
// trained on the same precomputed features with the same depth and tree
// count (training throughput and per-pixel prediction time).
#include <CLI/CLI.hpp>
#include <opencv2/ml.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <numeric>

#include "hamon/core/intrinsics.hpp"
#include "hamon/forest.hpp"
#include "hamon/forest/pcl_people_forest.hpp"
#include "hamon/io/image_file.hpp"

using namespace hamon;
using namespace hamon::forest;
using Clock = std::chrono::steady_clock;

namespace {

// Timings are the calling thread's CPU time (one core), so that other work on
// a shared machine does not inflate them; training with 2 threads is timed by the wall clock.
double cpu_now() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}
double seconds_since(double t0) { return cpu_now() - t0; }
double wall_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }
double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : (v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]));
}

// A person-like depth blob: head, torso, arms and legs as chains of spheres
// (metres, camera frame, y down), z-buffered into a QVGA depth image, with
// per-pixel part labels 0 head, 1 torso, 2/3 left/right arm, 4/5 left/right leg.
struct Person {
  DepthImageMm depth;  // background = 65535 (PCL's prepared foreground depth)
  LabelImage parts;    // 255 = background
};
Person make_person(Rng& rng, const Intrinsics& K) {
  Person p{DepthImageMm(K.width, K.height, kPclBackgroundDepth), LabelImage(K.width, K.height, 255)};
  const double z0 = rng.uniform(2.0, 3.2), x0 = rng.uniform(-0.4, 0.4), feet_y = 1.0;
  const double la = rng.uniform(-0.6, 0.9), ra = rng.uniform(-0.6, 0.9), ll = rng.uniform(-0.25, 0.25), rl = rng.uniform(-0.25, 0.25);
  using V = Eigen::Vector3d;
  auto at = [&](double x, double y, double z) { return V(x0 + x, feet_y + y, z0 + z); };
  struct Seg { V a, b; double r; std::uint8_t label; };
  const V neck = at(0, -1.45, 0), pelvis = at(0, -0.95, 0);
  const V ls = at(-0.19, -1.4, 0), rs = at(0.19, -1.4, 0), lh = at(-0.1, -0.92, 0), rh = at(0.1, -0.92, 0);
  const V le = ls + V(-std::sin(la) * 0.28, std::cos(la) * 0.28, -0.05), re = rs + V(std::sin(ra) * 0.28, std::cos(ra) * 0.28, -0.05);
  const V lw = le + V(-std::sin(la * 1.3) * 0.26, std::cos(la * 1.3) * 0.26, -0.08), rw = re + V(std::sin(ra * 1.3) * 0.26, std::cos(ra * 1.3) * 0.26, -0.08);
  const V lk = lh + V(std::sin(ll) * 0.45, std::cos(ll) * 0.45, 0), rk = rh + V(std::sin(rl) * 0.45, std::cos(rl) * 0.45, 0);
  const V lf = lk + V(0, 0.45, 0.03), rf = rk + V(0, 0.45, 0.03);
  const Seg segs[] = {{at(0, -1.62, 0), at(0, -1.6, 0), 0.11, 0}, {neck, pelvis, 0.14, 1}, {ls, lh, 0.09, 1}, {rs, rh, 0.09, 1},
                      {ls, le, 0.05, 2}, {le, lw, 0.045, 2}, {rs, re, 0.05, 3}, {re, rw, 0.045, 3},
                      {lh, lk, 0.075, 4}, {lk, lf, 0.06, 4}, {rh, rk, 0.075, 5}, {rk, rf, 0.06, 5}};
  for (const auto& s : segs) {
    const int steps = std::max(1, int((s.b - s.a).norm() / 0.01));
    for (int i = 0; i <= steps; ++i) {
      const V c = s.a + (s.b - s.a) * (double(i) / steps);
      const auto uv = K.project<double>(c);
      const double rp = K.fx * s.r / c.z();
      for (int v = int(uv.y() - rp); v <= int(uv.y() + rp) + 1; ++v)
        for (int u = int(uv.x() - rp); u <= int(uv.x() + rp) + 1; ++u) {
          if (!K.contains(u, v)) continue;
          const double du = (u - uv.x()) / rp, dv = (v - uv.y()) / rp, q = du * du + dv * dv;
          if (q > 1) continue;
          const auto mm = std::uint16_t(std::lround(1000 * (c.z() - s.r * std::sqrt(1 - q))));
          if (mm < p.depth(u, v)) {
            p.depth(u, v) = mm;
            p.parts(u, v) = s.label;
          }
        }
    }
  }
  return p;
}

std::size_t count_foreground(const Person& p) {
  std::size_t n = 0;
  for (auto l : p.parts.pixels()) n += l != 255;
  return n;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"bench-forest: body-part forest speed (PCL trees, hamon forest, cv::ml::RTrees)"};
  std::string data = std::string(HAMON_DATA_DIR) + "/pcl-people-forest";
  int frames = 30, train_frames = 40, pixels_per_frame = 2000, features = 64, rt_trees = 3, rt_depth = 20;
  std::string picture;
  bool pcl_only = false;
  app.add_option("--data", data, "folder with forest{1,2,3}_tree_20.txt.bz2");
  app.add_option("--frames", frames, "timed frames");
  app.add_option("--train-frames", train_frames, "synthetic frames for training");
  app.add_option("--pixels", pixels_per_frame, "training pixels per frame");
  app.add_option("--features", features, "precomputed depth features for the RTrees comparison");
  app.add_option("--picture", picture, "write the PCL labels of one frame as PNG (e.g. docs/img/forest/pcl_labels.png)");
  app.add_flag("--pcl-only", pcl_only, "time the PCL trees only (no training, no RTrees)");
  CLI11_PARSE(app, argc, argv);

  const auto K = Intrinsics::kinect_qvga();
  Rng rng(2024);
  std::vector<Person> test;
  for (int i = 0; i < frames; ++i) test.push_back(make_person(rng, K));
  double fg = 0;
  for (const auto& p : test) fg += double(count_foreground(p));
  fg /= frames;
  std::printf("QVGA %dx%d, person foreground %.0f px on average, %d frames, one thread\n", K.width, K.height, fg, frames);

  // 1. PCL's trees, PCL semantics.
  auto t0 = cpu_now();
  const auto pcl = PclPeopleForest::load({data + "/forest1_tree_20.txt.bz2", data + "/forest2_tree_20.txt.bz2", data + "/forest3_tree_20.txt.bz2"});
  std::printf("loaded 3 PCL trees (depth %d) in %.2f s\n", pcl.trees()[0].depth, seconds_since(t0));
  std::vector<double> ms_pcl;
  std::size_t head_above = 0;
  for (const auto& p : test) {
    t0 = cpu_now();
    const auto labels = pcl.label(p.depth.view());
    ms_pcl.push_back(1e3 * seconds_since(t0));
    (void)labels;
  }
  if (!picture.empty()) {
    const auto labels = pcl.label(test[0].depth.view());
    io::write_image(picture, colorize_pcl_labels(labels.view()));
    std::printf("wrote %s\n", picture.c_str());
  }
  (void)head_above;
  const double pcl_ms = median(ms_pcl);
  std::printf("PCL trees x3, depth 20:           %.2f ms/frame (median), %.3f us per foreground pixel\n", pcl_ms, 1e3 * pcl_ms / fg);

  if (pcl_only) {
    std::printf("RESULT ms_per_frame=%.3f fg_pixels=%.0f\n", pcl_ms, fg);
    return 0;
  }
  // 2. hamon's depth-comparison forest, 3 trees of depth 20, trained on synthetic people.
  DepthPixelSamples train;
  train.feature = DepthFeature({.max_offset_pxm = 120.f, .background_mm = kPclBackgroundDepth, .unary_probability = 0.3f});
  std::vector<std::uint16_t> labels;
  for (int i = 0; i < train_frames; ++i) {
    const auto p = make_person(rng, K);
    train.images.push_back(train.feature.prepare_depth(p.depth.view()));
    std::vector<DepthPixelSamples::Pixel> fgpx;
    for (int v = 0; v < K.height; ++v)
      for (int u = 0; u < K.width; ++u)
        if (p.parts(u, v) != 255) fgpx.push_back({std::uint32_t(i), std::uint16_t(u), std::uint16_t(v)});
    for (int k = 0; k < pixels_per_frame; ++k) {
      const auto& px = fgpx[std::size_t(rng.uniform_int(0, std::int64_t(fgpx.size()) - 1))];
      train.pixels.push_back(px);
      labels.push_back(p.parts(px.u, px.v));
    }
  }
  TrainOptions opt;
  opt.num_trees = 3;
  opt.max_depth = 20;
  opt.num_features = 200;
  opt.num_thresholds = 20;
  opt.min_samples_split = 10;
  opt.threads = 1;
  opt.seed = 1;
  double train_px_per_cpu_s = 0;
  Forest<DepthFeature> hforest;
  for (int threads : {1, 2}) {
    opt.threads = threads;
    const auto w0 = Clock::now();
    timespec c0{}, c1{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &c0);
    const auto f = train_forest(train.feature, train, ClassHistogramObjective(labels, 6), opt);
    const double s = wall_since(w0);
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &c1);
    const double cpu = double(c1.tv_sec - c0.tv_sec) + 1e-9 * double(c1.tv_nsec - c0.tv_nsec);
    if (threads == 1) train_px_per_cpu_s = double(train.size()) * 3 / cpu;
    hforest = f;  // both runs give the same forest (deterministic for the seed)
    std::printf("hamon depth forest training, %d thread(s): %zu pixels x 3 trees x %d candidates: %.2f s wall, %.2f s CPU, %.0f k pixel-trees per CPU second (%zu nodes)\n",
                threads, train.size(), opt.num_features, s, cpu, 1e-3 * double(train.size()) * 3 / cpu, f.num_nodes());
  }
  opt.threads = 2;
  int max_depth = 0;
  for (const auto& t : hforest.trees()) max_depth = std::max(max_depth, t.depth);
  std::vector<double> ms_h;
  std::size_t correct = 0, total = 0;
  for (const auto& p : test) {
    const auto img = hforest.feature().prepare_depth(p.depth.view());
    t0 = cpu_now();
    const auto out = label_depth_image(hforest, img.view(), 255);
    ms_h.push_back(1e3 * seconds_since(t0));
    for (std::size_t i = 0; i < out.size(); ++i)
      if (p.parts.pixels()[i] != 255) correct += out.pixels()[i] == p.parts.pixels()[i], ++total;
  }
  const double h_ms = median(ms_h);
  std::printf("hamon depth forest x3 (deepest leaf %d): %.2f ms/frame (median), %.3f us per foreground pixel, synthetic part accuracy %.1f %%\n",
              max_depth, h_ms, 1e3 * h_ms / fg, 100.0 * double(correct) / double(total));

  // 3. hamon vs cv::ml::RTrees on the same precomputed features.
  Rng frng(77);
  std::vector<DepthFeature::Params> fparams;
  for (int k = 0; k < features; ++k) fparams.push_back(train.feature.sample(frng));
  const std::size_t n = train.size();
  std::vector<float> X(n * std::size_t(features));
  for (std::size_t i = 0; i < n; ++i)
    for (int k = 0; k < features; ++k) X[i * features + k] = train.feature.response(fparams[k], train.query(i));
  TrainOptions vopt = opt;
  vopt.num_trees = rt_trees;
  vopt.max_depth = rt_depth;
  vopt.num_features = int(std::lround(std::sqrt(features)));  // RTrees' default active variable count
  vopt.threads = 1;
  t0 = cpu_now();
  const auto vforest = train_forest(VectorFeature({std::uint32_t(features)}), MatrixSamples(X, std::size_t(features)), ClassHistogramObjective(labels, 6), vopt);
  const double h_train = seconds_since(t0);

  cv::Mat Xm(int(n), features, CV_32F, X.data());
  cv::Mat Ym(int(n), 1, CV_32S);
  for (std::size_t i = 0; i < n; ++i) Ym.at<int>(int(i)) = labels[i];
  cv::setNumThreads(1);
  auto rt = cv::ml::RTrees::create();
  rt->setMaxDepth(rt_depth);
  rt->setMinSampleCount(int(vopt.min_samples_split));
  rt->setActiveVarCount(vopt.num_features);
  rt->setCalculateVarImportance(false);
  rt->setTermCriteria(cv::TermCriteria(cv::TermCriteria::MAX_ITER, rt_trees, 0));
  t0 = cpu_now();
  rt->train(cv::ml::TrainData::create(Xm, cv::ml::ROW_SAMPLE, Ym));
  const double rt_train = seconds_since(t0);

  // predict over the test frames' foreground pixels (features precomputed, not timed)
  std::vector<float> Xt;
  std::vector<int> yt;
  for (const auto& p : test) {
    const auto img = train.feature.prepare_depth(p.depth.view());
    for (int v = 0; v < K.height; ++v)
      for (int u = 0; u < K.width; ++u) {
        if (p.parts(u, v) == 255) continue;
        const auto q = train.feature.query(img.view(), u, v);
        for (int k = 0; k < features; ++k) Xt.push_back(train.feature.response(fparams[k], q));
        yt.push_back(p.parts(u, v));
      }
  }
  const std::size_t nt = yt.size();
  std::vector<double> us_h, us_rt;
  std::size_t ch = 0, crt = 0;
  cv::Mat Xtm(int(nt), features, CV_32F, Xt.data());
  for (int rep = 0; rep < 5; ++rep) {
    t0 = cpu_now();
    // a frame's pixels tree by tree through the interleaved batch traversal, then the argmax
    std::vector<float> acc(nt * 6, 0.f);
    std::vector<const float*> lv(nt);
    for (std::size_t t = 0; t < vforest.num_trees(); ++t) {
      vforest.leaves_batch(t, nt, [&](std::size_t i) { return &Xt[i * features]; }, lv.data());
      for (std::size_t i = 0; i < nt; ++i)
        for (int k = 0; k < 6; ++k) acc[i * 6 + k] += lv[i][k];
    }
    ch = 0;
    for (std::size_t i = 0; i < nt; ++i) ch += int(std::max_element(&acc[i * 6], &acc[i * 6 + 6]) - &acc[i * 6]) == yt[i];
    us_h.push_back(1e6 * seconds_since(t0) / double(nt));
    cv::Mat out;
    t0 = cpu_now();
    rt->predict(Xtm, out);
    us_rt.push_back(1e6 * seconds_since(t0) / double(nt));
    crt = 0;
    for (std::size_t i = 0; i < nt; ++i) crt += int(out.at<float>(int(i))) == yt[i];
  }
  const double hu = median(us_h), ru = median(us_rt);
  std::printf("precomputed %d features, %zu training pixels, %d trees, depth %d, %d candidates per node:\n", features, n, rt_trees, rt_depth, vopt.num_features);
  std::printf("  train: hamon %.2f s (%.0f k samples/s), cv::ml::RTrees %.2f s (%.0f k samples/s), ratio %.2f\n", h_train,
              1e-3 * double(n) / h_train, rt_train, 1e-3 * double(n) / rt_train, rt_train / h_train);
  std::printf("  predict: hamon %.3f us/pixel (acc %.1f %%), cv::ml::RTrees %.3f us/pixel (acc %.1f %%), ratio %.2f\n", hu,
              100.0 * double(ch) / double(nt), ru, 100.0 * double(crt) / double(nt), ru / hu);
  std::printf("RESULT ms_per_frame=%.3f speedup_vs_rtrees=%.2f hamon_ms_per_frame=%.3f train_speedup_vs_rtrees=%.2f train_kpx_per_s=%.1f fg_pixels=%.0f\n", pcl_ms,
              ru / hu, h_ms, rt_train / h_train, 1e-3 * train_px_per_cpu_s, fg);
  return 0;
}
