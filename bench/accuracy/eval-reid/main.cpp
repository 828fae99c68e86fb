// eval-reid: body-based re-identification (seed 4.3, Tables 14 and 15) on six
// synthetic people rendered by hamon's `render` module: different body
// shapes (global scale g, width s), clothing colours, lighting, viewpoints
// and motions. Each person is enrolled from ONE frame (standing, facing the
// robot, normal light) and tested on many other frames; accuracy with the
// anthropometric features only, the colour features only, and both.
//
// The skeleton is the renderer's ground-truth joints plus seeded Gaussian
// noise (--joint-noise), standing in for the skeleton tracker; colour
// features come from the rendered colour image and silhouette, with the
// sensor's colour noise.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <hamon/body.hpp>
#include <hamon/core.hpp>
#include <hamon/identify.hpp>
#include <hamon/io/image_file.hpp>
#include <hamon/io/opencv_image.hpp>
#include <hamon/io/pictures.hpp>
#include <hamon/render.hpp>
#include <memory>
#include <opencv2/imgproc.hpp>

namespace fs = std::filesystem;
using namespace hamon;

namespace {

struct Cast {
  std::string name;
  double g, s;  // global scale, width factor
  render::Outfit outfit;
};

render::Outfit outfit(Rgb8 top, Rgb8 bottom, bool short_sleeves = false, Rgb8 skin = {224, 172, 138}) {
  render::Outfit o;
  o.skin = skin;
  o.top = top;
  o.sleeve = short_sleeves ? skin : top;
  o.bottom = bottom;
  return o;
}

// Six people as in the seed's household. Some share a build and some share
// clothes, so that neither feature set alone tells everybody apart.
std::vector<Cast> six_people() {
  const Rgb8 jeans{52, 70, 110}, black{35, 35, 38}, beige{170, 150, 115};
  return {
      {"Anna", 0.93, 0.00, outfit({190, 40, 45}, jeans)},                          // red top, jeans
      {"Ben", 1.06, 0.15, outfit({185, 45, 50}, jeans, true, {200, 150, 115})},     // dressed like Anna, taller and wider
      {"Chloe", 0.93, 0.02, outfit({40, 120, 60}, black)},                         // built like Anna, green top
      {"David", 1.02, 0.20, outfit({60, 80, 170}, beige)},                         // blue top, beige trousers
      {"Eva", 0.97, -0.05, outfit({60, 85, 165}, jeans, false, {150, 105, 80})},  // blue top like David, slim
      {"Frank", 1.05, 0.14, outfit({200, 200, 195}, black)},                      // white shirt, built like Ben
  };
}

struct Observation {
  identify::BodySignature signature;
  ColorImage picture;  // crop of the colour frame around the person
  bool visible = false;
};

ColorImage crop_person(const render::SyntheticFrame& f, int tile_w, int tile_h) {
  int u0 = f.mask.width(), v0 = f.mask.height(), u1 = -1, v1 = -1;
  for (int v = 0; v < f.mask.height(); ++v)
    for (int u = 0; u < f.mask.width(); ++u)
      if (f.mask(u, v)) u0 = std::min(u0, u), v0 = std::min(v0, v), u1 = std::max(u1, u), v1 = std::max(v1, v);
  cv::Mat src = io::mat_of(f.color.view());
  cv::Rect r(0, 0, src.cols, src.rows);
  if (u1 >= 0) {
    // keep the tile's aspect ratio, centred on the silhouette's box
    const double cx = 0.5 * (u0 + u1), cy = 0.5 * (v0 + v1);
    double h = 1.1 * (v1 - v0 + 1), w = 1.1 * (u1 - u0 + 1);
    if (w * tile_h > h * tile_w) h = w * tile_h / tile_w; else w = h * tile_w / tile_h;
    r = cv::Rect(int(cx - w / 2), int(cy - h / 2), std::max(1, int(w)), std::max(1, int(h))) & cv::Rect(0, 0, src.cols, src.rows);
  }
  cv::Mat tile;
  cv::resize(src(r), tile, cv::Size(tile_w, tile_h), 0, 0, cv::INTER_AREA);
  return io::image_from<Rgb8>(tile);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"eval-reid: body re-identification (anthropometrics, clothing colour, both) on six rendered people (seed 4.3, Table 14)"};
  int frames = 60;
  double joint_noise = 0.015;
  std::uint64_t seed = 43;
  std::string picture = "docs/img/identify/eval-reid.png";
  bool verbose = false;
  app.add_option("--frames", frames, "test frames per person")->check(CLI::PositiveNumber);
  app.add_option("--joint-noise", joint_noise, "std. dev. of the Gaussian noise added to every joint, metres")->check(CLI::NonNegativeNumber);
  app.add_option("--seed", seed, "seed of viewpoints, motions, lighting, sensor and joint noise");
  app.add_option("--picture", picture, "contact sheet of enrolment and test frames with predicted names (empty: none)");
  app.add_flag("--verbose", verbose, "print the scaled features of the enrolment frames and of every misidentified frame");
  CLI11_PARSE(app, argc, argv);

  try {
    const auto cast = six_people();
    const body::Human10 human;
    Rng rng(seed);
    const double pi = 3.14159265358979;
    namespace mo = body::motions;

    struct Actor {
      std::shared_ptr<body::BodyRig<body::Human10>> rig;
      body::MotionBody mb;
    };
    std::vector<Actor> actors;
    for (const auto& c : cast) {
      auto rig = std::make_shared<body::BodyRig<body::Human10>>(human, body::RigOptions{float(c.s)});
      actors.push_back({rig, body::MotionBody::of(*rig, c.g)});
    }

    // One frame of person p doing `m` at time t, at (x, y) facing `yaw`
    // (pi/2 faces the robot), seen from a camera of `height`/`tilt` under `gain`.
    auto observe = [&](std::size_t p, const body::Motion& m, double t, double x, double y, double yaw, double height,
                       double tilt, double gain, std::uint64_t frame_seed, Rng& noise) {
      const auto rig = actors[p].rig;
      const body::Motion placed = body::placed(m, x, y, yaw);
      render::PersonSpec spec;
      spec.motion = [rig, placed](double tt) { return body::pose_body(*rig, placed(tt)); };
      spec.outfit = cast[p].outfit;
      render::SequenceOptions so;
      so.frames = 1;
      so.start_time_s = t;
      so.seed = frame_seed;
      so.camera.height_m = height;
      so.camera.tilt_rad = tilt;
      so.render.lighting.gain = float(gain);
      const render::SyntheticSequence seq(spec, so);
      const auto f = seq.frame(0);
      Observation o;
      o.visible = std::count(f.mask.pixels().begin(), f.mask.pixels().end(), std::uint8_t(255)) >= 300;
      Skeleton s = f.joints_cam;
      for (std::size_t j = 0; j < kJointCount; ++j)
        for (int k = 0; k < 3; ++k) s[Joint(j)][k] += float(noise.normal(0, joint_noise));
      o.signature = {identify::anthropometrics(s), identify::body_colour(f.color.view(), f.mask.view(), s, f.intrinsics)};
      o.picture = crop_person(f, 60, 120);
      return o;
    };

    // Enrolment: one frame each, standing 2.8 m in front of the robot, facing it, normal light.
    std::vector<Observation> enrol;
    Rng noise(rng());
    for (std::size_t p = 0; p < cast.size(); ++p) {
      enrol.push_back(observe(p, mo::stand(actors[p].mb, 5), 1.0, 2.8, 0.0, pi / 2, 1.3, 0.12, 1.0, rng(), noise));
      if (!enrol.back().signature.anthropometrics || !enrol.back().signature.colour)
        throw InputError("enrolment frame of " + cast[p].name + " gives no features");
    }

    // Test frames: other motions, places, headings, light and camera poses.
    struct Test {
      std::size_t person;
      Observation obs;
      std::string what;
    };
    std::vector<Test> tests;
    const char* motion_names[] = {"walk", "stand", "turn", "wave", "drink", "reach", "bend"};
    TerminalProgressBar bar;
    const std::size_t total = cast.size() * std::size_t(frames);
    for (int i = 0; i < frames; ++i)
      for (std::size_t p = 0; p < cast.size(); ++p) {
        const auto& mb = actors[p].mb;
        const int k = int(rng.uniform_int(0, 6));
        body::Motion m;
        switch (k) {
          case 0: m = mo::walk(mb, 6, rng.uniform(0.7, 1.2)); break;
          case 1: m = mo::stand(mb, 6); break;
          case 2: m = mo::turn_around(mb, 3); break;
          case 3: m = mo::wave(mb, 4); break;
          case 4: m = mo::drink(mb, 5); break;
          case 5: m = mo::reach_forward(mb, 4, rng.uniform(0.9, 1.4)); break;
          default: m = mo::bend(mb, 4, rng.uniform(0.3, 0.7)); break;
        }
        const double t = rng.uniform(0.0, m.duration), x = rng.uniform(2.6, 4.6), y = rng.uniform(-0.3, 0.3) * x;
        // walking starts at the placement and goes forward: aim it across the view
        const double yaw = pi / 2 + rng.uniform(-2.2, 2.2);
        const double height = rng.uniform(1.1, 1.45), tilt = rng.uniform(0.04, 0.2), gain = rng.uniform(0.5, 1.3);
        Observation o = observe(p, m, t, x, y, yaw, height, tilt, gain, rng(), noise);
        char what[96];
        std::snprintf(what, sizeof what, "%s %.1fm %+.0fdeg x%.2f", motion_names[k], x, (yaw - pi / 2) * 180 / pi, gain);
        tests.push_back({p, std::move(o), what});
        bar(tests.size(), total, "rendering test frames");
      }

    const identify::BodyFeatures modes[3] = {identify::BodyFeatures::anthropometrics, identify::BodyFeatures::colour,
                                              identify::BodyFeatures::both};
    const char* mode_names[3] = {"anthropometrics", "colour", "both"};
    double pct[3] = {0, 0, 0};
    std::vector<int> predicted_both(tests.size(), -1);
    std::vector<std::vector<int>> confusion(cast.size(), std::vector<int>(cast.size(), 0));
    std::vector<int> attempts(cast.size(), 0);  // per person: frames with features (an "unknown" answer counts as wrong)
    int usable = 0, unusable = 0;
    for (const auto& t : tests) (t.obs.visible && t.obs.signature.anthropometrics && t.obs.signature.colour ? usable : unusable)++;
    for (int mi = 0; mi < 3; ++mi) {
      identify::BodyReidentifierOptions o;
      o.features = modes[mi];
      identify::BodyReidentifier reid(o);
      for (std::size_t p = 0; p < cast.size(); ++p) {
        reid.enrol(cast[p].name, enrol[p].signature);
        if (verbose && mi == 2) {
          const auto f = identify::body_features(enrol[p].signature, o);
          std::printf("enrolled %-6s:", cast[p].name.c_str());
          for (int j = 0; j < f->size(); ++j) std::printf(" %.1f", (*f)[j]);
          std::printf("\n");
        }
      }
      int ok = 0, n = 0;
      for (std::size_t i = 0; i < tests.size(); ++i) {
        const auto& t = tests[i];
        // Frames without a skeleton or colour regions are not identification attempts (as in the seed).
        if (!t.obs.visible || !t.obs.signature.anthropometrics || !t.obs.signature.colour) continue;
        const auto m = reid(t.obs.signature);
        ++n;
        ok += m.person == int(t.person);
        if (mi == 2) {
          ++attempts[t.person];
          predicted_both[i] = m.person;
          if (verbose && m.person != int(t.person)) {
            const auto f = identify::body_features(t.obs.signature, o);
            std::printf("%s seen as %s (%s):", cast[t.person].name.c_str(), m.person >= 0 ? cast[std::size_t(m.person)].name.c_str() : "?", t.what.c_str());
            for (int j = 0; j < f->size(); ++j) std::printf(" %.1f", (*f)[j]);
            std::printf("\n");
          }
          if (m.person >= 0) ++confusion[t.person][std::size_t(m.person)];
        }
      }
      pct[mi] = n ? 100.0 * ok / n : 0.0;
      std::printf("%-16s %6.2f %%  (%d of %d frames)\n", mode_names[mi], pct[mi], ok, n);
    }
    std::printf("%d test frames with features, %d without (person out of view or regions too small)\n", usable, unusable);
    std::printf("confusion (both; rows = truth):\n%8s", "");
    for (const auto& c : cast) std::printf("%7s", c.name.c_str());
    std::printf("\n");
    for (std::size_t a = 0; a < cast.size(); ++a) {
      std::printf("%8s", cast[a].name.c_str());
      for (std::size_t b = 0; b < cast.size(); ++b) std::printf("%7d", confusion[a][b]);
      std::printf("\n");
    }
    // Seed Table 15: the same per person (its six CERTH subjects are other people).
    std::printf("per person (both):");
    double min_person = 100;
    for (std::size_t a = 0; a < cast.size(); ++a) {
      const double acc = attempts[a] ? 100.0 * confusion[a][a] / attempts[a] : 0.0;
      min_person = std::min(min_person, acc);
      std::printf(" %s %.2f %%", cast[a].name.c_str(), acc);
    }
    std::printf("\nseed D3.2 Table 15 (per subject): 82.03, 96.99, 82.96, 98.39, 99.11, 95.65 %% (lowest 82.03 %%)\n");

    if (!picture.empty()) {
      // One row per person: the enrolment frame, then test frames labelled
      // with the prediction of "both" (green right, red wrong).
      const int cols = 8, tw = 60, th = 120, label_h = 16;
      cv::Mat sheet(int(cast.size()) * (th + label_h), (cols + 1) * tw + 8, CV_8UC3, cv::Scalar(255, 255, 255));
      for (std::size_t p = 0; p < cast.size(); ++p) {
        const int y0 = int(p) * (th + label_h);
        auto put = [&](const ColorImage& tile, int col, const std::string& text, cv::Scalar colour) {
          const int x0 = col * tw + (col > 0 ? 8 : 0);
          io::mat_of(tile.view()).copyTo(sheet(cv::Rect(x0, y0, tw, th)));
          cv::putText(sheet, text, {x0 + 2, y0 + th + 12}, cv::FONT_HERSHEY_SIMPLEX, 0.38, colour, 1, cv::LINE_AA);
        };
        put(enrol[p].picture, 0, cast[p].name, cv::Scalar(0, 0, 0));  // first column: the enrolment frame
        int col = 1;
        for (std::size_t i = 0; i < tests.size() && col <= cols; ++i) {
          if (tests[i].person != p || predicted_both[i] < -1 || !tests[i].obs.visible || !tests[i].obs.signature.colour) continue;
          const int q = predicted_both[i];
          put(tests[i].obs.picture, col++, q >= 0 ? cast[std::size_t(q)].name : "?",
              q == int(p) ? cv::Scalar(0, 140, 0) : cv::Scalar(220, 0, 0));
        }
      }
      if (fs::path(picture).has_parent_path()) fs::create_directories(fs::path(picture).parent_path());
      // 5 bits per channel: the sensor's colour noise would otherwise make the PNG large
      sheet &= cv::Scalar(0xF8, 0xF8, 0xF8);
      io::write_image(picture, io::image_from<Rgb8>(sheet));
      std::printf("wrote %s\n", picture.c_str());
    }
    std::printf("seed D3.2 Table 14: anthropometrics 59.77 %%, colour 68.67 %%, both 92.66 %%\n");
    std::printf("RESULT anthro_pct=%.2f color_pct=%.2f both_pct=%.2f min_person_pct=%.2f frames=%d\n", pct[0], pct[1], pct[2], min_person, usable);
  } catch (const Error& e) {
    std::fprintf(stderr, "eval-reid: %s\n", e.what());
    return 1;
  }
  return 0;
}
