// eval-msr-action3d: reproduces the seed's MSR Action3D evaluation (section
// 8.6, Tables 17-19) on the same protocols with
//   - "original":  eigenJoints as in Yang & Tian 2012 (fcc, fcp, fci; 20 joints; PCA 128; NBNN)
//   - "seed":      the seed's extension (+ fcn, the next-frame feature)
//   - "hamon":     hamon's variant (fcn + joint views, scale, hip alignment, motion-energy
//                  resampling, time coordinate)
//   - "cv":        hamon's candidates (ha::msr20_candidates: the tuned settings and
//                  single changes of them), one chosen per fold by leave-one-subject-out
//                  cross-validation on that fold's TRAINING subjects only, refitted
//   - "hoj3d":     HOJ3D + LDA + k-means + discrete HMMs (Xia et al. 2012)
//   - "ftp":       relative joint positions + Fourier temporal pyramid + linear SVMs
//                  (Wang et al. 2012; ha::FtpSvmClassifier, ha::msr20_ftp_options)
//   - "fusion":    "hamon" fused with "ftp" (ha::CandidateKind::fusion: z-scored class
//                  scores summed)
// The cv candidates include FTP + SVM (C 1, 0.1, 10) and fusions of it with the tuned and
// "+arm view" NBNN at SVM weights 1, 0.5, 0.25 (ha::msr20_candidates).
// and times the NBNN backends (brute force, FLANN, nanoflann) and the stream.
// Ends with: RESULT as1_pct=... as2_pct=... as3_pct=... nonxs_pct=... loso_pct=...
#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <map>
#include <numeric>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <set>
#include <string>
#include <vector>

#include <hamon/action.hpp>

namespace ha = hamon::action;
using Clock = std::chrono::steady_clock;

namespace {

struct Fold {
  std::string name;
  std::vector<int> train, test;  // indices into the data set
};

struct Protocol {
  std::string key, title;
  std::vector<int> classes;  // MSR action indices (0-based) in this protocol
  std::vector<Fold> folds;
};

struct Outcome {
  int correct = 0, total = 0;
  std::vector<std::pair<int, int>> per_fold;  // correct, total
  std::vector<std::string> errors;            // "sequence->predicted class" of the misclassified
  Eigen::MatrixXi confusion;                  // true x predicted (protocol classes)
  double seconds = 0;
  double pct() const { return total ? 100.0 * correct / total : 0.0; }
};

double secs_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// Copies of the fold's sequences with labels remapped to protocol classes.
std::vector<ha::JointSequence> take(const std::vector<ha::JointSequence>& all, const std::vector<int>& idx,
                                    const std::vector<int>& classes) {
  std::vector<ha::JointSequence> out;
  for (int i : idx) {
    auto s = all[std::size_t(i)];
    const auto it = std::find(classes.begin(), classes.end(), s.label);
    if (it == classes.end()) continue;
    s.label = int(it - classes.begin());
    out.push_back(std::move(s));
  }
  return out;
}

std::vector<Protocol> make_protocols(const std::vector<ha::JointSequence>& seqs, const std::filesystem::path& data,
                                     const std::set<std::string>& which) {
  std::vector<Protocol> ps;
  std::vector<int> all20(20);
  std::iota(all20.begin(), all20.end(), 0);
  std::map<std::string, int> by_name;
  for (std::size_t i = 0; i < seqs.size(); ++i) by_name[seqs[i].name] = int(i);
  for (int set = 1; set <= 3; ++set) {
    const std::string key = "as" + std::to_string(set);
    if (!which.count(key) && !which.count("as")) continue;
    Protocol p;
    p.key = key;
    p.title = "cross-subject AS" + std::to_string(set);
    Fold f;
    f.name = p.key;
    std::set<int> cls;
    for (const std::string part : {"train", "test"}) {
      const auto names = ha::read_msr_split(data / "splits" / ("t3_as" + std::to_string(set) + "_" + part + ".txt"));
      for (const auto& n : names) {
        int a, s, e;
        ha::parse_msr_name(n, a, s, e);
        cls.insert(a - 1);
        const auto it = by_name.find(n);
        if (it == by_name.end()) continue;  // dropped at load time (all zero), reported there
        (part == "train" ? f.train : f.test).push_back(it->second);
      }
    }
    p.classes.assign(cls.begin(), cls.end());
    p.folds.push_back(f);
    ps.push_back(p);
  }
  if (which.count("nonxs")) {
    Protocol p{"nonxs", "leave one repetition out, 20 classes", all20, {}};
    for (int e = 1; e <= 3; ++e) {
      Fold f;
      f.name = "e0" + std::to_string(e);
      for (std::size_t i = 0; i < seqs.size(); ++i) (seqs[i].repetition == e ? f.test : f.train).push_back(int(i));
      p.folds.push_back(f);
    }
    ps.push_back(p);
  }
  if (which.count("loso")) {
    Protocol p{"loso", "leave one subject out, 20 classes", all20, {}};
    for (int s = 1; s <= 10; ++s) {
      Fold f;
      f.name = "s" + std::string(s < 10 ? "0" : "") + std::to_string(s);
      for (std::size_t i = 0; i < seqs.size(); ++i) (seqs[i].subject == s ? f.test : f.train).push_back(int(i));
      p.folds.push_back(f);
    }
    ps.push_back(p);
  }
  return ps;
}

template <class Fit>
Outcome run(const std::vector<ha::JointSequence>& seqs, const Protocol& p, Fit&& fit, hamon::TerminalProgressBar& bar,
            const std::string& stage) {
  const auto t0 = Clock::now();
  Outcome o;
  const int C = int(p.classes.size());
  o.confusion = Eigen::MatrixXi::Zero(C, C);
  std::size_t done = 0, total = 0;
  for (const auto& f : p.folds) total += f.test.size() + 1;
  for (const auto& f : p.folds) {
    const auto train = take(seqs, f.train, p.classes);
    const auto test = take(seqs, f.test, p.classes);
    const auto clf = fit(train, C);
    bar(++done, total, stage);
    int correct = 0;
    for (const auto& s : test) {
      const int y = clf(s).label;
      correct += y == s.label;
      if (y >= 0) ++o.confusion(s.label, y);
      if (y != s.label)
        o.errors.push_back(s.name + "->" + (y >= 0 ? ha::msr_action_names()[std::size_t(p.classes[std::size_t(y)])] : "none"));
      bar(++done, total, stage);
    }
    o.per_fold.emplace_back(correct, int(test.size()));
    o.correct += correct;
    o.total += int(test.size());
  }
  o.seconds = secs_since(t0);
  return o;
}

// Row-normalised confusion matrix as a picture with class names.
void write_confusion(const std::filesystem::path& file, const Eigen::MatrixXi& M, const std::vector<std::string>& names,
                     const std::string& title) {
  const int C = int(M.rows()), cell = 34, left = 170, top = 60;
  cv::Mat img(top + C * cell + 160, left + C * cell + 20, CV_8UC3, cv::Scalar(255, 255, 255));
  cv::putText(img, title, {10, 30}, cv::FONT_HERSHEY_SIMPLEX, 0.6, {0, 0, 0}, 1, cv::LINE_AA);
  for (int r = 0; r < C; ++r) {
    const double n = std::max(1, M.row(r).sum());
    for (int c = 0; c < C; ++c) {
      const double v = M(r, c) / n;
      const cv::Rect box(left + c * cell, top + r * cell, cell, cell);
      const int g = int(255 * (1 - v));
      cv::rectangle(img, box, r == c ? cv::Scalar(g, 255, g) : cv::Scalar(g, g, 255), cv::FILLED);
      cv::rectangle(img, box, {200, 200, 200}, 1);
      if (M(r, c) > 0)
        cv::putText(img, std::to_string(M(r, c)), {box.x + 6, box.y + 22}, cv::FONT_HERSHEY_SIMPLEX, 0.42,
                    v > 0.6 ? cv::Scalar(255, 255, 255) : cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
    }
    cv::putText(img, names[std::size_t(r)], {6, top + r * cell + 22}, cv::FONT_HERSHEY_SIMPLEX, 0.42, {0, 0, 0}, 1,
                cv::LINE_AA);
  }
  for (int c = 0; c < C; ++c) {
    cv::Mat label(cell, 150, CV_8UC3, cv::Scalar(255, 255, 255));
    cv::putText(label, names[std::size_t(c)], {4, 22}, cv::FONT_HERSHEY_SIMPLEX, 0.42, {0, 0, 0}, 1, cv::LINE_AA);
    cv::Mat rot;
    cv::rotate(label, rot, cv::ROTATE_90_CLOCKWISE);
    rot.copyTo(img(cv::Rect(left + c * cell, top + C * cell + 2, cell, 150)));
  }
  std::filesystem::create_directories(file.parent_path().empty() ? "." : file.parent_path());
  if (!cv::imwrite(file.string(), img)) throw hamon::FileError(file, "cannot write the confusion matrix PNG");
}

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"eval-msr-action3d: the seed's MSR Action3D protocols (section 8.6, Tables 17-19) with "
               "eigenJoints+NBNN (original, seed's fcn extension, hamon) and HOJ3D+HMM, plus NBNN backend timings"};
  std::string data = std::string(HAMON_DATA_DIR) + "/msr-action3d";
  std::string protocols = "as,nonxs,loso", methods = "original,seed,hamon,cv,hoj3d,ftp,fusion", img_dir, coords = "real3d";
  bool no_speed = false, tune = false, errors = false;
  app.add_option("--data", data, "MSR Action3D folder (skeleton-real3d, skeleton-screen, splits)")->capture_default_str();
  app.add_option("--protocols", protocols, "comma-separated: as (or as1,as2,as3), nonxs, loso")->capture_default_str();
  app.add_option("--methods", methods, "comma-separated: original, seed, hamon, cv, hoj3d, ftp, fusion")->capture_default_str();
  app.add_option("--coords", coords, "real3d (metres, the default) or screen (u, v, depth back-projected)")->capture_default_str();
  app.add_option("--img", img_dir, "write confusion-matrix PNGs of the hamon method here (e.g. docs/img/action)");
  app.add_flag("--no-speed", no_speed, "skip the backend and stream timings");
  app.add_flag("--errors", errors, "list every misclassified sequence per method and protocol");
  app.add_flag("--tune", tune, "print variants of the tuned method (how docs/action.md's choices were compared)");
  CLI11_PARSE(app, argc, argv);
  std::setvbuf(stdout, nullptr, _IOLBF, 0);  // keep every line if a later stage fails

  auto split = [](const std::string& s) {
    std::set<std::string> out;
    for (std::size_t a = 0; a <= s.size();) {
      const auto b = std::min(s.find(',', a), s.size());
      if (b > a) out.insert(s.substr(a, b - a));
      a = b + 1;
    }
    return out;
  };
  try {
    const auto which = split(protocols), meth = split(methods);
    const auto t_load = Clock::now();
    const auto ds = ha::load_msr_action3d(data, coords == "screen" ? ha::MsrCoordinates::screen : ha::MsrCoordinates::real3d);
    std::printf("MSR Action3D (%s): %zu sequences loaded in %.1f s, %zu joint positions repaired\n", coords.c_str(),
                ds.sequences.size(), secs_since(t_load), ds.filled_points);
    for (const auto& s : ds.skipped) std::printf("  skipped %s\n", s.c_str());
    const auto ps = make_protocols(ds.sequences, data, which);
    const auto L = ha::JointLayout::msr20();
    const bool real3d = coords != "screen";

    // ---- the methods ----
    ha::EigenJointsClassifierOptions original;  // Yang & Tian 2012 as the seed describes it
    original.features.fcn = false;
    ha::EigenJointsClassifierOptions seed = original;  // + fcn (seed 6.2)
    seed.features.fcn = true;
    // hamon's variant: see tuned_msr20_options() and docs/action.md for each choice.
    const auto hamon_opt = ha::tuned_msr20_options(real3d ? Eigen::Vector3f(0, 1, 0) : Eigen::Vector3f(0, -1, 0));
    const auto ftp_opt = ha::msr20_ftp_options(real3d ? Eigen::Vector3f(0, 1, 0) : Eigen::Vector3f(0, -1, 0));
    ha::Hoj3dOptions hoj;
    hoj.layout = L;
    if (!real3d) hoj.layout.up = {0, -1, 0};

    using BF = ha::BruteForceNN;
    hamon::TerminalProgressBar bar;
    const auto cands = ha::msr20_candidates(real3d ? Eigen::Vector3f(0, 1, 0) : Eigen::Vector3f(0, -1, 0));
    if (tune) {
      // Every candidate of the cv method: test accuracy and the inner
      // (training-subjects-only) cross-validation score that the cv method uses.
      std::printf("%-24s", "candidate");
      for (const auto& p : ps) std::printf(" | %s test / inner-cv (fold 1)", p.key.c_str());
      std::printf("\n");
      std::vector<std::vector<ha::SelectionResult>> sel;
      for (const auto& p : ps) {
        const auto tr = take(ds.sequences, p.folds.front().train, p.classes);
        sel.push_back({ha::select_by_subject_cv<BF>(tr, int(p.classes.size()), cands)});
      }
      for (std::size_t k = 0; k < cands.size(); ++k) {
        std::printf("%-24s", cands[k].name.c_str());
        for (std::size_t i = 0; i < ps.size(); ++i) {
          const auto& p = ps[i];
          Protocol one = p;
          one.folds.resize(1);
          const auto r = run(ds.sequences, one, [&](const auto& tr, int C) { return ha::CandidateClassifier<BF>::fit(tr, C, cands[k]); }, bar, p.key + " " + cands[k].name);
          std::printf(" | %d/%d  %d/%d%s", r.correct, r.total, sel[i][0].correct[k], sel[i][0].total, sel[i][0].best == int(k) ? " *" : "");
        }
        std::printf("\n");
      }
      std::vector<std::pair<std::string, ha::EigenJointsClassifierOptions>> vs;
      vs.emplace_back("tuned", hamon_opt);
      auto v = hamon_opt; v.views.push_back({}); vs.emplace_back("+view all joints", v);
      v = hamon_opt; v.views.push_back({6, 11, 12, 19, 13, 14, 15, 16, 17, 18}); vs.emplace_back("+view legs", v);
      v = hamon_opt; v.features.frames = 30; vs.emplace_back("frames 30", v);
      v = hamon_opt; v.features.time_weight = 0.5f; vs.emplace_back("time 0.5", v);
      v = hamon_opt; v.features.time_weight = 2.f; vs.emplace_back("time 2", v);
      v = hamon_opt; v.mirror_training = true; vs.emplace_back("mirror", v);
      v = hamon_opt; v.features.fcn = false; vs.emplace_back("no fcn", v);
      v = hamon_opt; v.views = {{6, 11, 12, 19}}; vs.emplace_back("view 1 only", v);
      v = hamon_opt; v.views.push_back({2, 6, 7, 8, 9, 10, 11, 12, 19}); vs.emplace_back("+view arms", v);
      // Issue #6 (docs/action.md, "AS3: trying to beat 108/112"): without the time
      // coordinate AS3's truncated a20_s02_e01 is right (108/112), but the inner
      // cross-validation never prefers it; listed so that the claim can be rerun.
      v = hamon_opt; v.features.time_weight = 0.f; vs.emplace_back("time 0", v);
      v.views.push_back({2, 6, 7, 8, 9, 10, 11, 12, 19}); vs.emplace_back("time 0 +view arms", v);
      for (const auto& variant : vs) {  // not a structured binding: clang 14 cannot capture one in a lambda
        const std::string& name = variant.first;
        const ha::EigenJointsClassifierOptions& o = variant.second;
        std::printf("%-24s", name.c_str());
        for (const auto& p : ps) {
          const auto r = run(ds.sequences, p, [&](const auto& tr, int C) { return ha::EigenJointsClassifier<BF>::fit(tr, C, o); }, bar, p.key + " " + name);
          std::printf(" %s %d/%d", p.key.c_str(), r.correct, r.total);
        }
        std::printf("\n");
      }
      return 0;
    }
    std::map<std::string, std::map<std::string, Outcome>> res;  // method -> protocol -> outcome
    for (const auto& p : ps) {
      if (meth.count("original"))
        res["original"][p.key] = run(ds.sequences, p, [&](const auto& tr, int C) { return ha::EigenJointsClassifier<BF>::fit(tr, C, original); }, bar, p.key + " original");
      if (meth.count("seed"))
        res["seed"][p.key] = run(ds.sequences, p, [&](const auto& tr, int C) { return ha::EigenJointsClassifier<BF>::fit(tr, C, seed); }, bar, p.key + " seed+fcn");
      if (meth.count("hamon"))
        res["hamon"][p.key] = run(ds.sequences, p, [&](const auto& tr, int C) { return ha::EigenJointsClassifier<BF>::fit(tr, C, hamon_opt); }, bar, p.key + " hamon");
      if (meth.count("cv")) {
        std::vector<std::string> chosen;
        res["cv"][p.key] = run(ds.sequences, p, [&](const auto& tr, int C) {
          const auto r = ha::select_by_subject_cv<BF>(tr, C, cands);
          chosen.push_back(cands[std::size_t(r.best)].name);
          return ha::CandidateClassifier<BF>::fit(tr, C, cands[std::size_t(r.best)]);
        }, bar, p.key + " cv");
        std::printf("  cv %s: chosen per fold:", p.key.c_str());
        for (const auto& c : chosen) std::printf(" [%s]", c.c_str());
        std::printf("\n");
      }
      if (meth.count("hoj3d"))
        res["hoj3d"][p.key] = run(ds.sequences, p, [&](const auto& tr, int C) { return ha::Hoj3dClassifier::fit(tr, C, hoj); }, bar, p.key + " hoj3d");
      if (meth.count("ftp"))
        res["ftp"][p.key] = run(ds.sequences, p, [&](const auto& tr, int C) { return ha::FtpSvmClassifier::fit(tr, C, ftp_opt); }, bar, p.key + " ftp");
      if (meth.count("fusion"))
        res["fusion"][p.key] = run(ds.sequences, p, [&](const auto& tr, int C) {
          return ha::CandidateClassifier<BF>::fit(tr, C, {"fusion", hamon_opt, ha::CandidateKind::fusion, ftp_opt});
        }, bar, p.key + " fusion");
    }

    // ---- the table beside the seed's ----
    const std::map<std::string, std::string> seed_ext = {{"as1", "81.13"}, {"as2", "79.65"}, {"as3", "96.43"},
                                                         {"nonxs", "94.13"}, {"loso", "72.31"}};
    const std::map<std::string, std::string> seed_orig = {{"as1", "69.81"}, {"as2", "62.83"}, {"as3", "90.18"},
                                                          {"nonxs", "-"}, {"loso", "-"}};
    std::printf("\n| protocol | seed original | seed extended |");
    for (const auto& m : {"original", "seed", "hamon", "cv", "hoj3d", "ftp", "fusion"})
      if (res.count(m)) std::printf(" hamon %s |", m);
    std::printf("\n|---|---|---|");
    for (const auto& m : {"original", "seed", "hamon", "cv", "hoj3d", "ftp", "fusion"})
      if (res.count(m)) std::printf("---|");
    std::printf("\n");
    for (const auto& p : ps) {
      std::printf("| %s (%s) | %s | %s |", p.key.c_str(), p.title.c_str(), seed_orig.at(p.key).c_str(), seed_ext.at(p.key).c_str());
      for (const auto& m : {"original", "seed", "hamon", "cv", "hoj3d", "ftp", "fusion"})
        if (res.count(m)) {
          const auto& o = res[m][p.key];
          std::printf(" %d/%d = %.2f |", o.correct, o.total, o.pct());
        }
      std::printf("\n");
    }
    for (const auto& [m, byp] : res)
      for (const auto& [k, o] : byp) {
        std::printf("  %-8s %-5s %6.1f s  folds:", m.c_str(), k.c_str(), o.seconds);
        for (auto [c, t] : o.per_fold) std::printf(" %d/%d", c, t);
        std::printf("\n");
        if (errors) {
          std::printf("    errors:");
          for (const auto& e : o.errors) std::printf(" %s", e.c_str());
          std::printf("\n");
        }
      }
    if (!img_dir.empty() && res.count("hamon"))
      for (const auto& p : ps) {
        std::vector<std::string> names;
        for (int c : p.classes) names.push_back(ha::msr_action_names()[std::size_t(c)]);
        const auto& o = res["hamon"][p.key];
        char title[160];
        std::snprintf(title, sizeof title, "hamon eigenJoints+NBNN, %s: %d/%d = %.2f %%", p.key.c_str(), o.correct, o.total, o.pct());
        const auto file = std::filesystem::path(img_dir) / ("confusion_" + p.key + ".png");
        write_confusion(file, o.confusion, names, title);
        std::printf("wrote %s\n", file.string().c_str());
      }

    // ---- speed: the three NBNN backends on the same fold, same process ----
    if (!no_speed && !ps.empty()) {
      const auto& p = ps.front();
      const auto train = take(ds.sequences, p.folds.front().train, p.classes);
      const auto test = take(ds.sequences, p.folds.front().test, p.classes);
      std::printf("\nNBNN backends on %s (%zu train, %zu test sequences), 1 core:\n", p.key.c_str(), train.size(), test.size());
      std::printf("| descriptor | backend | fit ms | median ms / sequence | accuracy %% | agrees with brute force %% |\n|---|---|---|---|---|---|\n");
      for (const auto& variant : std::vector<std::pair<std::string, ha::EigenJointsClassifierOptions>>{
               {"seed (128-D, all frames)", seed}, {"hamon (views)", hamon_opt}}) {
        const std::string& label = variant.first;
        const ha::EigenJointsClassifierOptions& o = variant.second;
        std::vector<int> ref;
        auto bench = [&](auto tag, const auto& nn, const char* name) {
          using B = decltype(tag);
          const auto t0 = Clock::now();
          const auto clf = ha::EigenJointsClassifier<B>::fit(train, int(p.classes.size()), o, nn);
          const double fit_ms = 1e3 * secs_since(t0);
          std::vector<double> ms;
          std::vector<int> lab;
          int correct = 0;
          for (const auto& s : test) {
            const auto t1 = Clock::now();
            const int y = clf(s).label;
            ms.push_back(1e3 * secs_since(t1));
            lab.push_back(y);
            correct += y == s.label;
          }
          if (ref.empty()) ref = lab;
          int agree = 0;
          for (std::size_t i = 0; i < lab.size(); ++i) agree += lab[i] == ref[i];
          std::printf("| %s | %s | %.0f | %.3f | %.2f | %.1f |\n", label.c_str(), name, fit_ms, median(ms),
                      100.0 * correct / double(test.size()), 100.0 * agree / double(test.size()));
          return median(ms);
        };
        const double bf = bench(ha::BruteForceNN{}, ha::BruteForceNN::Options{}, "brute force (exact)");
        const double fl = bench(ha::FlannNN{}, ha::FlannNN::Options{}, "FLANN 4 kd-trees, 128 checks");
        const double nf = bench(ha::NanoflannNN{}, ha::NanoflannNN::Options{}, "nanoflann kd-tree (exact)");
        std::printf("  ratios to brute force: FLANN %.2fx, nanoflann %.2fx (time per sequence)\n", fl / bf, nf / bf);
      }
      // Streaming: a sliding window over concatenated test sequences, one classification per hop.
      {
        const auto clf = ha::EigenJointsClassifier<BF>::fit(train, int(p.classes.size()), hamon_opt);
        ha::ActionStreamOptions so;
        so.layout = L;
        so.sliding_window = true;
        so.hop_s = 1.0 / 15.0;  // classify at every frame: the worst case
        so.train_fps = 15;
        ha::ActionStream stream(clf, so);
        std::vector<double> ms;
        double t = 0;
        for (std::size_t i = 0; i < std::min<std::size_t>(test.size(), 20); ++i)
          for (Eigen::Index f = 0; f < test[i].frames(); ++f) {
            const auto t1 = Clock::now();
            (void)stream.push(test[i].frame(f), test[i].confidence.col(f), t);
            ms.push_back(1e3 * secs_since(t1));
            t += 1.0 / 15.0;
          }
        std::printf("stream: sliding window classified at every frame: median %.3f ms / frame over %zu frames\n",
                    median(ms), ms.size());
        res["stream"]["ms"].seconds = median(ms);
      }
    }

    auto pct = [&](const std::string& m, const std::string& k) {
      return res.count(m) && res[m].count(k) ? res[m][k].pct() : -1.0;
    };
    std::printf("RESULT as1_pct=%.2f as2_pct=%.2f as3_pct=%.2f nonxs_pct=%.2f loso_pct=%.2f", pct("hamon", "as1"),
                pct("hamon", "as2"), pct("hamon", "as3"), pct("hamon", "nonxs"), pct("hamon", "loso"));
    for (const auto& m : {"original", "seed", "cv", "hoj3d", "ftp", "fusion"})
      if (res.count(m))
        for (const auto& k : {"as1", "as2", "as3", "nonxs", "loso"})
          if (res[m].count(k)) std::printf(" %s_%s_pct=%.2f", m, k, pct(m, k));
    if (res.count("stream")) std::printf(" stream_ms_per_frame=%.3f", res["stream"]["ms"].seconds);
    std::printf("\n");
  } catch (const hamon::Error& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  } catch (const cv::Exception& e) {
    std::fprintf(stderr, "OpenCV error: %s\n", e.what());
    return 1;
  }
}
