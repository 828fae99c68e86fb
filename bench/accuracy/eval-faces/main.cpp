// eval-faces: face identification on ORL (seed 8.4.1, Tables 11-12).
// Protocol: 10 subjects (seeded draw) are intruders, never enrolled; each of
// the other 30 enrols 5 of its 10 images (seeded draw) and is tested on the
// other 5. Every image goes through the whole pipeline (cascade detection
// with a whole-image fallback for ORL's tight crops, 68 landmarks,
// alignment, 128-D embedding). Reported: identification rate (test images
// of enrolled people given the right name) and intruder detection rate
// (intruder images declared unknown), per frame, with voting over each
// person's visit (a track), and with voting plus the memory module across
// a stream of visits.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <hamon/core/random.hpp>
#include <hamon/identify/face_database.hpp>
#include <hamon/identify/face_encoder.hpp>
#include <hamon/identify/identity_fusion.hpp>
#include <hamon/io/image_file.hpp>
#include <numeric>
#include <opencv2/imgcodecs.hpp>

namespace fs = std::filesystem;
using namespace hamon;
using namespace hamon::identify;

namespace {
struct Sample {
  int subject = 0;  // 0-based ORL subject
  int image = 0;
  FaceObservation obs;
};

struct Rates {
  int id_ok = 0, id_n = 0, intr_ok = 0, intr_n = 0;
  void add(bool enrolled, int truth_person, int answer) {
    if (enrolled) {
      ++id_n;
      id_ok += answer == truth_person;
    } else {
      ++intr_n;
      intr_ok += answer < 0;
    }
  }
  double id_pct() const { return id_n ? 100.0 * id_ok / id_n : 0; }
  double intr_pct() const { return intr_n ? 100.0 * intr_ok / intr_n : 0; }
};

// One pass over a stream of visits (each a vector of sample indices).
Rates run(const std::vector<Sample>& samples, const std::vector<std::vector<int>>& visits, const FaceDatabase& db,
          const std::vector<int>& person_of_subject, IdentityFusionOptions fo) {
  IdentityFusion fusion(fo);
  Rates r;
  for (const auto& visit : visits) {
    fusion.new_track();
    for (int i : visit) {
      const auto& s = samples[std::size_t(i)];
      const auto fused = fusion.observe(db.person_distances(s.obs.embedding));
      const int truth = person_of_subject[std::size_t(s.subject)];
      r.add(truth >= 0, truth, fused.person);
    }
  }
  return r;
}
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"eval-faces: ORL face identification and intruder detection (seed 8.4.1)"};
  std::string data = std::string(HAMON_DATA_DIR) + "/faces/orl", models = HAMON_FACE_MODEL_DIR;
  std::uint64_t seed = 7;
  int intruders = 10, enrol = 5;
  IdentityFusionOptions fo;
  bool sweep = false;
  float threshold = 0;  // 0 = calibrate on the enrolment images
  app.add_option("--data", data, "ORL folder (s1..s40 of 1..10.pgm)");
  app.add_option("--models", models, "face-api model folder (scripts/setup.d/face-models.sh)");
  app.add_option("--seed", seed, "seed of the intruder and enrolment draws and the visit order");
  app.add_option("--intruders", intruders, "subjects left out as intruders");
  app.add_option("--enrol", enrol, "enrolment images per subject (the rest are tests)");
  app.add_option("--threshold", threshold, "match threshold (descriptor distance); 0 = calibrate on the enrolment set");
  app.add_option("--memory-boost", fo.memory_boost, "memory boost (descriptor distance)");
  app.add_option("--memory-length", fo.memory_length, "decisions the memory remembers");
  app.add_flag("--sweep", sweep, "also print the per-frame rates over a range of thresholds");
  CLI11_PARSE(app, argc, argv);

  try {
    FaceEncoderOptions eo;
    eo.whole_image_fallback = true;  // ORL crops are too tight for the cascades at times
    const FaceEncoder encoder(models, eo);
    Rng rng(seed);
    std::vector<int> subjects(40);
    std::iota(subjects.begin(), subjects.end(), 0);
    std::shuffle(subjects.begin(), subjects.end(), rng);
    std::vector<int> person_of_subject(40, -1);
    FaceDatabase db;
    std::vector<Sample> tests;
    int detected = 0, total = 0;
    std::vector<double> ms;
    for (int k = 0; k < 40; ++k) {
      const int s = subjects[std::size_t(k)];
      const bool is_intruder = k < intruders;
      std::vector<int> images(10);
      std::iota(images.begin(), images.end(), 1);
      std::shuffle(images.begin(), images.end(), rng);
      for (int j = 0; j < 10; ++j) {
        const fs::path file = fs::path(data) / ("s" + std::to_string(s + 1)) / (std::to_string(images[std::size_t(j)]) + ".pgm");
        cv::Mat grey = cv::imread(file.string(), cv::IMREAD_GRAYSCALE);
        if (grey.empty()) throw FileError(file, "not a readable ORL image");
        const auto t0 = std::chrono::steady_clock::now();
        Sample smp{s, images[std::size_t(j)], encoder(io::view_of<const std::uint8_t>(grey))};
        ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
        ++total;
        detected += smp.obs.box.view != FaceView::whole_image;
        if (!is_intruder && j < enrol) {
          person_of_subject[std::size_t(s)] = db.enrol("s" + std::to_string(s + 1), smp.obs.embedding);
        } else {
          tests.push_back(std::move(smp));
        }
      }
    }
    std::string how = "given";
    if (threshold <= 0) {
      const auto cal = db.calibrate_threshold();
      threshold = cal.threshold;
      char b[200];
      std::snprintf(b, sizeof b, "calibrated on the enrolment set only: %.1f %% of %zu same-person pairs below, %.1f %% of %zu other pairs above",
                    cal.same_below_pct, cal.same_pairs, cal.other_above_pct, cal.other_pairs);
      how = b;
    }
    fo.match_threshold = threshold;
    fo.memory_boost = std::min(fo.memory_boost, 0.5f * threshold);
    std::nth_element(ms.begin(), ms.begin() + long(ms.size() / 2), ms.end());
    const double median_ms = ms[ms.size() / 2];

    // Visits: each test subject's images form one track; the stream visits
    // subjects in a seeded random order.
    std::vector<std::vector<int>> visits;
    for (int s = 0; s < 40; ++s) {
      std::vector<int> v;
      for (std::size_t i = 0; i < tests.size(); ++i)
        if (tests[i].subject == s) v.push_back(int(i));
      if (!v.empty()) visits.push_back(v);
    }
    std::shuffle(visits.begin(), visits.end(), rng);

    auto opts = [&](bool voting, bool memory) {
      auto o = fo;
      o.voting = voting;
      if (!memory) o.memory_length = 0;
      return o;
    };
    const Rates single = run(tests, visits, db, person_of_subject, opts(false, false));
    const Rates vote = run(tests, visits, db, person_of_subject, opts(true, false));
    const Rates mem = run(tests, visits, db, person_of_subject, opts(false, true));
    const Rates both = run(tests, visits, db, person_of_subject, opts(true, true));

    std::printf("ORL: %d subjects enrolled x %d images, %d intruders; %zu test images; seed %llu\n", 40 - intruders,
                enrol, intruders, tests.size(), (unsigned long long)seed);
    std::printf("cascade detections: %d/%d (%.1f %%), the rest took the whole-image fallback\n", detected, total,
                100.0 * detected / total);
    std::printf("median encode time per image (detect+landmarks+align+embed): %.1f ms\n", median_ms);
    std::printf("threshold %.3f (%s)\n", fo.match_threshold, how.c_str());
    std::printf("window %d, memory %d decisions, boost %.3f\n", fo.window,
                fo.memory_length, fo.memory_boost);
    std::printf("%-22s %10s %12s\n", "", "id %", "intruder %");
    std::printf("%-22s %10.2f %12.2f\n", "single frame", single.id_pct(), single.intr_pct());
    std::printf("%-22s %10.2f %12.2f\n", "voting (window)", vote.id_pct(), vote.intr_pct());
    std::printf("%-22s %10.2f %12.2f\n", "memory", mem.id_pct(), mem.intr_pct());
    std::printf("%-22s %10.2f %12.2f\n", "voting + memory", both.id_pct(), both.intr_pct());
    std::printf("seed D3.2 Table 12 (CERTH set, with memory): id 86.31 %%\n");
    if (sweep) {
      std::printf("\nper-frame rates by threshold (no voting, no memory)\n%10s %10s %12s\n", "threshold", "id %", "intruder %");
      for (float t = 0.30f; t < 0.801f; t += 0.05f) {
        auto o = opts(false, false);
        o.match_threshold = t;
        o.memory_boost = 0;
        const Rates r = run(tests, visits, db, person_of_subject, o);
        std::printf("%10.2f %10.2f %12.2f\n", t, r.id_pct(), r.intr_pct());
      }
    }
    std::printf("RESULT id_pct=%.2f intruder_pct=%.2f id_single_pct=%.2f intruder_single_pct=%.2f id_vote_pct=%.2f "
                "intruder_vote_pct=%.2f id_memory_pct=%.2f intruder_memory_pct=%.2f detect_pct=%.2f encode_ms=%.1f\n",
                both.id_pct(), both.intr_pct(), single.id_pct(), single.intr_pct(), vote.id_pct(), vote.intr_pct(),
                mem.id_pct(), mem.intr_pct(), 100.0 * detected / total, median_ms);
  } catch (const hamon::Error& e) {
    std::fprintf(stderr, "eval-faces: %s\n", e.what());
    return 1;
  }
  return 0;
}
