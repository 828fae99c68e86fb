// hamon-legs: the laser leg detector and people tracker (seed 3.6) over a
// ROS bag. One or more LaserScan topics, each with its mounting pose on the
// robot base, are merged into one 360-degree scan; clusters are classified
// by a trained forest, post-processed, paired into people and tracked. Writes
// the confirmed tracks as JSON lines and a top-down picture of the tracks.
#include <CLI/CLI.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cstdio>
#include <filesystem>
#include <map>
#include <optional>
#include <sstream>

#include "hamon/core/progress.hpp"
#include "hamon/detect/leg_detector.hpp"
#include "hamon/detect/leg_tracker.hpp"
#include "hamon/io/json_lines.hpp"
#include "hamon/io/leg_bag.hpp"

using namespace hamon;
using namespace hamon::detect;

namespace {
// Trains the default classifier from the leg_tracker bags (all annotated
// positives and every cluster of negative_2.bag), as eval-legs does.
LegClassifier train_default(const std::filesystem::path& data) {
  std::vector<LegFeatureRow> rows;
  std::vector<std::uint8_t> labels;
  for (const char* f : {"positive_1_extracted.bag", "positive_2_extracted.bag", "positive_3_extracted.bag", "positive_4_extracted.bag"})
    for (const auto& a : io::read_annotated_leg_bag(data / f)) add_annotated_leg_rows(a.scan, a.legs, 0.1, rows, labels);
  io::RosBag neg(data / "negative_2.bag");
  for (const auto& c : neg.connections())
    for (const auto& s : io::read_scans(neg, c.topic)) add_non_leg_rows(s, rows, labels);
  auto opt = LegClassifier::default_options();
  opt.threads = 2;
  TerminalProgressBar bar;
  return LegClassifier::train(rows, labels, opt, true, [&](std::size_t d, std::size_t t, std::string_view s) { bar(d, t, s); });
}
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"hamon-legs: laser leg detection and people tracking over a ROS bag (seed 3.6)"};
  std::string data = std::string(HAMON_DATA_DIR) + "/laser-legs";
  std::string bag_path = data + "/positive_4_extracted.bag", model = "legs-forest.hrf", out_png = "legs-tracks.png", out_json;
  std::vector<std::string> topics = {"/training_scan"};
  std::vector<std::string> mounts;
  double threshold = 0.5;
  bool partner = false;
  app.add_option("--bag", bag_path, "ROS bag with LaserScan topics");
  app.add_option("--topic", topics, "LaserScan topic(s); several are merged into one 360-degree scan");
  app.add_option("--mount", mounts, "mounting pose 'x,y,yaw' (m, m, rad) of each topic's scanner on the base (default 0,0,0)");
  app.add_option("--model", model, "leg classifier (trained from --data and saved here when absent)");
  app.add_option("--data", data, "folder of the leg_tracker bags (for training a missing model)");
  app.add_option("--threshold", threshold, "leg probability threshold");
  app.add_flag("--partner", partner, "drop legs without a partner leg within 0.8 m (the seed's rule; off by default, docs/legs.md)");
  PeopleTrackerOptions tracker_opt;
  bool hits_rule = false;
  app.add_flag("--hits", hits_rule, "confirm a person after 3 updates of any kind, births from leg pairs only (hamon's earlier rule); "
               "the default also weighs the legs' probabilities and lets a confident lone leg start a person (docs/legs.md)");
  std::optional<bool> lone_births;  // as given, over either rule's default
  app.add_flag_function("--lone-births,!--no-lone-births", [&](std::int64_t n) { lone_births = n > 0; },
                        "a lone leg may start a tentative person track");
  app.add_option("--lone-penalty", tracker_opt.lone_leg_penalty, "evidence a lone leg pays (higher: fewer people from one leg)");
  app.add_option("--png", out_png, "top-down picture of the tracks");
  app.add_option("--json", out_json, "confirmed tracks per scan as JSON lines");
  CLI11_PARSE(app, argc, argv);
  try {
    LegClassifier clf;
    if (std::filesystem::exists(model)) {
      clf = LegClassifier::load(model);
    } else {
      std::fprintf(stderr, "no model %s: training one from %s\n", model.c_str(), data.c_str());
      clf = train_default(data);
      clf.save(model);
    }
    std::vector<Pose2D> base_T_scanner(topics.size());
    for (std::size_t i = 0; i < mounts.size() && i < topics.size(); ++i) {
      std::stringstream ss(mounts[i]);
      char c1 = 0, c2 = 0;
      if (!(ss >> base_T_scanner[i].x >> c1 >> base_T_scanner[i].y >> c2 >> base_T_scanner[i].yaw) || c1 != ',' || c2 != ',')
        throw ConfigError("mount", "x,y,yaw for topic " + topics[i]);
    }
    io::RosBag bag(bag_path);
    std::vector<std::vector<Scan2D>> streams;
    for (const auto& t : topics) streams.push_back(io::read_scans(bag, t));
    std::size_t n = streams[0].size();
    for (const auto& s : streams) n = std::min(n, s.size());
    std::unique_ptr<io::JsonLinesWriter> json;
    if (!out_json.empty()) json = std::make_unique<io::JsonLinesWriter>(out_json);

    LegFilter filter({.min_probability = threshold, .require_partner = partner});
    if (hits_rule) tracker_opt.use_hits_rule();  // the earlier tracker
    if (lone_births) tracker_opt.lone_leg_births = *lone_births;
    PeopleTracker tracker(tracker_opt);
    std::map<int, std::vector<Eigen::Vector2d>> trails;
    std::vector<Eigen::Vector2d> cloud;
    std::size_t detections = 0;
    for (std::size_t i = 0; i < n; ++i) {
      // scans of the same index are taken as simultaneous (bags carry no /tf here)
      Scan2D scan;
      if (streams.size() == 1 && base_T_scanner[0].x == 0 && base_T_scanner[0].y == 0 && base_T_scanner[0].yaw == 0) {
        scan = streams[0][i];
      } else {
        std::vector<Scan2D> now;
        for (const auto& s : streams) now.push_back(s[i]);
        scan = merge_scans(now, base_T_scanner, streams[0][i].angle_increment);
      }
      const auto r = detect_leg_candidates(scan, clf);
      const auto legs = filter.update(r.candidates, scan.stamp_s);
      detections += legs.size();
      const auto people = tracker.update(scan.stamp_s, legs);
      if (i % 10 == 0)
        for (std::size_t b = 0; b < scan.size(); ++b)
          if (scan.valid(b)) cloud.push_back(scan.point(b));
      nlohmann::json rec = {{"t", scan.stamp_s}, {"people", nlohmann::json::array()}};
      for (const auto& p : people) {
        trails[p.id].push_back(p.position());
        rec["people"].push_back({{"id", p.id}, {"x", p.position().x()}, {"y", p.position().y()}, {"vx", p.velocity().x()}, {"vy", p.velocity().y()}});
      }
      if (json) json->write(rec);
    }
    // Picture: base at the bottom centre, x forward = up.
    const int W = 800, H = 800;
    const double scale = 120;
    const cv::Point origin(W / 2, H - 80);
    auto px = [&](const Eigen::Vector2d& p) { return cv::Point(origin.x - int(std::lround(p.y() * scale)), origin.y - int(std::lround(p.x() * scale))); };
    cv::Mat img(H, W, CV_8UC3, cv::Scalar(255, 255, 255));
    for (int m = 1; m <= 8; ++m) cv::circle(img, origin, int(m * scale), cv::Scalar(230, 230, 230), 1, cv::LINE_AA);
    for (const auto& p : cloud) cv::circle(img, px(p), 1, cv::Scalar(170, 170, 170), -1);
    const cv::Scalar colors[] = {{200, 80, 0}, {0, 140, 255}, {160, 0, 160}, {0, 160, 0}, {90, 90, 0}, {0, 0, 220}};
    for (const auto& [id, pts] : trails) {
      const auto& col = colors[std::size_t(id) % 6];
      for (std::size_t k = 1; k < pts.size(); ++k) cv::line(img, px(pts[k - 1]), px(pts[k]), col, 2, cv::LINE_AA);
      cv::circle(img, px(pts.back()), 5, col, -1, cv::LINE_AA);
      cv::putText(img, "#" + std::to_string(id), px(pts.back()) + cv::Point(7, -7), cv::FONT_HERSHEY_SIMPLEX, 0.5, col, 1, cv::LINE_AA);
    }
    cv::drawMarker(img, origin, cv::Scalar(0, 0, 0), cv::MARKER_TRIANGLE_UP, 14, 2);
    cv::putText(img, std::filesystem::path(bag_path).filename().string() + ": every 10th scan (grey), person tracks (colours), rings 1 m",
                {10, 20}, cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
    cv::imwrite(out_png, img);
    std::printf("%zu scans, %zu leg detections after post-processing, %zu confirmed tracks; wrote %s\n", n, detections, trails.size(), out_png.c_str());
  } catch (const Error& e) {
    std::fprintf(stderr, "hamon-legs: %s\n", e.what());
    return 1;
  }
  return 0;
}
