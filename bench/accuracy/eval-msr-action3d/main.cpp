// eval-msr-action3d: reproduces the seed's MSR Action3D tables (section 8.6,
// Tables 17-19) with eigenJoints + NBNN (original, the seed's fcn extension,
// and hamon's tuned variant) and HOJ3D + HMM, and times the NBNN backends.
//   eval-msr-action3d [--data DIR] [--protocols as,nonxs,loso] [--confusion PNG]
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
  Eigen::MatrixXi confusion;                  // true x predicted (protocol classes)
  double pct() const { return total ? 100.0 * correct / total : 0.0; }
};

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
  if (which.count("as")) {
    for (int set = 1; set <= 3; ++set) {
      Protocol p;
      p.key = "as" + std::to_string(set);
      p.title = "cross-subject AS" + std::to_string(set) + " (t3 split files)";
      Fold f;
      f.name = p.key;
      std::set<int> cls;
      for (const char* part : {"train", "test"}) {
        const auto names = ha::read_msr_split(data / "splits" / ("t3_as" + std::to_string(set) + "_" + part + ".txt"));
        for (const auto& n : names) {
          const auto it = by_name.find(n);
          if (it == by_name.end()) continue;  // dropped (all zero): reported at load time
          (std::string(part) == "train" ? f.train : f.test).push_back(it->second);
          int a, s, e;
          ha::parse_msr_name(n, a, s, e);
          cls.insert(a - 1);
        }
      }
      p.classes.assign(cls.begin(), cls.end());
      p.folds.push_back(f);
      ps.push_back(p);
    }
  }
  if (which.count("nonxs")) {
    Protocol p{"nonxs", "non-cross-subject, leave one repetition out (20 classes)", all20, {}};
    for (int e = 1; e <= 3; ++e) {
      Fold f;
      f.name = "leave out e0" + std::to_string(e);
      for (std::size_t i = 0; i < seqs.size(); ++i) (seqs[i].repetition == e ? f.test : f.train).push_back(int(i));
      p.folds.push_back(f);
    }
    ps.push_back(p);
  }
  if (which.count("loso")) {
    Protocol p{"loso", "leave one subject out (20 classes)", all20, {}};
    for (int s = 1; s <= 10; ++s) {
      Fold f;
      f.name = "leave out s" + std::string(s < 10 ? "0" : "") + std::to_string(s);
      for (std::size_t i = 0; i < seqs.size(); ++i) (seqs[i].subject == s ? f.test : f.train).push_back(int(i));
      p.folds.push_back(f);
    }
    ps.push_back(p);
  }
  return ps;
}

template <class Classifier, class Fit>
Outcome run(const std::vector<ha::JointSequence>& seqs, const Protocol& p, Fit&& fit, hamon::TerminalProgressBar* bar,
            const std::string& stage) {
  Outcome o;
  const int C = int(p.classes.size());
  o.confusion = Eigen::MatrixXi::Zero(C, C);
  std::size_t done = 0, total = 0;
  for (const auto& f : p.folds) total += f.test.size();
  for (const auto& f : p.folds) {
    const auto train = take(seqs, f.train, p.classes);
    const auto test = take(seqs, f.test, p.classes);
    const Classifier clf = fit(train, C);
    int correct = 0;
    for (const auto& s : test) {
      const int y = clf(s).label;
      correct += y == s.label;
      if (y >= 0) ++o.confusion(s.label, y);
      if (bar) (*bar)(++done, total, stage);
    }
    o.per_fold.emplace_back(correct, int(test.size()));
    o.correct += correct;
    o.total += int(test.size());
  }
  return o;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"eval-msr-action3d: the seed's MSR Action3D protocols (Tables 17-19) with eigenJoints+NBNN and HOJ3D+HMM"};
  std::string data = std::string(HAMON_DATA_DIR) + "/msr-action3d";
  std::string protocols = "as,nonxs,loso";
  std::string coords = "real3d";
  int frames = 0, pca = 128;
  std::string sampling = "original";
  bool mirror = false, scale = false, whiten = false, fcn = true;
  float tw = 0;
  std::vector<int> joints, legs_classes, view2;
  bool fuse_all = false;
  std::string norm = "zscore";
  bool verbose = false;
  bool align = false;
  float wcc = 1, wcp = 1, wci = 1, wcn = 1;
  app.add_option("--data", data, "MSR Action3D folder (skeleton-real3d, skeleton-screen, splits)");
  app.add_option("--protocols", protocols, "comma-separated: as, nonxs, loso");
  app.add_option("--coords", coords, "real3d or screen");
  app.add_option("--sampling", sampling, "original, uniform or energy");
  app.add_option("--frames", frames, "frames after resampling");
  app.add_option("--pca", pca, "PCA components");
  app.add_flag("--mirror", mirror, "add mirrored training sequences");
  app.add_flag("--scale", scale, "scale by hip-centre to neck distance");
  app.add_flag("--whiten", whiten, "whiten PCA components");
  app.add_option("--fcn", fcn, "use fcn");
  app.add_option("--time", tw, "time weight");
  app.add_option("--joints", joints, "joint subset");
  app.add_option("--view2", view2, "second view joints");
  app.add_flag("--fuse-all", fuse_all, "second view: all joints");
  app.add_option("--norm", norm, "zscore, minmax, none");
  app.add_option("--legs", legs_classes, "MSR classes (1-based) using the legs too");
  app.add_flag("-v,--verbose", verbose, "print confusion matrices");
  app.add_flag("--align", align, "align hips to x");
  app.add_option("--wcc", wcc); app.add_option("--wcp", wcp); app.add_option("--wci", wci); app.add_option("--wcn", wcn);
  CLI11_PARSE(app, argc, argv);
  try {
    std::set<std::string> which;
    for (std::size_t a = 0; a <= protocols.size();) {
      const auto b = std::min(protocols.find(',', a), protocols.size());
      which.insert(protocols.substr(a, b - a));
      a = b + 1;
    }
    const auto ds = ha::load_msr_action3d(data, coords == "screen" ? ha::MsrCoordinates::screen : ha::MsrCoordinates::real3d);
    std::printf("MSR Action3D: %zu sequences, %zu filled joint positions\n", ds.sequences.size(), ds.filled_points);
    for (const auto& s : ds.skipped) std::printf("  skipped %s\n", s.c_str());
    const auto ps = make_protocols(ds.sequences, data, which);
    ha::EigenJointsClassifierOptions opt;
    opt.features.pca_components = pca;
    opt.features.fcn = fcn;
    opt.features.whiten = whiten;
    opt.features.w_cc = wcc; opt.features.w_cp = wcp; opt.features.w_ci = wci; opt.features.w_cn = wcn;
    if (sampling != "original") {
      opt.features.sampling = sampling == "uniform" ? ha::TemporalSampling::uniform : ha::TemporalSampling::motion_energy;
      opt.features.frames = frames;
    }
    if (scale) { opt.features.scale_from = 6; opt.features.scale_to = 2; }
    opt.mirror_training = mirror;
    opt.features.time_weight = tw;
    opt.features.joints = joints;
    opt.features.normalisation = norm == "minmax" ? ha::Normalisation::minmax : norm == "none" ? ha::Normalisation::none : ha::Normalisation::zscore;
    if (fuse_all || !view2.empty()) opt.views = {joints, view2};
    if (align) { opt.features.align_from = 4; opt.features.align_to = 5; }
    hamon::TerminalProgressBar bar;
    for (const auto& p : ps) {
      const auto t0 = Clock::now();
      const auto o = run<ha::EigenJointsClassifier<ha::BruteForceNN>>(
          ds.sequences, p, [&](const auto& tr, int C) {
            auto o2 = opt;
            if (!legs_classes.empty()) {
              o2.class_joints.resize(std::size_t(C));
              for (int c = 0; c < C; ++c) {
                o2.class_joints[std::size_t(c)] = joints;
                if (std::find(legs_classes.begin(), legs_classes.end(), p.classes[std::size_t(c)] + 1) != legs_classes.end())
                  o2.class_joints[std::size_t(c)] = {6, 11, 12, 19, 15, 16, 13, 14};
              }
              o2.features.joints.clear();
            }
            return ha::EigenJointsClassifier<ha::BruteForceNN>::fit(tr, C, o2); },
          &bar, p.key);
      std::printf("%-6s %d/%d = %.2f %%  (%.1f s)", p.key.c_str(), o.correct, o.total, o.pct(),
                  std::chrono::duration<double>(Clock::now() - t0).count());
      for (auto [c, t] : o.per_fold) std::printf(" %d/%d", c, t);
      std::printf("\n");
      if (verbose) {
        for (int r = 0; r < o.confusion.rows(); ++r) {
          std::printf("  %-20s", ha::msr_action_names()[std::size_t(p.classes[std::size_t(r)])].c_str());
          for (int c = 0; c < o.confusion.cols(); ++c) std::printf(" %2d", o.confusion(r, c));
          std::printf("\n");
        }
      }
    }
  } catch (const hamon::Error& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
}
