// eval-tracker: the EVAL-style benchmark of the articulated SDF tracker
// (seed 8.5.1, Table 16). Every sequence is rendered by render::SyntheticSequence
// (Kinect QVGA noise model, 30 fps) from a Human10 of its own shape (g, s)
// doing one of the seed's motions in the living room, seen by a robot
// camera at 1.3 m. The tracker is initialised from the ground-truth
// skeleton of frame 0 with a random offset of 5 cm RMS per joint, knows the
// person's width s (a per-user setting) and estimates g from that skeleton;
// when its overlap test fails it asks the same noisy skeleton source again
// (a stand-in for the single-shot estimator) and counts a re-initialisation.
//
// All configurations (lambda = 0.2, lambda = 0, and one ablation per
// complementary feature) run side by side on the same frames. Per
// sequence: average joint distance error (m) and joint accuracy at 0.1 m
// over the 15 joints of every frame with a visible person; frames per
// second of observation + tracking on one thread (median frame time).
//
//   eval-tracker                       # 13 sequences x 300 frames, all configurations
//   eval-tracker --frames 90 --only walk,sit   # quick look
//   eval-tracker --pictures docs/img/track
// Ends with: RESULT err_m=... acc10_pct=... fps=... reinit=...
#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <map>
#include <memory>
#include <numeric>
#include <sstream>
#include <string>
#include <vector>

#include <hamon/body.hpp>
#include <hamon/forest/body_parts.hpp>
#include <hamon/io.hpp>
#include <hamon/render.hpp>
#include <hamon/track.hpp>

using namespace hamon;
namespace fs = std::filesystem;

namespace {

struct SequenceSpec {
  std::string name, kind;
  std::function<body::Motion(const body::MotionBody&)> motion;
  double g = 1, s = 0;
  bool occluder = false;
};

struct Config {
  std::string name;
  track::TrackerOptions options;
};

struct Tally {
  double err_sum = 0;
  std::size_t joints = 0, within = 0, frames = 0, reinit = 0, lost = 0, swaps = 0;
  std::vector<double> ms;
  void add(const Skeleton& est, const Skeleton& gt) {
    ++frames;
    for (std::size_t j = 0; j < kJointCount; ++j) {
      const double e = (est.positions[j] - gt.positions[j]).norm();
      err_sum += e;
      within += e < 0.1;
      ++joints;
    }
  }
  [[nodiscard]] double err() const { return joints ? err_sum / double(joints) : 0; }
  [[nodiscard]] double acc() const { return joints ? 100.0 * double(within) / double(joints) : 0; }
  [[nodiscard]] double median_ms() const {
    if (ms.empty()) return 0;
    auto v = ms;
    std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(v.size() / 2), v.end());
    return v[v.size() / 2];
  }
  void merge(const Tally& o) {
    err_sum += o.err_sum, joints += o.joints, within += o.within, frames += o.frames;
    reinit += o.reinit, lost += o.lost, swaps += o.swaps;
    ms.insert(ms.end(), o.ms.begin(), o.ms.end());
  }
};

Skeleton noisy(const Skeleton& gt, Rng& rng, double rms_m) {
  Skeleton s = gt;
  const double sd = rms_m / std::sqrt(3.0);
  for (std::size_t j = 0; j < kJointCount; ++j) {
    s.positions[j] += Eigen::Vector3f(float(rng.normal(0, sd)), float(rng.normal(0, sd)), float(rng.normal(0, sd)));
    s.confidence[j] = 1;
  }
  return s;
}

std::vector<SequenceSpec> sequences(const fs::path& data) {
  namespace mo = body::motions;
  using MB = body::MotionBody;
  const double pi = 3.14159265358979;
  std::vector<SequenceSpec> v;
  v.push_back({"walk across", "walk", [](const MB& mb) {
                 body::MotionSequence q;
                 q.then(mo::walk(mb, 3.5, 0.8)).then(mo::turn_around(mb, 1.5)).then(mo::walk(mb, 3.5, 0.8)).then(mo::stand(mb, 2));
                 return body::placed(q.motion(), 2.9, -1.4, 0.0);
               }, 1.00, 0.00});
  v.push_back({"walk towards", "walk", [pi](const MB& mb) {
                 body::MotionSequence q;
                 q.then(mo::walk(mb, 3, 0.6)).then(mo::turn_around(mb, 2)).then(mo::walk(mb, 3, 0.6)).then(mo::stand(mb, 2));
                 return body::placed(q.motion(), 4.3, 0.1, pi / 2);
               }, 1.06, 0.10});
  v.push_back({"turn around", "turn", [pi](const MB& mb) {
                 body::MotionSequence q;
                 q.then(mo::stand(mb, 2)).then(mo::turn_around(mb, 2)).then(mo::stand(mb, 2)).then(mo::turn_around(mb, 2)).then(mo::stand(mb, 2));
                 return body::placed(q.motion(), 2.8, 0.0, pi / 2);
               }, 0.95, 0.05});
  v.push_back({"sit down, stand up", "sit", [pi](const MB& mb) {
                 body::MotionSequence q;
                 q.then(mo::stand(mb, 1.5)).then(mo::sit_down(mb, 2.5)).then(mo::sit_idle(mb, 2)).then(mo::stand_up(mb, 2.5)).then(mo::stand(mb, 1.5));
                 return body::placed(q.motion(), 2.7, -0.3, pi / 2 + 0.3);
               }, 1.02, 0.20});
  v.push_back({"wave", "arms", [pi](const MB& mb) { return body::placed(mo::wave(mb, 10), 2.7, -0.3, pi / 2 + 0.3); }, 0.92, -0.05});
  v.push_back({"drink", "arms", [pi](const MB& mb) {
                 body::MotionSequence q;
                 q.then(mo::drink(mb, 5)).then(mo::drink(mb, 5));
                 return body::placed(q.motion(), 2.6, 0.2, pi / 2 - 0.4);
               }, 1.08, 0.15});
  v.push_back({"reach forward", "arms", [pi](const MB& mb) {
                 body::MotionSequence q;
                 q.then(mo::reach_forward(mb, 4)).then(mo::stand(mb, 1)).then(mo::reach_forward(mb, 4, 0.9)).then(mo::stand(mb, 1));
                 return body::placed(q.motion(), 2.7, 0.0, pi / 2 - 0.8);
               }, 0.98, 0.00});
  v.push_back({"bend", "bend", [pi](const MB& mb) {
                 body::MotionSequence q;
                 q.then(mo::bend(mb, 4)).then(mo::stand(mb, 1)).then(mo::bend(mb, 4, 0.8)).then(mo::stand(mb, 1));
                 return body::placed(q.motion(), 2.7, 0.0, pi / 2 + 0.6);
               }, 1.00, 0.25});
  v.push_back({"behind a cabinet", "occlusion", [](const MB& mb) {
                 body::MotionSequence q;
                 q.then(mo::walk(mb, 3, 0.7)).then(mo::wave(mb, 4)).then(mo::walk(mb, 3, 0.5));
                 return body::placed(q.motion(), 3.0, -1.2, 0.0);
               }, 1.04, 0.05, true});
  v.push_back({"at the image edge", "edge", [](const MB& mb) {
                 body::MotionSequence q;
                 q.then(mo::walk(mb, 3, 0.35)).then(mo::wave(mb, 4)).then(mo::turn_around(mb, 1.5)).then(mo::walk(mb, 1.5, 0.5));
                 return body::placed(q.motion(), 2.6, 0.5, 0.0);
               }, 0.97, 0.10});
  v.push_back({"leg crossing", "legs", [pi](const MB& mb) {
                 body::MotionSequence q;
                 q.then(mo::leg_crossing(mb, 5)).then(mo::leg_crossing(mb, 5));
                 return body::placed(q.motion(), 2.6, 0.0, pi / 2 + 0.2);
               }, 1.03, 0.00});
  v.push_back({"sit and drink", "sit", [pi](const MB& mb) {
                 body::MotionSequence q;
                 q.then(mo::sit_down(mb, 2.5)).then(mo::drink(mb, 5, true)).then(mo::stand_up(mb, 2.5));
                 return body::placed(q.motion(), 2.6, -0.5, pi / 2 + 0.5);
               }, 0.94, 0.30});
  const fs::path bvh = data / "mocap" / "cmu_02_01_walk.bvh";
  if (fs::exists(bvh)) {
    auto clip = std::make_shared<body::Bvh>(body::read_bvh(bvh));
    v.push_back({"motion capture walk (CMU 02_01)", "walk", [clip](const MB& mb) {
                   // the clip starts wherever the capture did: recentre it on the
                   // floor origin, facing +y, so `placed` puts it in the room
                   body::Motion w = body::retarget_bvh(*clip, mb);
                   const body::HumanPose p0 = w(0);
                   w = body::placed(w, 0, 0, -body::heading(p0));
                   const Eigen::Vector3d t0 = w(0).translation;
                   w = body::placed(w, -t0.x(), -t0.y(), 0);
                   body::MotionSequence q;
                   q.then(w).then(mo::turn_around(mb, 2)).then(w).then(mo::stand(mb, 3));
                   return body::placed(q.motion(), 3.1, -1.5, 0.0);
                 }, 1.0, 0.05});
  } else {
    std::printf("note: %s is missing; the motion capture sequence is skipped\n", bvh.string().c_str());
  }
  return v;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"eval-tracker: EVAL-style benchmark of the articulated SDF tracker (seed Table 16)"};
  int frames = 300;
  std::string only, pictures, configs_arg = "all";
  std::uint64_t seed = 7;
  double init_noise = 0.05;
  app.add_option("--frames", frames, "frames per sequence (30 fps)")->check(CLI::PositiveNumber);
  app.add_option("--only", only, "comma-separated sequence kinds or name prefixes (default: all)");
  app.add_option("--configs", configs_arg, "all, 'main' (lambda 0.2 and 0 only) or 'size' (main and the size learned from the depth data)");
  app.add_option("--pictures", pictures, "folder for one picture per sequence kind (empty: none)");
  app.add_option("--seed", seed, "seed of sensor noise and initialisation noise");
  app.add_option("--init-noise", init_noise, "RMS offset of each initial joint, metres");
  double dthresh = -1, lambda = -1;
  int iterations = -1;
  app.add_option("--dthresh", dthresh, "override D_thresh (m) of every configuration");
  app.add_option("--lambda", lambda, "override lambda of the first configuration");
  app.add_option("--iterations", iterations, "override the BFGS iterations per frame");
  std::string init = "gt", model_path = HAMON_MODEL_DIR "/body_parts.hbp";
  app.add_option("--init", init, "skeleton source of (re-)initialisation: gt (ground truth + noise) or forest (the body-part classifier, no ground truth)");
  app.add_option("--model", model_path, "body-part model for --init forest");
  double model_width = std::numeric_limits<double>::quiet_NaN();
  app.add_option("--model-width", model_width, "the tracker's model width s for every sequence (default: each person's own)")
      ->check(CLI::Range(-0.85, 4.0));
  std::string verbose;
  app.add_option("--verbose", verbose, "print every frame of the sequences of this kind (first configuration)");
  std::string data_dir = HAMON_DATA_DIR;
  app.add_option("--data", data_dir, "data folder (for the motion capture clip)");
  CLI11_PARSE(app, argc, argv);

  try {
    std::vector<Config> configs;
    {
      track::TrackerOptions base;
      base.init.estimate_scale = true;
      if (dthresh > 0) base.energy.outlier_distance_m = dthresh;
      if (iterations > 0) base.max_iterations = iterations;
      if (lambda >= 0) base.energy.reciprocal_weight = lambda;
      configs.push_back({"lambda=0.2", base});
      auto c = base;
      c.energy.reciprocal_weight = 0;
      configs.push_back({"lambda=0", c});
      if (configs_arg == "all") {
        c = base, c.energy.outlier_distance_m = std::numeric_limits<double>::infinity();
        configs.push_back({"no outlier removal", c});
        c = base, c.visibility = false;
        configs.push_back({"no visibility", c});
        c = base, c.leg_crossing = false;
        configs.push_back({"no leg-crossing fix", c});
        c = base, c.failure_detection = false;
        configs.push_back({"no failure detection", c});
      }
      if (configs_arg == "all" || configs_arg == "size") {
        c = base, c.energy.optimise_scale = true;  // g from the skeleton, then learned over 30 frames
        configs.push_back({"size learned", c});
      }
    }
    const body::Human10 human;
    auto specs = sequences(data_dir);
    if (!only.empty()) {
      std::vector<std::string> keys;
      std::stringstream ss(only);
      for (std::string k; std::getline(ss, k, ',');) keys.push_back(k);
      std::erase_if(specs, [&](const SequenceSpec& s) {
        return std::none_of(keys.begin(), keys.end(), [&](const std::string& k) { return s.kind == k || s.name.rfind(k, 0) == 0; });
      });
    }
    if (specs.empty()) throw ConfigError("--only", "names no sequence");
    if (!pictures.empty()) fs::create_directories(pictures);
    if (init != "gt" && init != "forest") throw ConfigError("--init", "gt or forest");
    std::optional<forest::BodyPartClassifier> parts;
    if (init == "forest") parts = forest::BodyPartClassifier::load(model_path);
    std::size_t forest_failures = 0;

    render::CameraPlacement cam;
    cam.tilt_rad = 0.25;
    std::vector<std::vector<Tally>> table(specs.size(), std::vector<Tally>(configs.size()));
    Rng rng(seed);
    std::map<std::string, bool> pictured;
    TerminalProgressBar bar;
    const std::size_t total = specs.size() * std::size_t(frames);
    std::size_t done = 0;
    for (std::size_t si = 0; si < specs.size(); ++si) {
      const auto& spec = specs[si];
      auto rig = std::make_shared<const body::BodyRig<body::Human10>>(human, body::RigOptions{float(spec.s)});
      const auto mb = body::MotionBody::of(*rig, spec.g);
      const body::Motion m = spec.motion(mb);
      render::SequenceOptions so;
      so.camera = cam;
      so.frames = frames;
      so.seed = rng();
      if (spec.occluder) {
        // a tall cabinet between the robot and the person's path
        so.scene.add(render::make_box({0.45f, 0.9f, 1.05f}, {150, 120, 90}, render::label_of(render::SceneClass::occluder))
                         .place(2.2f, -0.1f, 0.0f));
      }
      render::SyntheticSequence seq([rig, m](double t) { return body::pose_body(*rig, m(t)); }, so);
      const track::TrackerModel<body::Human10> model(
          std::isnan(model_width) ? rig : std::make_shared<const body::BodyRig<body::Human10>>(human, body::RigOptions{float(model_width)}));
      std::vector<track::Tracker<body::Human10>> trackers;
      for (const auto& c : configs) trackers.emplace_back(model, c.options);
      std::vector<Rng> init_rng;
      for (std::size_t c = 0; c < configs.size(); ++c) init_rng.emplace_back(seed * 1000 + si * 10 + c);

      for (int i = 0; i < frames; ++i) {
        const auto f = seq.frame(std::size_t(i));
        for (std::size_t c = 0; c < configs.size(); ++c) {
          auto& tr = trackers[c];
          auto& tally = table[si][c];
          auto source = [&](const track::Observation&) -> std::optional<Skeleton> {
            if (!parts) return noisy(f.joints_cam, init_rng[c], init_noise);
            auto est = parts->estimate_joints(f.depth_mm.view(), f.mask.view(), f.intrinsics);
            if (!est) {
              ++forest_failures;
              return std::nullopt;
            }
            return est->skeleton;
          };
          const auto t0 = std::chrono::steady_clock::now();
          const auto obs = track::Observation::from_depth(f.depth_mm.view(), f.mask.view(), f.intrinsics, {}, f.timestamp_s);
          const bool was_init = tr.initialised();
          const auto r = tr.track(obs, source);
          const auto t1 = std::chrono::steady_clock::now();
          if (!obs.usable()) continue;  // nobody in view: not scored
          tally.ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
          if (r.status == track::TrackStatus::reinitialised && was_init) ++tally.reinit;
          if (r.status == track::TrackStatus::lost) ++tally.lost;
          if (r.legs_swapped) ++tally.swaps;
          tally.add(r.skeleton, f.joints_cam);
          if (c == 0 && spec.kind == verbose) {
            double e = 0, worst = 0;
            std::size_t wj = 0;
            for (std::size_t j = 0; j < kJointCount; ++j) {
              const double d = (r.skeleton.positions[j] - f.joints_cam.positions[j]).norm();
              e += d / kJointCount;
              if (d > worst) worst = d, wj = j;
            }
            std::printf("\n%3d %-14s overlap %.2f err %.3f worst %s %.3f it %d pts %ld in %zu out %zu frz %zu rcp %zu coll %.2f",
                        i, track::to_string(r.status), r.overlap, e, std::string(joint_name(Joint(wj))).c_str(), worst,
                        r.iterations, long(obs.points.cols()), r.stats.inliers, r.stats.outliers, r.stats.frozen,
                        r.stats.reciprocal_active, r.collision);
          }
          if (c == 0 && !pictures.empty() && !pictured[spec.kind] && i == frames / 2) {
            pictured[spec.kind] = true;
            ColorImage img = io::depth_colormap(f.depth_mm.view(), 500, 6000);
            io::draw_skeleton(img.view(), f.joints_cam, f.intrinsics, {255, 255, 255}, 1);
            io::draw_skeleton(img.view(), r.skeleton, f.intrinsics, {40, 255, 40}, 2);
            io::write_image(fs::path(pictures) / ("track_" + spec.kind + ".png"), img);
          }
        }
        bar(++done, total, spec.name);
      }
    }

    // ---- tables ----
    std::printf("\nPer sequence (15 joints, every frame with the person in view), one thread:\n");
    std::printf("%-34s %6s %5s", "sequence", "g", "s");
    for (std::size_t c = 0; c < std::min<std::size_t>(2, configs.size()); ++c)
      std::printf(" | %-10s err(m) acc10(%%)", configs[c].name.c_str());
    std::printf(" | ms/frame reinit swaps\n");
    std::vector<Tally> all(configs.size());
    for (std::size_t si = 0; si < specs.size(); ++si) {
      std::printf("%-34s %6.2f %5.2f", specs[si].name.c_str(), specs[si].g, specs[si].s);
      for (std::size_t c = 0; c < std::min<std::size_t>(2, configs.size()); ++c)
        std::printf(" | %-10s %6.3f %8.2f", "", table[si][c].err(), table[si][c].acc());
      std::printf(" | %8.2f %6zu %5zu\n", table[si][0].median_ms(), table[si][0].reinit, table[si][0].swaps);
      for (std::size_t c = 0; c < configs.size(); ++c) all[c].merge(table[si][c]);
    }
    std::printf("\nConfigurations (all sequences):\n%-24s %8s %9s %9s %7s %6s %6s\n", "configuration", "err(m)", "acc10(%)",
                "ms/frame", "fps", "reinit", "lost");
    for (std::size_t c = 0; c < configs.size(); ++c) {
      const double ms = all[c].median_ms();
      std::printf("%-24s %8.4f %9.2f %9.2f %7.1f %6zu %6zu\n", configs[c].name.c_str(), all[c].err(), all[c].acc(), ms,
                  ms > 0 ? 1000.0 / ms : 0.0, all[c].reinit, all[c].lost);
    }
    std::printf("seed (EVAL, CUDA GPU, ~20 fps): err 0.045 m, acc10 91.38 %%\n");
    std::printf("initialisation: %s%s\n", init == "gt" ? "ground truth + noise" : "body-part forest (no ground truth)",
                parts ? (", " + std::to_string(forest_failures) + " forest calls without a skeleton").c_str() : "");
    const double ms = all[0].median_ms();
    std::printf("RESULT err_m=%.4f acc10_pct=%.2f fps=%.1f reinit=%zu\n", all[0].err(), all[0].acc(),
                ms > 0 ? 1000.0 / ms : 0.0, all[0].reinit);
  } catch (const Error& e) {
    std::fprintf(stderr, "eval-tracker: %s\n", e.what());
    return 1;
  }
  return 0;
}
