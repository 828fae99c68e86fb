// hamon-actions: trains eigenJoints + NBNN on MSR Action3D, evaluates it,
// and classifies skeleton files or a stream of them (seed section 6).
//   hamon-actions evaluate --protocol as2             # train + test on a seed protocol
//   hamon-actions classify FILE...                    # train on every sequence, classify files
//   hamon-actions stream FILE... [--events FILE]      # files played as one 15 fps stream
//   hamon-actions train --save model.hej              # train on every sequence, save the model
//   hamon-actions classify --model model.hej FILE...  # classify with a saved model (no training)
// Training takes about a second, so without --model every command trains first.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <fstream>
#include <map>
#include <set>

#include <hamon/action.hpp>

namespace ha = hamon::action;

namespace {

ha::JointSequence read_any(const std::filesystem::path& f) {
  const auto name = f.filename().string();
  auto s = name.find("skeleton3D") != std::string::npos ? ha::read_msr_real3d(f) : ha::read_msr_screen(f);
  if (ha::all_zero(s)) throw hamon::InputError(f.string() + ": all coordinates are zero");
  ha::repair(s, {.min_confidence = -1.f});
  return s;
}

ha::ObjectKind kind_of(const std::string& s) {
  for (int k = 0; k <= int(ha::ObjectKind::other); ++k)
    if (ha::to_string(ha::ObjectKind(k)) == s) return ha::ObjectKind(k);
  throw hamon::InputError("unknown object kind '" + s + "'");
}
ha::ObjectEventType type_of(const std::string& s) {
  for (int k = 0; k <= int(ha::ObjectEventType::moved); ++k)
    if (ha::to_string(ha::ObjectEventType(k)) == s) return ha::ObjectEventType(k);
  throw hamon::InputError("unknown event type '" + s + "'");
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"hamon-actions: eigenJoints + NBNN action recognition on MSR Action3D skeletons (seed section 6)"};
  std::string data = std::string(HAMON_DATA_DIR) + "/msr-action3d";
  bool original = false;
  app.add_option("--data", data, "MSR Action3D folder (training data)")->capture_default_str();
  app.add_flag("--original", original, "the original eigenJoints (no fcn, all joints) instead of hamon's settings");
  app.require_subcommand(1);
  auto* ev = app.add_subcommand("evaluate", "train and test on one of the seed's protocols");
  std::string protocol = "as1";
  ev->add_option("--protocol", protocol, "as1, as2, as3 (cross-subject split files) or loso1..loso10 (leave subject N out)")
      ->capture_default_str();
  auto* cl = app.add_subcommand("classify", "train on every MSR sequence, classify skeleton files");
  std::vector<std::string> files;
  std::vector<int> exclude_subjects;
  cl->add_option("files", files, "*_skeleton3D.txt or *_skeleton.txt files")->required()->check(CLI::ExistingFile);
  cl->add_option("--exclude-subject", exclude_subjects, "leave this subject out of training (repeatable)")->allow_extra_args(false);
  auto* st = app.add_subcommand("stream", "play skeleton files as one 15 fps stream; print detections");
  std::string events_file;
  bool events_at_starts = false;
  double hop_s = 0.5;
  st->add_option("files", files, "skeleton files, played one after the other")->required()->check(CLI::ExistingFile);
  st->add_option("--events", events_file, "object events, one per line: time_s kind type id (e.g. 2.0 cup picked_up 1)");
  st->add_flag("--events-at-starts", events_at_starts, "an 'other moved' event at the start of every file");
  st->add_option("--hop", hop_s, "sliding-window hop in seconds when there are no events");
  st->add_option("--exclude-subject", exclude_subjects, "leave this subject out of training (repeatable)")->allow_extra_args(false);
  auto* tr = app.add_subcommand("train", "train on every MSR sequence (minus --exclude-subject) and save the model");
  std::string save_path, model_path;
  tr->add_option("--save", save_path, "model file to write (versioned binary)")->required();
  tr->add_option("--exclude-subject", exclude_subjects, "leave this subject out of training (repeatable)")->allow_extra_args(false);
  cl->add_option("--model", model_path, "classify with this saved model instead of training")->check(CLI::ExistingFile);
  st->add_option("--model", model_path, "stream with this saved model instead of training")->check(CLI::ExistingFile);
  CLI11_PARSE(app, argc, argv);

  try {
    const auto& names = ha::msr_action_names();
    ha::MsrDataset ds;
    if (model_path.empty()) {
      ds = ha::load_msr_action3d(data);
      for (const auto& s : ds.skipped) std::fprintf(stderr, "skipped %s\n", s.c_str());
    }
    ha::EigenJointsClassifierOptions opt = ha::tuned_msr20_options();
    if (original) {
      opt = {};
      opt.features.fcn = false;
    }
    hamon::TerminalProgressBar bar;
    if (ev->parsed()) {
      std::vector<ha::JointSequence> train, test;
      std::vector<int> classes;
      if (protocol.rfind("as", 0) == 0) {
        const auto dir = std::filesystem::path(data) / "splits";
        const auto tr = ha::read_msr_split(dir / ("t3_" + protocol + "_train.txt"));
        const auto te = ha::read_msr_split(dir / ("t3_" + protocol + "_test.txt"));
        std::set<std::string> trs(tr.begin(), tr.end()), tes(te.begin(), te.end());
        std::set<int> cls;
        for (const auto& n : tr) cls.insert(std::stoi(n.substr(1, 2)) - 1);
        classes.assign(cls.begin(), cls.end());
        for (auto s : ds.sequences) {
          const int c = int(std::find(classes.begin(), classes.end(), s.label) - classes.begin());
          if (c == int(classes.size())) continue;
          s.label = c;
          if (trs.count(s.name)) train.push_back(s);
          if (tes.count(s.name)) test.push_back(s);
        }
      } else if (protocol.rfind("loso", 0) == 0) {
        const int subj = std::stoi(protocol.substr(4));
        for (int c = 0; c < 20; ++c) classes.push_back(c);
        for (const auto& s : ds.sequences) (s.subject == subj ? test : train).push_back(s);
      } else {
        throw hamon::ConfigError("--protocol", "as1, as2, as3 or losoN");
      }
      const auto clf = ha::EigenJointsClassifier<>::fit(train, int(classes.size()), opt, {}, std::ref(bar));
      int ok = 0;
      for (std::size_t i = 0; i < test.size(); ++i) {
        const auto p = clf(test[i]);
        ok += p.label == test[i].label;
        if (p.label != test[i].label)
          std::printf("%s: %s, classified as %s\n", test[i].name.c_str(), names[std::size_t(classes[std::size_t(test[i].label)])].c_str(),
                      names[std::size_t(classes[std::size_t(p.label)])].c_str());
        bar(i + 1, test.size(), "classify");
      }
      std::printf("%s: %d/%zu = %.2f %%\n", protocol.c_str(), ok, test.size(), 100.0 * ok / double(test.size()));
      return 0;
    }
    std::vector<ha::JointSequence> train;
    for (const auto& s : ds.sequences)
      if (std::find(exclude_subjects.begin(), exclude_subjects.end(), s.subject) == exclude_subjects.end()) train.push_back(s);
    const auto clf = model_path.empty() ? ha::EigenJointsClassifier<>::fit(train, 20, opt, {}, std::ref(bar))
                                        : ha::EigenJointsClassifier<>::load(model_path);
    if (clf.classes() != int(names.size()))
      throw hamon::InputError(model_path + ": a model of " + std::to_string(clf.classes()) + " classes, MSR Action3D has 20");
    if (tr->parsed()) {
      clf.save(save_path);
      std::printf("saved %s (%zu training sequences, %d classes, %d views)\n", save_path.c_str(), train.size(),
                  clf.classes(), clf.views());
      return 0;
    }
    if (cl->parsed()) {
      for (const auto& f : files) {
        const auto s = read_any(f);
        const auto p = clf(s);
        std::printf("%s: %s (distance ratio to the runner-up %.3f)%s\n", f.c_str(), names[std::size_t(p.label)].c_str(),
                    p.ratio(), s.label >= 0 ? (p.label == s.label ? " correct" : (" truth " + names[std::size_t(s.label)]).c_str()) : "");
      }
      return 0;
    }
    // stream
    ha::ActionStreamOptions so;
    so.layout = ha::JointLayout::msr20();
    so.class_names = names;
    so.train_fps = 15;
    std::vector<ha::ObjectEvent> events;
    if (!events_file.empty()) {
      std::ifstream in(events_file);
      if (!in) throw hamon::FileError(events_file, "cannot open");
      double t;
      std::string k, ty;
      int id;
      while (in >> t >> k >> ty >> id) events.push_back({t, kind_of(k), type_of(ty), id});
      std::set<std::pair<int, int>> rules;
      for (const auto& e : events) rules.insert({int(e.kind), int(e.type)});
      for (auto [k2, t2] : rules) so.object_rules.push_back({ha::ObjectKind(k2), ha::ObjectEventType(t2), {}, "", false});
    }
    so.sliding_window = events.empty() && !events_at_starts;
    so.hop_s = hop_s;
    if (events_at_starts) so.object_rules.push_back({ha::ObjectKind::other, ha::ObjectEventType::moved, {}, "", false});
    ha::ActionStream stream(clf, so);
    double t = 0;
    std::size_t e = 0;
    auto print = [&](const std::vector<ha::StreamDetection>& ds2) {
      for (const auto& d : ds2)
        std::printf("{\"action\":\"%s\",\"start_s\":%.2f,\"end_s\":%.2f,\"trigger\":\"%s\",\"ratio\":%.3f,\"object_id\":%d}\n",
                    d.action.c_str(), d.start_s, d.end_s, std::string(ha::to_string(d.trigger)).c_str(), d.ratio, d.object_id);
    };
    for (std::size_t i = 0; i < files.size(); ++i) {
      const auto s = read_any(files[i]);
      std::fprintf(stderr, "%.2f s: %s (%s)\n", t, files[i].c_str(), s.label >= 0 ? names[std::size_t(s.label)].c_str() : "?");
      if (events_at_starts) stream.push_event({t, ha::ObjectKind::other, ha::ObjectEventType::moved, int(i)});
      for (Eigen::Index f = 0; f < s.frames(); ++f) {
        while (e < events.size() && events[e].time_s <= t) stream.push_event(events[e++]);
        print(stream.push(s.frame(f), s.confidence.col(f), t));
        t += 1.0 / 15.0;
      }
    }
    print(stream.finish());
    if (stream.dropped()) std::fprintf(stderr, "%zu segments too short or without joints were not classified\n", stream.dropped());
  } catch (const hamon::Error& ex) {
    std::fprintf(stderr, "error: %s\n", ex.what());
    return 1;
  }
}
