// eval-bodyparts: per-pixel part accuracy and mean-shift joint accuracy of
// the body-part classifier (seed 5.2.1) on held-apart rendered people (other
// body shapes, poses, orientations and camera placements than the training
// set: a different data seed), with the Kinect sensor model.
//   build/bench/eval-bodyparts --model models/body_parts.hbp --frames 300 --picture docs/img/forest/bodyparts.png
#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <hamon/forest/body_parts.hpp>
#include <hamon/io/image_file.hpp>
#include <hamon/io/opencv_image.hpp>
#include <hamon/io/pictures.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

using namespace hamon;

namespace {
ColorImage colorize_parts(const LabelImage& l) {
  ColorImage out(l.width(), l.height(), Rgb8{0, 0, 0});
  for (std::size_t i = 0; i < l.size(); ++i)
    if (l.data()[i] != forest::kNotPerson) out.data()[i] = render::label_color(std::uint8_t(l.data()[i] + 1));
  return out;
}
double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(v.size() / 2), v.end());
  return v[v.size() / 2];
}
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"eval-bodyparts: per-pixel part accuracy and mean-shift joint error on held-apart rendered people (seed 5.2.1)"};
  std::string model_path = "models/body_parts.hbp", picture;
  int frames = 300;
  forest::BodyPartDataOptions data;
  data.seed = 1001;  // the training command's people use data seed 1
  std::string bvh = std::string(HAMON_DATA_DIR) + "/mocap/cmu_02_01_walk.bvh";
  app.add_option("--model", model_path, "model file (hamon-train-parts)");
  app.add_option("--frames", frames, "held-apart people to evaluate");
  app.add_option("--data-seed", data.seed, "seed of the test people (not the training one)");
  app.add_option("--occluders", data.occluder_probability, "share of people behind an occluder box");
  app.add_option("--shapes", data.num_shapes, "body shapes (g, s) of the test people");
  app.add_option("--bvh", bvh, "BVH motion added to the procedural ones (empty: none)");
  forest::BodyPartOptions infer;
  app.add_option("--bandwidth", infer.mean_shift.bandwidth_m, "mean-shift kernel width, metres (the model is calibrated for its training value)");
  app.add_option("--min-prob", infer.min_part_probability, "part probability below which a pixel does not vote");
  app.add_option("--picture", picture, "write depth | truth | labels + joints of three people here");
  CLI11_PARSE(app, argc, argv);
  try {
    if (!bvh.empty()) data.bvh_files.emplace_back(bvh);
    const auto clf = forest::BodyPartClassifier::load(model_path, infer);
    const forest::BodyPartDataGenerator gen(data);
    std::size_t px = 0, px_ok = 0, px_coarse_ok = 0;
    std::array<std::size_t, forest::kNumBodyParts> part_n{}, part_ok{};
    std::array<std::vector<double>, kJointCount> err;
    std::array<std::size_t, kJointCount> within{}, present{};
    std::vector<double> ms;
    std::vector<cv::Mat> rows;
    TerminalProgressBar bar;
    for (int i = 0; i < frames; ++i) {
      const auto s = gen.sample(std::size_t(i));
      const auto& f = s.frame;
      const auto t0 = std::chrono::steady_clock::now();
      const auto prepared = clf.prepare(f.depth_mm.view(), f.mask.view());
      const auto pp = clf.probabilities(prepared.view());
      std::optional<forest::JointEstimate> est;
      if (pp.pixels.size() >= std::size_t(clf.options().min_pixels)) est = clf.joints_from(pp, prepared.view(), f.intrinsics);
      ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
      const auto lab = pp.labels();
      for (std::size_t k = 0; k < lab.size(); ++k) {
        const auto g = s.parts.data()[k], p = lab.data()[k];
        if (g == forest::kNotPerson || p == forest::kNotPerson) continue;
        ++px;
        ++part_n[g];
        px_ok += g == p;
        part_ok[g] += g == p;
        px_coarse_ok += forest::kCoarsePartOf[g] == forest::kCoarsePartOf[p];
      }
      for (std::size_t j = 0; j < kJointCount; ++j) {
        ++present[j];
        if (!est || !est->skeleton.known(Joint(j))) continue;
        const double e = (est->skeleton.positions[j] - f.joints_cam.positions[j]).norm();
        err[j].push_back(e);
        within[j] += e < 0.1;
      }
      // pictures of people fully in view, cropped to a 160-pixel-wide strip
      std::vector<cv::Point> nz;
      if (!picture.empty() && rows.size() < 3) cv::findNonZero(cv::Mat(f.mask.height(), f.mask.width(), CV_8U, const_cast<std::uint8_t*>(f.mask.data())), nz);
      const cv::Rect bb = nz.empty() ? cv::Rect() : cv::boundingRect(nz);
      if (!nz.empty() && bb.y > 2 && bb.y + bb.height < f.mask.height() - 2 && bb.height > 80) {
        auto depth = io::depth_colormap(f.depth_mm.view(), 800, 5000);
        auto truth = colorize_parts(s.parts);
        auto pred = colorize_parts(lab);
        io::draw_skeleton(truth.view(), f.joints_cam, f.intrinsics, {255, 255, 255}, 1);
        if (est) io::draw_skeleton(pred.view(), est->skeleton, f.intrinsics, {255, 255, 255}, 1);
        io::draw_label(truth.view(), "truth", std::clamp(bb.x + bb.width / 2 - 76, 0, f.mask.width() - 160) + 4, 14);
        io::draw_label(pred.view(), "forest", std::clamp(bb.x + bb.width / 2 - 76, 0, f.mask.width() - 160) + 4, 14);
        const int x0 = std::clamp(bb.x + bb.width / 2 - 80, 0, f.mask.width() - 160);
        const cv::Rect crop(x0, 0, 160, f.mask.height());
        cv::Mat row;
        cv::hconcat(std::vector<cv::Mat>{io::mat_of(depth.view())(crop).clone(), io::mat_of(truth.view())(crop).clone(),
                                         io::mat_of(pred.view())(crop).clone()}, row);
        rows.push_back(row);
      }
      bar(std::size_t(i + 1), std::size_t(frames), "evaluating");
    }
    std::printf("\n%-22s %8s %8s %8s\n", "part", "pixels", "acc_%", "");
    for (int k = 0; k < forest::kNumBodyParts; ++k)
      std::printf("%-22s %8zu %8.1f\n", std::string(forest::kBodyPartNames[std::size_t(k)]).c_str(), part_n[std::size_t(k)],
                  part_n[std::size_t(k)] ? 100.0 * double(part_ok[std::size_t(k)]) / double(part_n[std::size_t(k)]) : 0.0);
    std::printf("\n%-16s %8s %10s %10s %10s\n", "joint", "found_%", "mean_err_m", "median_m", "acc@0.1_%");
    double err_sum = 0, acc_sum = 0;
    std::size_t err_n = 0;
    for (std::size_t j = 0; j < kJointCount; ++j) {
      double m = 0;
      for (double e : err[j]) m += e;
      err_sum += m;
      err_n += err[j].size();
      const double acc = 100.0 * double(within[j]) / double(present[j]);
      acc_sum += acc;
      std::printf("%-16s %8.1f %10.3f %10.3f %10.1f\n", std::string(kJointNames[j]).c_str(), 100.0 * double(err[j].size()) / double(present[j]),
                  err[j].empty() ? 0.0 : m / double(err[j].size()), median(err[j]), acc);
    }
    const double pixel_acc = 100.0 * double(px_ok) / double(std::max<std::size_t>(1, px));
    const double coarse_acc = 100.0 * double(px_coarse_ok) / double(std::max<std::size_t>(1, px));
    const double joint_err = err_n ? err_sum / double(err_n) : 0.0;
    const double joint_acc = acc_sum / double(kJointCount);
    std::printf("\n%d people, %zu pixels; 22-part accuracy %.2f %%, 10-part accuracy %.2f %%; median %.2f ms per person (classification + mean shift)\n",
                frames, px, pixel_acc, coarse_acc, median(ms));
    if (!picture.empty() && !rows.empty()) {
      cv::Mat all;
      cv::vconcat(rows, all);
      io::write_image(picture, io::image_from<Rgb8>(all));
      std::printf("wrote %s\n", picture.c_str());
    }
    std::printf("RESULT pixel_acc_pct=%.2f joint_err_m=%.4f joint_acc10_pct=%.2f coarse_acc_pct=%.2f ms_per_frame=%.2f frames=%d\n", pixel_acc,
                joint_err, joint_acc, coarse_acc, median(ms), frames);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "eval-bodyparts: %s\n", e.what());
    return 1;
  }
}
