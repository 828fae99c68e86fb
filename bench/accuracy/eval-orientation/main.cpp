// eval-orientation: body orientation from single depth frames (seed 3.5,
// Table 9) on held-apart rendered people (other shapes, poses and camera
// placements than the training set; 1 000 body shapes by default, so that
// the result does not depend on how close a few test shapes happen to be to
// the training ones), a quarter of them partly behind an occluder box. Orientation = torso yaw relative to the viewing direction
// (0 = facing the camera), -120..120 degrees as in the seed. Also reports the
// variants: torso groups only (the seed's rule) or all groups, with or
// without the direction forest that resolves a profile's front / back mirror.
//   build/bench/eval-orientation --model models/body_parts.hbp --picture docs/img/forest/orientation.png --error-picture docs/img/forest/orientation_errors.png
#include <CLI/CLI.hpp>
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <hamon/forest/body_parts.hpp>
#include <hamon/io/image_file.hpp>
#include <hamon/io/opencv_image.hpp>
#include <hamon/io/pictures.hpp>
#include <memory>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

using namespace hamon;

namespace {
struct Tally {
  std::size_t frames = 0, valid = 0, within2 = 0;
  double err = 0;
  std::vector<double> errs;
  void add(const forest::OrientationEstimate& e, double truth) {
    ++frames;
    if (!e.valid) return;
    ++valid;
    const double d = std::abs(double(e.orientation_deg) - truth);
    err += d;
    errs.push_back(d);
    within2 += d <= 2 * forest::OrientationBins::kWidthDeg;
  }
  double mean() const { return valid ? err / double(valid) : 0; }
  double median() const {
    if (errs.empty()) return 0;
    auto v = errs;
    std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(v.size() / 2), v.end());
    return v[v.size() / 2];
  }
  double valid_pct() const { return frames ? 100.0 * double(valid) / double(frames) : 0; }
  double within2_pct() const { return frames ? 100.0 * double(within2) / double(frames) : 0; }
};

struct FileCloser {
  void operator()(std::FILE* f) const { std::fclose(f); }
};

// An arrow for an orientation seen from above: 0 points down the image (towards the camera).
void arrow(cv::Mat& m, cv::Point c, double deg, cv::Scalar col) {
  const double a = deg * M_PI / 180.0;
  cv::arrowedLine(m, c, c + cv::Point(int(std::lround(-28 * std::sin(a))), int(std::lround(28 * std::cos(a)))), col, 2, cv::LINE_AA, 0, 0.3);
}
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"eval-orientation: single-frame body orientation on held-apart rendered people (seed 3.5, Table 9)"};
  std::string model_path = "models/body_parts.hbp", picture;
  int frames = 1000;
  forest::BodyPartDataOptions data;
  data.seed = 2002;  // the training command's people use data seed 1
  data.num_shapes = 1000;
  data.occluder_probability = 0.25;
  std::string bvh = std::string(HAMON_DATA_DIR) + "/mocap/cmu_02_01_walk.bvh";
  app.add_option("--model", model_path, "model file (hamon-train-parts)");
  app.add_option("--frames", frames, "held-apart people to evaluate");
  app.add_option("--data-seed", data.seed, "seed of the test people (not the training one)");
  app.add_option("--shapes", data.num_shapes, "body shapes (g, s) of the test people");
  app.add_option("--occluders", data.occluder_probability, "share of people partly behind an occluder box");
  app.add_option("--bvh", bvh, "BVH motion added to the procedural ones (empty: none)");
  forest::BodyPartOptions infer;
  app.add_option("--stride", infer.orientation.pixel_stride, "every n-th person pixel in u and v votes");
  app.add_option("--refine-bins", infer.orientation.refine_bins, "bins either side of the peak in the estimate");
  app.add_option("--peak-kernel", infer.orientation.peak_kernel_bins, "mean-shift kernel of the estimate's mode, bins (0: the peak window's mean)");
  bool torso_only = false;
  app.add_flag("--torso-only", torso_only, "hamon's estimate marginalises over the torso groups only (the seed's rule)");
  bool verbose = false;
  app.add_flag("--verbose", verbose, "print every frame with an error above 30 degrees");
  app.add_option("--picture", picture, "write a strip of people with true (green) and estimated (red) orientation");
  std::string error_picture;
  app.add_option("--error-picture", error_picture, "write the first 12 people estimated more than 60 degrees wrong, cropped to the person");
  std::string dump;
  app.add_option("--dump", dump, "write one CSV line per person: index, true and estimated degrees, occluded, valid, direction log odds, the 32-bin histogram, part side evidence, side score, the side feature count, the side features, the motion and the body shape g, s");
  CLI11_PARSE(app, argc, argv);
  try {
    if (torso_only) infer.orientation_all_groups = false;
    if (!bvh.empty()) data.bvh_files.emplace_back(bvh);
    const auto clf = forest::BodyPartClassifier::load(model_path, infer);
    if (!clf.has_orientation()) throw InputError("the model has no orientation forest");
    const forest::BodyPartDataGenerator gen(data);
    // hamon's estimate (the classifier's defaults) by subsets, and the
    // variants side by side: torso groups (seed 3.5) or all groups, with or
    // without the direction forest.
    Tally hamon_all, occluded, clear, facing, profile;
    Tally seed_rule, torso_dir, all_nodir, all_dir, fixed_rule;
    int direction_asked = 0, direction_right = 0;  // profiles where the direction forest decided
    int sides_asked = 0, sides_right = 0;          // profiles where hamon's estimate (direction + part sides) decided
    int fixed_asked = 0, fixed_right = 0;          // the same for the fixed rule (no side model)
    const std::array<int, forest::kNumOrientationGroups> every = {0, 1, 2, 3, 4, 5, 6};
    const auto* dir = clf.has_direction() ? &clf.model().direction : nullptr;
    std::vector<cv::Mat> tiles;
    std::vector<double> ms;  // hamon's estimate per person, one thread
    // closed however the run ends (an exception included), so what was written is kept
    const std::unique_ptr<std::FILE, FileCloser> dump_owner(dump.empty() ? nullptr : std::fopen(dump.c_str(), "w"));
    if (!dump.empty() && !dump_owner) throw FileError(dump, "cannot write");
    std::FILE* const dump_file = dump_owner.get();
    std::vector<cv::Mat> error_tiles;
    // One person: depth colour map with the true (green) and estimated (red)
    // orientation arrows; `crop`: the person's box, enlarged to a 160x240 tile.
    auto tile = [](const forest::BodyPartSample& s, const forest::OrientationEstimate& e, bool crop) {
      cv::Mat m = io::mat_of(io::depth_colormap(s.frame.depth_mm.view(), 800, 5000).view()).clone();
      std::vector<cv::Point> nz;
      cv::Mat mask(s.frame.mask.height(), s.frame.mask.width(), CV_8U, const_cast<std::uint8_t*>(s.frame.mask.data()));
      cv::findNonZero(mask, nz);
      if (crop && !nz.empty()) {
        const cv::Rect box = cv::boundingRect(nz);
        const int h = std::max(box.height + 20, 3 * (box.width + 20) / 2), w = 2 * h / 3;
        cv::Rect r(box.x + box.width / 2 - w / 2, box.y + box.height / 2 - h / 2, w, h);
        r &= cv::Rect(0, 0, m.cols, m.rows);
        cv::resize(m(r), m, cv::Size(160, 240), 0, 0, cv::INTER_NEAREST);
      }
      const cv::Rect box = (crop || nz.empty()) ? cv::Rect(0, 40, m.cols, 1) : cv::boundingRect(nz);
      cv::Point c(box.x + box.width / 2, std::max(35, box.y - 5));
      if (c.y > m.rows - 35) c.y = m.rows - 35;
      arrow(m, c, s.orientation_deg, cv::Scalar(0, 255, 0));
      if (e.valid) arrow(m, c, e.orientation_deg, cv::Scalar(255, 0, 0));
      char txt[64];
      std::snprintf(txt, sizeof txt, "true %.0f est %s%.0f", s.orientation_deg, e.valid ? "" : "invalid ", double(e.orientation_deg));
      cv::putText(m, txt, {4, m.rows - 8}, cv::FONT_HERSHEY_SIMPLEX, crop ? 0.38 : 0.45, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
      if (crop) cv::putText(m, s.motion.substr(0, 22), {4, 14}, cv::FONT_HERSHEY_SIMPLEX, 0.38, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
      return m;
    };
    TerminalProgressBar bar;
    for (int i = 0; i < frames; ++i) {
      const auto s = gen.sample(std::size_t(i));
      const auto t0 = std::chrono::steady_clock::now();
      // timed from the raw depth: prepare + estimate, as estimate_orientation does
      const auto prepared = clf.prepare(s.frame.depth_mm.view(), s.frame.mask.view());
      const auto e = clf.estimate_orientation_prepared(prepared.view());
      ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
      hamon_all.add(e, s.orientation_deg);
      if (e.direction_used && std::abs(s.orientation_deg) > 60)
        ++sides_asked, sides_right += (e.orientation_deg > 0) == (s.orientation_deg > 0);
      if (dump_file) {
        std::fprintf(dump_file, "%d,%.2f,%.2f,%d,%d,%.3f", i, s.orientation_deg, double(e.orientation_deg), int(s.occluded), int(e.valid),
                     double(e.direction_log_odds));
        for (float h : e.histogram) std::fprintf(dump_file, ",%.3f", double(h));
        std::fprintf(dump_file, ",%.4f,%.4f,%zu", double(e.part_side), double(e.side_score), e.side_features.size());
        for (float x : e.side_features) std::fprintf(dump_file, ",%.5f", double(x));
        std::fprintf(dump_file, ",%s,%.4f,%.4f\n", s.motion.c_str(), s.shape_g, s.shape_s);
      }
      if (verbose && e.valid && std::abs(e.orientation_deg - s.orientation_deg) > 30)
        std::printf("frame %d %s%s: true %.1f estimated %.1f (confidence %.2f, direction log odds %.1f)\n", i, s.motion.c_str(), s.occluded ? " occluded" : "",
                    s.orientation_deg, double(e.orientation_deg), double(e.confidence), double(e.direction_log_odds));
      (s.occluded ? occluded : clear).add(e, s.orientation_deg);
      (std::abs(s.orientation_deg) <= 60 ? facing : profile).add(e, s.orientation_deg);
      const auto& of = clf.model().orientation;
      const auto& oo = clf.options().orientation;
      seed_rule.add(forest::estimate_orientation(of, prepared.view(), forest::kTorsoGroups, oo), s.orientation_deg);
      all_nodir.add(forest::estimate_orientation(of, prepared.view(), every, oo), s.orientation_deg);
      if (dir) {
        torso_dir.add(forest::estimate_orientation(of, prepared.view(), forest::kTorsoGroups, oo, dir), s.orientation_deg);
        const auto ed = forest::estimate_orientation(of, prepared.view(), every, oo, dir);
        all_dir.add(ed, s.orientation_deg);
        if (ed.direction_used && std::abs(s.orientation_deg) > 60)
          ++direction_asked, direction_right += (ed.direction_log_odds > 0) == (s.orientation_deg > 0);
        // hamon's groups, direction forest and part sides, decided by the fixed rule instead of the side model
        const forest::PartSideEvidence fixed{&clf.model().parts, forest::kPartTurnedLeftSign};
        const auto ef = clf.options().orientation_all_groups ? forest::estimate_orientation(of, prepared.view(), every, oo, dir, fixed)
                                                             : forest::estimate_orientation(of, prepared.view(), forest::kTorsoGroups, oo, dir, fixed);
        fixed_rule.add(ef, s.orientation_deg);
        if (ef.direction_used && std::abs(s.orientation_deg) > 60)
          ++fixed_asked, fixed_right += (ef.orientation_deg > 0) == (s.orientation_deg > 0);
      }
      if (!picture.empty() && tiles.size() < 6 && (i % 3 == 0 || s.occluded)) tiles.push_back(tile(s, e, false));
      if (!error_picture.empty() && error_tiles.size() < 12 && e.valid && std::abs(e.orientation_deg - s.orientation_deg) > 60)
        error_tiles.push_back(tile(s, e, true));
      bar(std::size_t(i + 1), std::size_t(frames), "evaluating");
    }
    std::printf("\n%-34s %8s %10s %10s %10s %10s\n", "set", "frames", "valid_%", "mean_deg", "median_deg", "within2_%");
    auto row = [](const char* n, const Tally& t) {
      std::printf("%-34s %8zu %10.2f %10.2f %10.2f %10.2f\n", n, t.frames, t.valid_pct(), t.mean(), t.median(), t.within2_pct());
    };
    const bool side_model = !clf.model().side.empty();
    std::printf("hamon's estimate (%s groups%s):\n", clf.options().orientation_all_groups ? "all" : "torso",
                !(dir && clf.options().orientation.use_direction) ? ""
                : side_model                                      ? " + direction forest + part sides, side model"
                : clf.options().orientation.part_side_weight > 0  ? " + direction forest + part sides"
                                                                  : " + direction forest");
    row("all people", hamon_all);
    row("  unoccluded", clear);
    row("  partly occluded", occluded);
    row("  |true| <= 60 (towards the camera)", facing);
    row("  |true| > 60 (profiles)", profile);
    std::printf("variants (all people):\n");
    row("torso groups (seed 3.5 rule)", seed_rule);
    row("all groups", all_nodir);
    if (dir) {
      row("torso groups + direction forest", torso_dir);
      row("all groups + direction forest only", all_dir);
      row("hamon's groups + both, fixed rule", fixed_rule);
      std::printf("direction forest: right side on %d of %d profiles it decided (%.1f %%)\n", direction_right, direction_asked,
                  direction_asked ? 100.0 * direction_right / direction_asked : 0.0);
      std::printf("fixed rule (direction log odds + %.2f x part sides): right side on %d of %d profiles (%.1f %%)\n",
                  double(clf.options().orientation.part_side_weight), fixed_right, fixed_asked, fixed_asked ? 100.0 * fixed_right / fixed_asked : 0.0);
      std::printf("hamon's estimate (%s): right side on %d of %d profiles (%.1f %%)\n", side_model ? "side model" : "fixed rule", sides_right,
                  sides_asked, sides_asked ? 100.0 * sides_right / sides_asked : 0.0);
    }
    std::nth_element(ms.begin(), ms.begin() + std::ptrdiff_t(ms.size() / 2), ms.end());
    std::printf("hamon's estimate: median %.2f ms per person (one thread, %dx%d frames)\n", ms.empty() ? 0.0 : ms[ms.size() / 2],
                data.intrinsics.width, data.intrinsics.height);
    // tiles in rows of `per_row`, padded with black ones
    auto write_strip = [](const std::string& path, std::vector<cv::Mat> t, std::size_t per_row) {
      if (path.empty() || t.empty()) return;
      while (t.size() % per_row) t.push_back(cv::Mat::zeros(t[0].size(), t[0].type()));
      std::vector<cv::Mat> rows;
      for (std::size_t k = 0; k < t.size(); k += per_row) {
        cv::Mat r;
        cv::hconcat(std::vector<cv::Mat>(t.begin() + std::ptrdiff_t(k), t.begin() + std::ptrdiff_t(k + per_row)), r);
        rows.push_back(r);
      }
      cv::Mat all;
      cv::vconcat(rows, all);
      io::write_image(path, io::image_from<Rgb8>(all));
      std::printf("wrote %s\n", path.c_str());
    };
    write_strip(picture, tiles, 3);
    write_strip(error_picture, error_tiles, 6);
    std::printf("RESULT orient_err_deg=%.2f within2_pct=%.2f valid_pct=%.2f median_err_deg=%.2f occluded_err_deg=%.2f facing60_err_deg=%.2f "
                "facing60_within2_pct=%.2f seed_rule_err_deg=%.2f all_groups_err_deg=%.2f torso_direction_err_deg=%.2f fixed_rule_err_deg=%.2f frames=%d\n",
                hamon_all.mean(), hamon_all.within2_pct(), hamon_all.valid_pct(), hamon_all.median(), occluded.mean(), facing.mean(),
                facing.within2_pct(), seed_rule.mean(), all_nodir.mean(), dir ? torso_dir.mean() : -1.0, dir ? fixed_rule.mean() : -1.0, frames);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "eval-orientation: %s\n", e.what());
    return 1;
  }
}
