// eval-legs: trains the laser leg classifier (seed 3.6) on the annotated
// positive bags and the first part of negative_2.bag, and evaluates it per
// cluster on a held-out positive bag and the last part of the negative bag,
// before and after post-processing; also the classifier's time per scan and
// a top-down picture of scans and tracks.
#include <CLI/CLI.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <map>
#include <optional>
#include <set>

#include "hamon/detect/leg_detector.hpp"
#include "hamon/detect/leg_tracker.hpp"
#include "hamon/io/leg_bag.hpp"

using namespace hamon;
using namespace hamon::detect;

namespace {

double cpu_now() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

// One stream of scans (a bag's topic or a time block) with per-cluster labels:
// 1 leg, 0 non-leg, -1 unknown (clusters of the positive bags away from every annotation).
struct Stream {
  std::string name;
  std::vector<Scan2D> scans;
  std::vector<std::vector<Eigen::Vector2d>> legs;  // annotations (empty for negatives)
  bool negative = false;
};

int label_of(const LegCluster& c, const Stream& s, std::size_t i, double match_m) {
  if (s.negative) return 0;
  for (const auto& l : s.legs[i])
    if ((c.centroid() - l).norm() < match_m) return 1;
  return -1;
}

struct Counts {
  std::size_t tp = 0, fp = 0, fn = 0, tn = 0;
  void add(bool pred, bool truth) { (pred ? (truth ? tp : fp) : (truth ? fn : tn))++; }
  double precision() const { return tp + fp ? 100.0 * double(tp) / double(tp + fp) : 0; }
  double recall() const { return tp + fn ? 100.0 * double(tp) / double(tp + fn) : 0; }
  double f1() const { const double p = precision(), r = recall(); return p + r > 0 ? 2 * p * r / (p + r) : 0; }
  void operator+=(const Counts& o) { tp += o.tp, fp += o.fp, fn += o.fn, tn += o.tn; }
};

// What a fold scores (folds are summed). People: the tracker over the
// post-processed legs. A person of the annotations is a pair of annotated
// legs within 0.8 m (their midpoint; a lone annotated leg is not counted);
// it is tracked when a confirmed track is within --track-match. The negative
// bag has nobody, so every confirmed track there is false (counted per scan
// and as distinct ids).
struct Tally {
  Counts raw, post, raw_abs, raw_jumps, raw_no_context;
  std::size_t people = 0, tracked = 0, neg_scans = 0, neg_track_scans = 0, false_ids = 0, unknown = 0;
  std::size_t unknown_legs = 0, unknown_legs_no_context = 0;  // unannotated clusters of the positive bags called legs
  std::vector<double> us;  // time per scan
  double tracked_pct() const { return people ? 100.0 * double(tracked) / double(people) : 0.0; }
  void operator+=(const Tally& o) {
    raw += o.raw, post += o.post, raw_abs += o.raw_abs, raw_jumps += o.raw_jumps, raw_no_context += o.raw_no_context;
    unknown_legs += o.unknown_legs, unknown_legs_no_context += o.unknown_legs_no_context;
    people += o.people, tracked += o.tracked, neg_scans += o.neg_scans, neg_track_scans += o.neg_track_scans;
    false_ids += o.false_ids, unknown += o.unknown;
    us.insert(us.end(), o.us.begin(), o.us.end());
  }
};

// The people of one scan's annotations: leg pairs as the tracker pairs legs
// (closest pairs first, within its pair_max_m, 0.8 m); lone legs are not people.
std::vector<Eigen::Vector2d> people_of(const std::vector<Eigen::Vector2d>& legs) {
  std::vector<LegDetection> as_detections;
  for (const auto& l : legs) as_detections.push_back({l, 1.0});
  std::vector<Eigen::Vector2d> out;
  for (const auto& m : pair_legs(as_detections, PeopleTrackerOptions{}.pair_max_m))
    if (m.pair) out.push_back(m.position);
  return out;
}

// Scores one scan's confirmed tracks: annotated people followed, or false tracks on the negative bag.
void tally_tracks(const Stream& s, std::size_t i, const std::vector<PersonTrack>& tracks, double track_match_m, Tally& t, std::set<int>& false_ids) {
  if (s.negative) {
    ++t.neg_scans;
    t.neg_track_scans += tracks.size();
    for (const auto& tr : tracks) false_ids.insert(tr.id);
    return;
  }
  for (const auto& person : people_of(s.legs[i])) {
    ++t.people;
    bool hit = false;
    for (const auto& tr : tracks) hit = hit || (tr.position() - person).norm() < track_match_m;
    t.tracked += hit;
  }
}

// The people tracker settings of --sweep: the hits rule at 1-8 updates (births from pairs, as hamon
// before the score rule) and the score rule at confirmation scores 3-15 (the other settings default).
struct SweepPoint {
  std::string rule;
  double value;
  PeopleTrackerOptions opt;
};
std::vector<SweepPoint> sweep_points() {
  std::vector<SweepPoint> pts;
  for (int h = 1; h <= 8; ++h) {
    PeopleTrackerOptions o;
    o.use_hits_rule().confirm_hits = h;
    pts.push_back({"hits", double(h), o});
  }
  for (const double sc : {3.0, 5.0, 6.0, 7.0, 8.0, 9.0, 11.0, 13.0, 15.0}) {
    PeopleTrackerOptions o;
    o.confirm_score = sc;
    pts.push_back({"score", sc, o});
  }
  return pts;
}

cv::Point to_px(const Eigen::Vector2d& p, double scale, cv::Point origin) {
  // x forward = up in the picture, y left = left
  return {origin.x - int(std::lround(p.y() * scale)), origin.y - int(std::lround(p.x() * scale))};
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"eval-legs: laser leg detector precision/recall on the leg_tracker bags (seed 3.6)"};
  std::string data = std::string(HAMON_DATA_DIR) + "/laser-legs";
  std::vector<std::string> train_pos = {"positive_1_extracted.bag", "positive_2_extracted.bag", "positive_3_extracted.bag"};
  std::vector<std::string> test_pos = {"positive_4_extracted.bag"};
  std::string negative = "negative_2.bag", model, img_dir = "docs/img/legs";
  double neg_split = 0.7, match_m = 0.1, threshold = 0.5, track_match_m = 0.5;
  int trees = 30;
  std::string split = "time";
  bool no_balance = false, partner = false, sweep = false;
  std::string confirm = "score";
  PeopleTrackerOptions tracker_opt;
  int min_age = 2;
  app.add_option("--data", data, "folder of the bags");
  app.add_option("--train", train_pos, "annotated bags for training");
  app.add_option("--test", test_pos, "annotated bags held out for testing");
  app.add_option("--negative", negative, "bag without people (all clusters are non-legs)");
  app.add_option("--neg-split", neg_split, "share of each negative topic (by time) used for training; the rest tests");
  app.add_option("--match", match_m, "a cluster within this distance (m) of an annotation is a leg");
  app.add_option("--threshold", threshold, "leg probability threshold");
  app.add_option("--track-match", track_match_m, "a person of the annotations is tracked when a confirmed track is within this distance (m)");
  app.add_option("--trees", trees, "forest size");
  app.add_option("--split", split, "'time': the first --neg-split of every bag trains, the rest tests; 'bag': --train bags train, --test bags test; "
                 "'lobo': each positive bag held out in turn (the negative bag split by time in every mode)")
      ->check(CLI::IsMember({"time", "bag", "lobo"}));
  app.add_flag("--no-balance", no_balance, "do not re-weight legs and non-legs to equal total weight");
  app.add_flag("--partner", partner, "post-processing drops legs without a partner leg within 0.8 m (the seed's rule; off by default)");
  app.add_option("--min-age", min_age, "post-processing keeps legs seen in at least this many consecutive scans")->check(CLI::PositiveNumber);
  app.add_option("--confirm", confirm, "people tracker: 'score' confirms a track by its legs' summed evidence and lets lone legs start tracks "
                 "(the default); 'hits' after 3 updates, births from leg pairs only (hamon's earlier rule)")
      ->check(CLI::IsMember({"score", "hits"}));
  std::optional<bool> lone_births;  // as given, over either rule's default
  app.add_flag_function("--lone-births,!--no-lone-births", [&](std::int64_t n) { lone_births = n > 0; },
                        "a lone leg may start a tentative person track (default on; off with --confirm hits)");
  app.add_option("--confirm-score", tracker_opt.confirm_score, "score rule: evidence to confirm a track");
  app.add_option("--lone-penalty", tracker_opt.lone_leg_penalty, "score rule: evidence a lone leg pays");
  app.add_option("--leg-bias", tracker_opt.leg_evidence_bias, "score rule: evidence of a leg on top of its log-odds");
  app.add_flag("--sweep", sweep, "also run the people tracker over the same legs at several confirmation settings (hits rule 1-8, "
               "score rule 3-15): a table, and a plot of people tracked against false tracks in --img-dir");
  app.add_option("--model", model, "write the trained classifier here");
  app.add_option("--img-dir", img_dir, "folder for the pictures ('' = none)");
  CLI11_PARSE(app, argc, argv);

  auto load_pos = [&](const std::string& f) {
    Stream s{f, {}, {}, false};
    for (auto& a : io::read_annotated_leg_bag(std::filesystem::path(data) / f)) {
      s.scans.push_back(std::move(a.scan));
      s.legs.push_back(std::move(a.legs));
    }
    return s;
  };
  std::vector<std::string> all_pos = train_pos;
  all_pos.insert(all_pos.end(), test_pos.begin(), test_pos.end());
  std::vector<Stream> positives;
  for (const auto& f : all_pos) positives.push_back(load_pos(f));
  // The negative bag is split by time in every mode (it is the only one).
  std::vector<Stream> neg_train, neg_test;
  io::RosBag neg(std::filesystem::path(data) / negative);
  for (const auto& c : neg.connections()) {
    if (c.type != "sensor_msgs/LaserScan") continue;
    auto scans = io::read_scans(neg, c.topic);
    const auto k = std::ptrdiff_t(double(scans.size()) * neg_split);
    neg_train.push_back({negative + ":" + c.topic + " (first part)", {scans.begin(), scans.begin() + k}, {}, true});
    neg_test.push_back({negative + ":" + c.topic + " (last part)", {scans.begin() + k, scans.end()}, {}, true});
  }

  // Feature variants measured beside the library's rows in the same run:
  // |curvature| (the sign lost, as Heron's formula in public code gives it),
  // the raw previous / next jumps (hamon's features before the nearer /
  // farther, capped neighbour distances), and the rows without the two scan
  // features (hamon before them: partner and neighbours as for a cluster
  // seen alone).
  enum class Variant { library, abs_curvature, raw_jumps, no_context };
  auto row_of = [](const LegCluster& c, LegFeatureRow f, Variant v) {
    if (v == Variant::abs_curvature) f[kMeanCurvature] = std::abs(f[kMeanCurvature]);
    if (v == Variant::raw_jumps) f[kJumpNear] = float(c.jump_prev), f[kJumpFar] = float(c.jump_next);
    if (v == Variant::no_context) f[kPartnerDist] = float(kLegJumpCapM), f[kNeighbours] = 0.f;
    return f;
  };
  // The training clusters of a fold, segmented once for all the variants.
  struct Training {
    std::vector<LegCluster> clusters;
    std::vector<LegFeatureRow> rows;  // the library's rows
    std::vector<std::uint8_t> labels;
  };
  auto collect = [&](const std::vector<Stream>& streams) {
    Training t;
    for (const auto& s : streams)
      for (std::size_t i = 0; i < s.scans.size(); ++i) {
        auto clusters = segment_scan(s.scans[i]);
        const auto features = leg_features(clusters);
        for (std::size_t k = 0; k < clusters.size(); ++k) {
          const int l = label_of(clusters[k], s, i, match_m);
          if (l < 0) continue;
          t.rows.push_back(features[k]);
          t.labels.push_back(std::uint8_t(l));
          t.clusters.push_back(std::move(clusters[k]));
        }
      }
    return t;
  };
  if (confirm == "hits") tracker_opt.use_hits_rule();  // the earlier tracker
  if (lone_births) tracker_opt.lone_leg_births = *lone_births;
  auto opt = LegClassifier::default_options();
  opt.num_trees = trees;
  opt.threads = 2;
  auto train = [&](const Training& t, Variant v) {
    std::vector<LegFeatureRow> rows(t.rows.size());
    for (std::size_t i = 0; i < rows.size(); ++i) rows[i] = row_of(t.clusters[i], t.rows[i], v);
    return LegClassifier::train(rows, t.labels, opt, !no_balance);
  };

  // One fold: train on `train_streams`, score every labelled cluster of `test_streams`.
  Tally all;
  const auto sweep_pts = sweep_points();
  std::vector<Tally> sweep_tally(sweep_pts.size());  // people and false tracks only, summed over the folds
  std::optional<LegClassifier> shown_clf;  // the classifier of the fold the pictures show
  auto fold = [&](const std::vector<Stream>& train_streams, const std::vector<Stream>& test_streams, bool verbose) {
    const Training training = collect(train_streams);
    if (verbose) {
      const auto npos = std::size_t(std::count(training.labels.begin(), training.labels.end(), 1));
      std::printf("training: %zu clusters (%zu legs, %zu non-legs) from %zu streams\n", training.rows.size(), npos, training.rows.size() - npos,
                  train_streams.size());
    }
    const auto clf = train(training, Variant::library);
    const auto clf_abs = train(training, Variant::abs_curvature);
    const auto clf_jumps = train(training, Variant::raw_jumps);
    const auto clf_no_context = train(training, Variant::no_context);
    Tally t;
    for (const auto& s : test_streams) {
      LegFilter filter({.min_probability = threshold, .require_partner = partner, .min_age = min_age});
      PeopleTracker tracker(tracker_opt);
      std::set<int> false_ids;
      std::vector<std::vector<LegDetection>> kept_of(s.scans.size());  // for --sweep
      for (std::size_t i = 0; i < s.scans.size(); ++i) {
        const double t0 = cpu_now();
        const auto r = detect_leg_candidates(s.scans[i], clf);
        t.us.push_back(1e6 * (cpu_now() - t0));
        const auto kept = filter.update(r.candidates, s.scans[i].stamp_s);
        tally_tracks(s, i, tracker.update(s.scans[i].stamp_s, kept), track_match_m, t, false_ids);
        if (sweep) kept_of[i] = kept;
        std::vector<bool> survived(r.clusters.size(), false);
        for (const auto& k : kept) survived[k.cluster] = true;
        for (std::size_t c = 0; c < r.clusters.size(); ++c) {
          const int l = label_of(r.clusters[c], s, i, match_m);
          const bool no_context_leg = clf_no_context.probability(row_of(r.clusters[c], r.features[c], Variant::no_context)) >= threshold;
          if (l < 0) {
            ++t.unknown;
            t.unknown_legs += r.candidates[c].probability >= threshold;
            t.unknown_legs_no_context += no_context_leg;
            continue;
          }
          t.raw_no_context.add(no_context_leg, l == 1);
          t.raw.add(r.candidates[c].probability >= threshold, l == 1);
          t.post.add(survived[c], l == 1);
          t.raw_abs.add(clf_abs.probability(row_of(r.clusters[c], r.features[c], Variant::abs_curvature)) >= threshold, l == 1);
          t.raw_jumps.add(clf_jumps.probability(row_of(r.clusters[c], r.features[c], Variant::raw_jumps)) >= threshold, l == 1);
        }
      }
      t.false_ids += false_ids.size();
      for (std::size_t k = 0; sweep && k < sweep_pts.size(); ++k) {
        PeopleTracker swept(sweep_pts[k].opt);
        std::set<int> ids;
        for (std::size_t i = 0; i < s.scans.size(); ++i) tally_tracks(s, i, swept.update(s.scans[i].stamp_s, kept_of[i]), track_match_m, sweep_tally[k], ids);
        sweep_tally[k].false_ids += ids.size();
      }
    }
    if (!shown_clf) shown_clf = clf;
    all += t;
    return t;
  };
  std::vector<Stream> test;  // the streams of the first fold (the pictures show its first one)
  if (split == "time") {
    std::vector<Stream> tr;
    for (const auto& s : positives) {
      const auto k = std::ptrdiff_t(double(s.scans.size()) * neg_split);
      tr.push_back({s.name + " (first part)", {s.scans.begin(), s.scans.begin() + k}, {s.legs.begin(), s.legs.begin() + k}, false});
      test.push_back({s.name + " (last part)", {s.scans.begin() + k, s.scans.end()}, {s.legs.begin() + k, s.legs.end()}, false});
    }
    // the picture shows the last bag's held-out block first
    std::rotate(test.begin(), test.end() - 1, test.end());
    tr.insert(tr.end(), neg_train.begin(), neg_train.end());
    test.insert(test.end(), neg_test.begin(), neg_test.end());
    fold(tr, test, true);
  } else {
    // 'bag': the --test bags held out once; 'lobo': every positive bag held out in turn, counts summed
    std::vector<std::vector<std::size_t>> held;
    if (split == "bag") {
      held.emplace_back();
      for (std::size_t b = train_pos.size(); b < positives.size(); ++b) held.back().push_back(b);
    } else {
      for (std::size_t b = 0; b < positives.size(); ++b) held.push_back({b});
    }
    for (std::size_t f = 0; f < held.size(); ++f) {
      std::vector<Stream> tr, te;
      for (std::size_t b = 0; b < positives.size(); ++b)
        (std::find(held[f].begin(), held[f].end(), b) != held[f].end() ? te : tr).push_back(positives[b]);
      tr.insert(tr.end(), neg_train.begin(), neg_train.end());
      te.insert(te.end(), neg_test.begin(), neg_test.end());
      const Tally t = fold(tr, te, f == 0);
      if (held.size() > 1)
        std::printf("fold %zu of %zu, %s held out: per cluster F1 %.1f %% (without the scan features %.1f %%), people tracked %.1f %% (%zu of %zu), "
                    "%zu false tracks\n", f + 1, held.size(), positives[held[f][0]].name.c_str(), t.raw.f1(), t.raw_no_context.f1(), t.tracked_pct(),
                    t.tracked, t.people, t.false_ids);
      if (f == 0) test = te;
    }
  }
  std::sort(all.us.begin(), all.us.end());
  const double us_med = all.us[all.us.size() / 2];
  std::printf("test: %zu legs, %zu non-legs (%zu unannotated clusters of the positive bags not scored)\n", all.raw.tp + all.raw.fn, all.raw.fp + all.raw.tn, all.unknown);
  std::printf("per cluster:                     precision %.1f %%  recall %.1f %%  F1 %.1f %%\n", all.raw.precision(), all.raw.recall(), all.raw.f1());
  std::printf("per cluster, |curvature| (sign lost as in public code): precision %.1f %%  recall %.1f %%  F1 %.1f %%\n", all.raw_abs.precision(),
              all.raw_abs.recall(), all.raw_abs.f1());
  std::printf("per cluster, raw previous / next jumps (hamon before the capped nearer / farther ones): precision %.1f %%  recall %.1f %%  F1 %.1f %%\n",
              all.raw_jumps.precision(), all.raw_jumps.recall(), all.raw_jumps.f1());
  std::printf("per cluster, without the scan features (partner distance, neighbours; hamon before them): precision %.1f %%  recall %.1f %%  F1 %.1f %%\n",
              all.raw_no_context.precision(), all.raw_no_context.recall(), all.raw_no_context.f1());
  auto unannotated_pct = [&](std::size_t n) { return all.unknown ? 100.0 * double(n) / double(all.unknown) : 0.0; };
  std::printf("unannotated clusters of the held-out positive bags called legs: %zu of %zu (%.1f %%); without the scan features %zu (%.1f %%)\n",
              all.unknown_legs, all.unknown, unannotated_pct(all.unknown_legs), all.unknown_legs_no_context, unannotated_pct(all.unknown_legs_no_context));
  std::printf("after post-processing (p >= %.2f, %s, seen in %d scans): precision %.1f %%  recall %.1f %%  F1 %.1f %%\n", threshold,
              partner ? "partner within 0.8 m" : "no partner rule", min_age, all.post.precision(), all.post.recall(), all.post.f1());
  const double tracked_pct = all.tracked_pct();
  const double false_per_scan = all.neg_scans ? double(all.neg_track_scans) / double(all.neg_scans) : 0.0;
  std::printf("people (annotated leg pairs): %zu of %zu tracked within %.2f m (%.1f %%); negative bag: %.3f false confirmed tracks per scan, %zu distinct\n",
              all.tracked, all.people, track_match_m, tracked_pct, false_per_scan, all.false_ids);
  std::printf("segmentation + features + forest: %.0f us per scan (median, one core, %zu scans)\n", us_med, all.us.size());
  if (sweep) {
    std::printf("people tracker sweep (the same post-processed legs; the other settings default):\n");
    std::printf("  rule   value  people tracked  false tracks (ids, per scan)\n");
    for (std::size_t k = 0; k < sweep_pts.size(); ++k) {
      const auto& st = sweep_tally[k];
      std::printf("  %-5s  %5.1f  %6.1f %%        %3zu, %.3f\n", sweep_pts[k].rule.c_str(), sweep_pts[k].value, st.tracked_pct(), st.false_ids,
                  st.neg_scans ? double(st.neg_track_scans) / double(st.neg_scans) : 0.0);
    }
    if (!img_dir.empty()) {
      // people tracked (y) against false track ids (x), one polyline per rule
      std::filesystem::create_directories(img_dir);
      const int W = 640, H = 480, L = 70, R = 20, T = 50, B = 60;
      std::size_t max_ids = 1;
      for (const auto& st : sweep_tally) max_ids = std::max(max_ids, st.false_ids);
      const double xmax = double(max_ids) * 1.05;
      double lo = 100, hi = 0;
      for (const auto& st : sweep_tally) lo = std::min(lo, st.tracked_pct()), hi = std::max(hi, st.tracked_pct());
      const double ylo = std::max(0.0, std::floor((lo - 5) / 10) * 10), yhi = std::min(100.0, std::ceil((hi + 5) / 10) * 10);
      cv::Mat img(H, W, CV_8UC3, cv::Scalar(255, 255, 255));
      auto px = [&](double ids, double pct) {
        return cv::Point(L + int(std::lround(ids / xmax * (W - L - R))), H - B - int(std::lround((pct - ylo) / (yhi - ylo) * (H - T - B))));
      };
      for (int y = int(ylo); y <= int(yhi); y += 10) {
        cv::line(img, px(0, y), px(xmax, y), cv::Scalar(230, 230, 230), 1);
        cv::putText(img, std::to_string(y), px(0, y) + cv::Point(-32, 4), cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
      }
      const int xstep = std::max<int>(1, int(max_ids / 8) + 1);
      for (int x = 0; x <= int(max_ids); x += xstep)
        cv::putText(img, std::to_string(x), px(x, ylo) + cv::Point(-4, 18), cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
      cv::line(img, px(0, ylo), px(xmax, ylo), cv::Scalar(0, 0, 0), 1);
      cv::line(img, px(0, ylo), px(0, yhi), cv::Scalar(0, 0, 0), 1);
      const cv::Scalar hits_col(200, 80, 0), score_col(0, 90, 220);
      for (const std::string rule : {"hits", "score"}) {
        const cv::Scalar col = rule == "hits" ? hits_col : score_col;
        std::vector<cv::Point> line;
        for (std::size_t k = 0; k < sweep_pts.size(); ++k) {
          if (sweep_pts[k].rule != rule) continue;
          const cv::Point q = px(double(sweep_tally[k].false_ids), sweep_tally[k].tracked_pct());
          line.push_back(q);
          const bool is_default = rule == "hits" ? sweep_pts[k].value == 3 : sweep_pts[k].value == PeopleTrackerOptions{}.confirm_score;
          cv::circle(img, q, is_default ? 7 : 4, col, is_default ? 2 : -1, cv::LINE_AA);
          char lab[16];
          std::snprintf(lab, sizeof lab, "%g", sweep_pts[k].value);
          cv::putText(img, lab, q + cv::Point(6, rule == "hits" ? 14 : -6), cv::FONT_HERSHEY_SIMPLEX, 0.38, col, 1, cv::LINE_AA);
        }
        cv::polylines(img, line, false, col, 1, cv::LINE_AA);
      }
      cv::putText(img, "people tracked (%) against false tracks on the empty room (" + split + " split)", {10, 20}, cv::FONT_HERSHEY_SIMPLEX, 0.45,
                  cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
      cv::putText(img, "blue: updates to confirm (before), orange: evidence score (now); rings: the defaults", {10, 38},
                  cv::FONT_HERSHEY_SIMPLEX, 0.42, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
      cv::putText(img, "false track ids", {W / 2 - 50, H - 18}, cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
      const auto path = std::filesystem::path(img_dir) / ("tracker_sweep_" + split + "_split.png");
      cv::imwrite(path.string(), img);
      std::printf("wrote %s\n", path.c_str());
    }
  }
  const auto& clf = *shown_clf;
  if (!model.empty()) {
    clf.save(model);
    std::printf("wrote %s (the %s fold's classifier)\n", model.c_str(), split == "time" ? "time split" : "first");
  }

  // Pictures: the held-out positive bag with its tracks, and a negative scan.
  if (!img_dir.empty() && !test.empty() && !test[0].negative) {
    std::filesystem::create_directories(img_dir);
    const auto& s = test[0];
    const int W = 800, H = 800;
    const double scale = 130;  // px per metre
    const cv::Point origin(W / 2, H - 60);
    cv::Mat img(H, W, CV_8UC3, cv::Scalar(255, 255, 255));
    for (int m = 1; m <= 6; ++m) cv::circle(img, origin, int(m * scale), cv::Scalar(225, 225, 225), 1, cv::LINE_AA);
    PeopleTracker tracker(tracker_opt);
    LegFilter filter({.min_probability = threshold, .require_partner = partner, .min_age = min_age});
    std::map<int, std::vector<cv::Point>> trails;
    const std::size_t shown = s.scans.size() / 2;
    for (std::size_t i = 0; i < s.scans.size(); ++i) {
      const auto r = detect_leg_candidates(s.scans[i], clf);
      const auto kept = filter.update(r.candidates, s.scans[i].stamp_s);
      for (const auto& tr : tracker.update(s.scans[i].stamp_s, kept)) trails[tr.id].push_back(to_px(tr.position(), scale, origin));
      if (i == shown) {
        for (std::size_t b = 0; b < s.scans[i].size(); ++b)
          if (s.scans[i].valid(b)) cv::circle(img, to_px(s.scans[i].point(b), scale, origin), 1, cv::Scalar(140, 140, 140), -1);
        for (const auto& c : r.candidates) {
          const double p = c.probability;
          cv::circle(img, to_px(c.position, scale, origin), 6, cv::Scalar(255 * (1 - p), 0, 255 * p), 2, cv::LINE_AA);
        }
        for (const auto& l : s.legs[i]) cv::drawMarker(img, to_px(l, scale, origin), cv::Scalar(0, 160, 0), cv::MARKER_CROSS, 16, 2);
      }
    }
    const cv::Scalar colors[] = {{200, 80, 0}, {0, 140, 255}, {160, 0, 160}, {0, 180, 180}, {90, 90, 0}, {0, 90, 200}};
    for (const auto& [id, pts] : trails) {
      const auto& col = colors[std::size_t(id) % 6];
      for (std::size_t k = 1; k < pts.size(); ++k) cv::line(img, pts[k - 1], pts[k], col, 2, cv::LINE_AA);
      if (!pts.empty()) cv::putText(img, "#" + std::to_string(id), pts.back() + cv::Point(6, -6), cv::FONT_HERSHEY_SIMPLEX, 0.5, col, 1, cv::LINE_AA);
    }
    cv::drawMarker(img, origin, cv::Scalar(0, 0, 0), cv::MARKER_TRIANGLE_UP, 14, 2);
    cv::putText(img, s.name + ": scan " + std::to_string(shown) + " (grey), clusters by p(leg) blue->red, annotations green +,", {10, 20},
                cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
    cv::putText(img, "person tracks over the whole stream (lines); rings every 1 m", {10, 40}, cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
    const auto path = std::filesystem::path(img_dir) / ("tracks_" + split + "_split.png");
    cv::imwrite(path.string(), img);
    std::printf("wrote %s (%zu tracks)\n", path.c_str(), trails.size());
  }
  std::printf("RESULT precision_pct=%.1f recall_pct=%.1f f1_pct=%.1f us_per_scan=%.0f pp_precision_pct=%.1f pp_recall_pct=%.1f pp_f1_pct=%.1f abs_curv_f1_pct=%.1f raw_jumps_f1_pct=%.1f no_context_f1_pct=%.1f unannotated_legs_pct=%.1f no_context_unannotated_legs_pct=%.1f "
              "people_tracked_pct=%.1f false_tracks_per_scan=%.3f false_track_ids=%zu\n",
              all.raw.precision(), all.raw.recall(), all.raw.f1(), us_med, all.post.precision(), all.post.recall(), all.post.f1(), all.raw_abs.f1(),
              all.raw_jumps.f1(), all.raw_no_context.f1(), unannotated_pct(all.unknown_legs), unannotated_pct(all.unknown_legs_no_context), tracked_pct,
              false_per_scan, all.false_ids);
  return 0;
}
