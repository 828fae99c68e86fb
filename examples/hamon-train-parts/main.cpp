// hamon-train-parts: trains the body-part classifier and orientation
// forests (seed 3.5, 5.2.1) on rendered people and writes the versioned
// model file (forest/body_parts.hpp, "HAMONBP" version 3).
//   hamon-train-parts                                  # the model committed as models/body_parts.hbp
//   hamon-train-parts --frames 200 --out /tmp/small.hbp
// Deterministic for --seed and --data-seed whatever --threads.
#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <hamon/forest/body_parts.hpp>

using namespace hamon;
namespace fs = std::filesystem;

int main(int argc, char** argv) {
  CLI::App app{"hamon-train-parts: train the body-part / orientation forests on rendered people (seed 3.5, 5.2.1)"};
  forest::BodyPartDataOptions data;
  data.num_shapes = 2000;  // as many shapes as people per shape are few: the forests learn the body, not 12 bodies
  forest::BodyPartTrainOptions train;
  std::string out = "models/body_parts.hbp";
  std::vector<std::string> bvh = {std::string(HAMON_DATA_DIR) + "/mocap/cmu_02_01_walk.bvh"};
  bool no_orientation = false, no_bvh = false, recalibrate = false;
  app.add_option("-o,--out", out, "model file to write");
  app.add_option("--frames", train.frames, "rendered training people");
  app.add_option("--calibration-frames", train.calibration_frames, "held-apart people for the joint calibration");
  app.add_option("--pixels", train.pixels_per_frame, "training pixels per person");
  app.add_option("--trees", train.parts.num_trees, "trees of the part forest");
  app.add_option("--depth", train.parts.max_depth, "depth limit of the part forest");
  app.add_option("--features", train.parts.num_features, "candidate features per node (part forest)");
  app.add_option("--min-leaf", train.parts.min_samples_leaf, "minimum samples per leaf (part forest)");
  app.add_option("--orientation-trees", train.orientation.num_trees, "trees of the orientation forest");
  app.add_option("--orientation-depth", train.orientation.max_depth, "depth limit of the orientation forest");
  app.add_option("--orientation-frames", train.orientation_frames, "rendered people for the orientation forest");
  app.add_option("--orientation-pixels", train.orientation_pixels_per_frame, "training pixels per person (orientation forest)");
  app.add_option("--orientation-features", train.orientation.num_features, "candidate features per node (orientation forest)");
  app.add_option("--orientation-min-leaf", train.orientation.min_samples_leaf, "minimum samples per leaf (orientation forest)");
  bool no_mirror = false, orientation_only = false;
  app.add_flag("--no-mirror", no_mirror, "do not add the mirrored orientation people");
  app.add_flag("--orientation-only", orientation_only, "only retrain the orientation and direction forests of the model in --out");
  bool direction_only = false, no_direction = false;
  app.add_flag("--direction-only", direction_only, "only retrain the direction forest of the model in --out");
  app.add_flag("--no-direction", no_direction, "skip the direction forest");
  app.add_option("--direction-offset", train.direction_feature.max_offset_pxm, "largest feature offset of the direction forest, pixel·metres");
  bool direction_unbalanced = false;
  app.add_flag("--direction-unbalanced", direction_unbalanced, "draw the direction forest's pixels uniformly over the person, not evenly over the part groups");
  app.add_flag("!--orientation-unbalanced", train.orientation_balanced_groups, "draw the orientation forest's pixels uniformly over the person, not evenly over the part groups");
  app.add_option("--direction-trees", train.direction.num_trees, "trees of the direction forest");
  app.add_option("--direction-frames", train.direction_frames, "rendered people for the direction forest (those turned far enough count)");
  app.add_option("--direction-min-deg", train.direction_min_deg, "the direction forest's people are turned at least this far from the camera");
  bool side_only = false, no_side = false;
  app.add_flag("--side-only", side_only, "only refit the side model (the profiles' front / back decision) of the model in --out");
  app.add_flag("--no-side", no_side, "no side model (the fixed rule decides a profile's side)");
  app.add_option("--side-frames", train.side_frames, "people the side model is fitted on (after every forest's people)");
  app.add_option("--side-l2", train.side_l2, "ridge of the side model's logistic regression");
  bool no_side_descriptor = false, no_side_mirror = false;
  app.add_flag("--no-side-descriptor", no_side_descriptor, "the side model weighs the forests' votes only, not the person's depth-gradient descriptor");
  app.add_flag("--no-side-mirror", no_side_mirror, "the side model's people without their image mirrors");
  app.add_flag("--recalibrate", recalibrate, "only refit the joint calibration of the model in --out (same --data-seed, --frames, --calibration-frames)");
  forest::BodyPartOptions infer;
  app.add_option("--bandwidth", infer.mean_shift.bandwidth_m, "mean-shift kernel width the joints are calibrated for, metres");
  app.add_option("--min-prob", infer.min_part_probability, "part probability below which a pixel does not vote (calibration)");
  app.add_flag("--no-orientation", no_orientation, "skip the orientation forest");
  app.add_option("--shapes", data.num_shapes, "body shapes (g, s)");
  app.add_option("--bvh", bvh, "BVH motions added to the procedural ones");
  app.add_flag("--no-bvh", no_bvh, "procedural motions only");
  app.add_option("--occluders", data.occluder_probability, "share of people behind an occluder box");
  app.add_option("--seed", train.seed, "seed of the pixel sampling and the forests");
  app.add_option("--data-seed", data.seed, "seed of the rendered people");
  app.add_option("--threads", train.threads, "threads (0 = all cores)");
  CLI11_PARSE(app, argc, argv);
  try {
    train.train_orientation = !no_orientation;
    train.orientation_mirror = !no_mirror;
    if (orientation_only && (recalibrate || no_orientation)) throw ConfigError("--orientation-only", "not with --recalibrate or --no-orientation");
    if (side_only && (no_side || recalibrate || orientation_only || direction_only || no_orientation))
      throw ConfigError("--side-only", "not with --no-side, --recalibrate, --orientation-only, --direction-only or --no-orientation");
    train.train_side = !no_side;
    train.side_descriptor = !no_side_descriptor;
    train.side_mirror = !no_side_mirror;
    if (!no_bvh)
      for (const auto& b : bvh) {
        if (!fs::exists(b)) throw FileError(b, "BVH file not found (use --no-bvh to train on procedural motions only)");
        data.bvh_files.emplace_back(b);
      }
    const auto t0 = std::chrono::steady_clock::now();
    const forest::BodyPartDataGenerator gen(data);
    TerminalProgressBar bar;
    const Progress progress = [&](std::size_t d, std::size_t t, std::string_view s) { bar(d, t, s); };
    forest::BodyPartModel model;
    train.train_direction = !no_direction;
    train.direction_balanced_groups = !direction_unbalanced;
    auto refit_side = [&] {
      model.side = train.train_side ? forest::train_side_model(model, gen, forest::side_people_first(train), std::size_t(train.side_frames),
                                                               train.threads, train.side_l2, progress, {}, train.side_descriptor, train.side_mirror)
                                    : forest::SideModel{};
    };
    if (side_only) {
      model = forest::BodyPartModel::load(out);
      refit_side();
    } else if (orientation_only || direction_only) {
      model = forest::BodyPartModel::load(out);
      if (orientation_only) model.orientation = forest::train_orientation_forest(gen, train, progress);
      if (train.train_direction) model.direction = forest::train_direction_forest(gen, train, progress);
      refit_side();  // it reads the forests' votes
    } else if (recalibrate) {
      model = forest::BodyPartModel::load(out);
      forest::calibrate_joints(model, gen, std::size_t(train.frames), std::size_t(std::max(1, train.calibration_frames)), train.threads, progress, infer);
    } else {
      model = forest::train_body_part_model(gen, train, progress);
      if (train.calibration_frames > 0)  // for the inference options given here (the defaults unless set)
        forest::calibrate_joints(model, gen, std::size_t(train.frames), std::size_t(train.calibration_frames), train.threads, progress, infer);
    }
    if (const auto parent = fs::path(out).parent_path(); !parent.empty()) fs::create_directories(parent);
    model.save(out);
    const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::size_t leaves = 0;
    for (const auto& t : model.parts.trees()) leaves += t.num_leaves(model.parts.leaf_dim());
    std::printf("\nwrote %s: %.2f MB, part forest %zu trees / %zu nodes / %zu leaves, orientation forest %zu trees / %zu nodes, direction forest %zu trees / %zu nodes, %.0f s\n",
                out.c_str(), double(fs::file_size(out)) / 1e6, model.parts.num_trees(), model.parts.num_nodes(), leaves,
                model.orientation.num_trees(), model.orientation.num_nodes(), model.direction.num_trees(), model.direction.num_nodes(), secs);
    if (!model.side.empty()) {
      std::printf("side model (direction per group, part side per group, bias):");
      for (float w : model.side.weights) std::printf(" %.3f", double(w));
      std::printf(" | %.3f\n", double(model.side.bias));
    }
    std::printf("joint calibration (w_a, w_b, w2, zeta m):");
    for (std::size_t j = 0; j < kJointCount; ++j)
      std::printf(" %s=(%.2f, %.2f, %.2f, %.3f)", std::string(kJointNames[j]).c_str(), model.joints.wa[j], model.joints.wb[j], model.joints.w2[j],
                  model.joints.zeta_m[j]);
    std::printf("\n");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "hamon-train-parts: %s\n", e.what());
    return 1;
  }
}
