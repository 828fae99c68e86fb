// hamon-identify: enrols people from face images, then identifies the faces
// of an image sequence (seed 4.2), writing each picture with the face box,
// the frame's own answer and the voted answer (name or UNKNOWN).
//   hamon-identify --enrol DIR [--sequence FILES|DIR...] [--db faces.hfdb] [-o OUT]
// DIR holds one subfolder per person (its name) of face images; a saved
// database (--db) is loaded instead when --enrol is not given.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <hamon/identify.hpp>
#include <hamon/io/image_file.hpp>
#include <hamon/io/pictures.hpp>
#include <opencv2/imgproc.hpp>

namespace fs = std::filesystem;
using namespace hamon;
using namespace hamon::identify;

namespace {
std::vector<fs::path> images_in(const fs::path& p) {
  std::vector<fs::path> out;
  if (fs::is_directory(p)) {
    for (const auto& e : fs::directory_iterator(p))
      if (e.is_regular_file()) out.push_back(e.path());
    std::sort(out.begin(), out.end(), [](const fs::path& a, const fs::path& b) {
      // natural order: 2.pgm before 10.pgm
      const auto sa = a.stem().string(), sb = b.stem().string();
      return sa.size() != sb.size() ? sa.size() < sb.size() : sa < sb;
    });
  } else {
    out.push_back(p);
  }
  return out;
}
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"hamon-identify: enrol faces, then identify them in a sequence of images"};
  std::string enrol_dir, db_file, models = HAMON_FACE_MODEL_DIR, out = "hamon-identify-out";
  std::vector<std::string> sequence;
  float threshold = 0;
  bool fallback = false;
  int scale = 0;
  app.add_option("--enrol", enrol_dir, "folder of one subfolder of face images per person");
  app.add_option("--db", db_file, "face database to write after enrolment, or to read without --enrol");
  app.add_option("--sequence", sequence, "images or folders of images to identify, in order; each entry is one track (voting restarts)");
  app.add_option("--models", models, "face-api model folder (scripts/setup.d/face-models.sh)");
  app.add_option("--threshold", threshold, "match threshold; 0 = calibrated on the enrolment images");
  app.add_flag("--whole-image-fallback", fallback, "take the whole image as the face when no cascade fires (pre-cropped faces)");
  app.add_option("--scale", scale, "enlarge output pictures by this factor (0 = to at least 320 px wide)");
  app.add_option("-o,--out", out, "output folder");
  CLI11_PARSE(app, argc, argv);
  try {
    FaceEncoderOptions eo;
    eo.whole_image_fallback = fallback;
    const FaceEncoder encoder(models, eo);
    FaceDatabase db;
    if (!enrol_dir.empty()) {
      std::vector<fs::path> people;
      for (const auto& e : fs::directory_iterator(enrol_dir))
        if (e.is_directory()) people.push_back(e.path());
      std::sort(people.begin(), people.end());
      for (const auto& person : people)
        for (const auto& f : images_in(person)) {
          const auto obs = encoder(io::read_color(f).view());
          if (!obs.ok()) {
            std::printf("enrol %s: %s: %s, skipped\n", person.filename().c_str(), f.filename().c_str(), to_string(obs.status));
            continue;
          }
          db.enrol(person.filename().string(), obs.embedding);
        }
      std::printf("enrolled %zu people, %zu signatures\n", db.size(), db.signature_count());
      if (!db_file.empty()) db.save(db_file);
    } else if (!db_file.empty()) {
      db = FaceDatabase::load(db_file);
      std::printf("loaded %zu people from %s\n", db.size(), db_file.c_str());
    } else {
      std::fprintf(stderr, "hamon-identify: give --enrol DIR or --db FILE\n");
      return 2;
    }
    if (db.empty()) throw InputError("nobody could be enrolled (no face found in the enrolment images)");
    IdentityFusionOptions fo;
    fo.match_threshold = threshold > 0 ? threshold : 0.5f;
    if (threshold <= 0) {
      try {
        fo.match_threshold = db.calibrate_threshold().threshold;
      } catch (const InputError&) {
        std::printf("too few signatures to calibrate; threshold %.2f\n", fo.match_threshold);
      }
    }
    fo.memory_boost = std::min(fo.memory_boost, 0.5f * fo.match_threshold);
    std::printf("match threshold %.3f\n", fo.match_threshold);
    IdentityFusion fusion(fo);
    fs::create_directories(out);
    int n = 0;
    for (const auto& item : sequence) {
      fusion.new_track();  // each --sequence entry (a file or a folder) is one person's track
      for (const auto& f : images_in(item)) {
        ColorImage img = io::read_color(f);
        const auto obs = encoder(img.view());
        std::string frame = to_string(obs.status), voted = "-";
        if (obs.ok()) {
          const auto fused = fusion.observe(db.person_distances(obs.embedding));
          frame = fused.frame_person >= 0 ? db.name(fused.frame_person) : "unknown";
          voted = fused.person >= 0 ? db.name(fused.person) : "UNKNOWN";
        }
        const int k = scale > 0 ? scale : std::max(1, (320 + img.width() - 1) / img.width());
        cv::Mat big;
        cv::resize(io::mat_of(img.view()), big, cv::Size(), k, k, cv::INTER_CUBIC);
        ColorImage pic = io::image_from<Rgb8>(big);
        if (obs.ok()) {
          cv::Mat m = io::mat_of(pic.view());
          const bool known = voted != "UNKNOWN";
          cv::rectangle(m, cv::Rect(obs.box.x * k, obs.box.y * k, obs.box.width * k, obs.box.height * k),
                        known ? cv::Scalar(60, 220, 60) : cv::Scalar(230, 40, 40), 2);
          for (const auto& p : obs.landmarks) cv::circle(m, cv::Point(int(p.x() * k), int(p.y() * k)), 1, cv::Scalar(255, 255, 0), cv::FILLED);
        }
        io::draw_label(pic.view(), voted, 6, 22, voted == "UNKNOWN" ? Rgb8{255, 80, 80} : Rgb8{120, 255, 120}, 0.7);
        io::draw_label(pic.view(), "frame: " + frame, 6, pic.height() - 8, {255, 255, 255}, 0.45);
        char name[64];
        std::snprintf(name, sizeof name, "frame_%05d.png", n++);
        io::write_image(fs::path(out) / name, pic);
        std::printf("%s: frame %s, voted %s\n", f.string().c_str(), frame.c_str(), voted.c_str());
      }
    }
    std::printf("wrote %d pictures to %s/\n", n, out.c_str());
  } catch (const hamon::Error& e) {
    std::fprintf(stderr, "hamon-identify: %s\n", e.what());
    return 1;
  }
  return 0;
}
