// The identification loop of seed 4.4 on rendered people: body/colour
// first, the face on failure, body models learnt from the face, alerts for
// strangers, expiry of the temporary database; and with the real face
// pipeline on ORL faces when the models and the data are there.
#include <filesystem>
#include <hamon/io/image_file.hpp>
#include <hamon/pipeline/identification_loop.hpp>

#include "../identify/identify_test_support.hpp"
#include "pipeline_scene.hpp"
#include "test_support.hpp"

using namespace hamon;
using namespace hamon::pipeline;
namespace mo = hamon::body::motions;

namespace {

struct Person {
  std::string name;
  test::Actor actor;
  render::Outfit outfit;
};

render::Outfit outfit(Rgb8 top, Rgb8 bottom) {
  render::Outfit o;
  o.top = o.sleeve = top;
  o.bottom = bottom;
  return o;
}

// One rendered frame of `p` (owned, so that views into it stay valid).
struct Shot {
  render::SyntheticFrame frame;
  Skeleton skeleton;
  PersonView view(double t) const {
    PersonView v;
    v.color = frame.color.view();
    v.silhouette = frame.mask.view();
    v.skeleton = skeleton;
    v.intrinsics = frame.intrinsics;
    v.timestamp_s = t;
    return v;
  }
};

Shot shoot_once(const Person& p, int variant, Rng& rng) {
  const auto& mb = p.actor.mb;
  // variant 0: the enrolment-like view (standing, facing the robot, normal light)
  body::Motion m = mo::stand(mb, 6);
  double x = 2.9, y = 0.0, yaw = M_PI / 2, gain = 1.0, t = 1.0;
  if (variant > 0) {
    const int k = variant % 4;
    m = k == 0 ? mo::walk(mb, 6, 0.9) : k == 1 ? mo::wave(mb, 4) : k == 2 ? mo::turn_around(mb, 3) : mo::drink(mb, 5);
    t = rng.uniform(0.3, m.duration - 0.3);
    x = rng.uniform(2.7, 4.0);
    y = rng.uniform(-0.25, 0.25) * x;
    yaw = M_PI / 2 + rng.uniform(-1.8, 1.8);
    gain = rng.uniform(0.6, 1.25);
  }
  render::PersonSpec spec;
  spec.motion = test::as_render(p.actor, body::placed(m, x, y, yaw));
  spec.outfit = p.outfit;
  auto so = test::robot_view(1, 30, rng(), 0.12);
  so.start_time_s = t;
  so.render.lighting.gain = float(gain);
  Shot s{render::SyntheticSequence(spec, so).frame(0), {}};
  s.skeleton = s.frame.joints_cam;
  for (std::size_t j = 0; j < kJointCount; ++j)
    for (int c = 0; c < 3; ++c) s.skeleton[Joint(j)][c] += float(rng.normal(0, 0.01));  // a tracker's joint noise
  return s;
}

// A view in which the person is wholly seen (a tracker gives no skeleton otherwise).
Shot shoot(const Person& p, int variant, Rng& rng) {
  for (int tries = 0;; ++tries) {
    Shot s = shoot_once(p, variant, rng);
    bool inside = true;
    for (std::size_t j = 0; j < kJointCount; ++j) {
      const Eigen::Vector2f uv = s.frame.intrinsics.project<float>(s.frame.joints_cam[Joint(j)]);
      inside = inside && uv.x() >= 2 && uv.y() >= 2 && uv.x() < s.frame.intrinsics.width - 2 && uv.y() < s.frame.intrinsics.height - 2;
    }
    if (inside || tries >= 20) return s;
  }
}

// The face identifier's answers are scripted by the test (the real one is
// exercised on ORL below): it records how often it is asked.
struct ScriptedFaces {
  struct State {
    FaceAnswer next;
    int calls = 0, new_tracks = 0;
  };
  std::shared_ptr<State> state = std::make_shared<State>();
  FaceAnswer operator()(ImageView<const Rgb8>) {
    ++state->calls;
    return state->next;
  }
  void new_track() { ++state->new_tracks; }
};

FaceAnswer known(std::string n) { return {FaceAnswer::Kind::known, std::move(n), 0.3f}; }
FaceAnswer stranger() { return {FaceAnswer::Kind::unknown, "", 0.8f}; }
FaceAnswer no_face() { return {}; }

// As ActivityMonitor's: no face camera, so a body no model accepts alerts.
IdentificationLoopOptions no_face_options() {
  IdentificationLoopOptions o;
  o.alert_without_face = true;
  return o;
}

std::vector<Person> cast() {
  return {{"anna", test::make_actor(0.93, 0.0), outfit({190, 40, 45}, {52, 70, 110})},
          {"chloe", test::make_actor(0.95, 0.02), outfit({40, 120, 60}, {35, 35, 38})},
          {"frank", test::make_actor(1.05, 0.14), outfit({200, 200, 195}, {35, 35, 38})}};
}

}  // namespace

TEST_CASE("identification loop: body first, face on failure, body models learnt from the face, strangers alert") {
  const auto people = cast();
  const Person &anna = people[0], &chloe = people[1], &frank = people[2];
  ScriptedFaces faces;
  auto& st = *faces.state;
  IdentificationLoopOptions opt;
  opt.body_model_lifetime_s = 600;
  IdentificationLoop<ScriptedFaces> loop(faces, opt);
  Rng rng(11);
  double t = 0;

  // Nobody has a body model: the face decides and Anna's model is created.
  st.next = known("anna");
  auto out = loop(shoot(anna, 0, rng).view(t += 1));
  CHECK(out.status == IdentificationStatus::by_face);
  CHECK(out.name == "anna");
  CHECK(out.body_model_created);
  CHECK(st.calls == 1);
  CHECK(loop.body_models() == std::vector<std::string>{"anna"});

  // Anna from other sides, in other light, moving: the body model names her, the face is not asked.
  st.next = no_face();
  int by_body = 0;
  for (int i = 1; i <= 6; ++i) {
    out = loop(shoot(anna, i, rng).view(t += 1));
    by_body += out.status == IdentificationStatus::by_body && out.name == "anna";
    CHECK(out.status != IdentificationStatus::unknown_person);
  }
  CHECK(by_body >= 5);
  CHECK(st.calls == 1 + (6 - by_body));

  // Chloe, built like Anna but dressed differently: the body fails, the face names her.
  loop.new_track();
  CHECK(st.new_tracks == 1);
  st.next = known("chloe");
  out = loop(shoot(chloe, 0, rng).view(t += 1));
  CHECK(out.status == IdentificationStatus::by_face);
  CHECK(out.body.person == -1);
  CHECK(out.body_model_created);
  st.next = no_face();
  int chloe_ok = 0, anna_ok = 0;
  for (int i = 1; i <= 6; ++i) {
    out = loop(shoot(chloe, i, rng).view(t += 1));
    chloe_ok += out.status == IdentificationStatus::by_body && out.name == "chloe";
    if (out.name != "chloe") MESSAGE("chloe seen as " << std::string(to_string(out.status)) << " '" << out.name << "' score " << out.body.score << " rms " << out.body_rms);
    out = loop(shoot(anna, i + 10, rng).view(t += 1));
    anna_ok += out.status == IdentificationStatus::by_body && out.name == "anna";
    if (out.name != "anna") MESSAGE("anna seen as " << std::string(to_string(out.status)) << " '" << out.name << "' score " << out.body.score << " rms " << out.body_rms);
  }
  CHECK(chloe_ok >= 4);
  CHECK(anna_ok >= 4);

  // A stranger: the body matches nobody; the face says unknown: alert. No model is learnt.
  loop.new_track();
  int alerts = 0, undetermined = 0, wrongly_known = 0;
  for (int i = 0; i < 6; ++i) {
    st.next = i % 2 ? stranger() : no_face();
    out = loop(shoot(frank, i, rng).view(t += 1));
    alerts += out.alert();
    undetermined += out.status == IdentificationStatus::undetermined;
    wrongly_known += out.identified();
    if (out.identified()) MESSAGE("frank seen as " << out.name << " score " << out.body.score << " rms " << out.body_rms);
    CHECK_FALSE(out.body_model_created);
  }
  CHECK(wrongly_known == 0);
  CHECK(alerts == 3);
  CHECK(undetermined == 3);
  CHECK(loop.body_models().size() == 2);

  // Anna changed clothes: the body fails, the face names her and renews her model.
  Person anna2 = anna;
  anna2.outfit = outfit({60, 80, 170}, {170, 150, 115});
  loop.new_track();
  st.next = known("anna");
  out = loop(shoot(anna2, 0, rng).view(t += 1));
  CHECK(out.status == IdentificationStatus::by_face);
  CHECK(out.body_model_renewed);
  st.next = no_face();
  int renewed_ok = 0;
  for (int i = 1; i <= 4; ++i) renewed_ok += loop(shoot(anna2, i, rng).view(t += 1)).name == "anna";
  CHECK(renewed_ok >= 3);

  // The temporary database expires: after the lifetime the face is asked again.
  const int calls = st.calls;
  out = loop(shoot(chloe, 3, rng).view(t + 601));
  CHECK(out.expired_models == 2);
  CHECK(out.status == IdentificationStatus::undetermined);
  CHECK(st.calls == calls + 1);
  CHECK(loop.body_models().empty());
}

// What the forest estimates for a person in profile (eval-pipeline's false
// alerts): the far shoulder and hip pulled onto the near ones, so the
// shoulders look about 33 cm and the hips about 15 cm narrower.
namespace {
PersonView in_profile(PersonView v) {
  const auto pull = [&](Joint l, Joint r, float by_m) {
    const Eigen::Vector3f d = (v.skeleton[r] - v.skeleton[l]).normalized();
    v.skeleton[l] += 0.5f * by_m * d;
    v.skeleton[r] -= 0.5f * by_m * d;
  };
  pull(Joint::left_shoulder, Joint::right_shoulder, 0.33f);
  pull(Joint::left_hip, Joint::right_hip, 0.15f);
  return v;
}
}  // namespace

TEST_CASE("identification loop: in profile only the colour can raise the alert, and no model is learnt from a profile") {
  const auto people = cast();
  const Person &anna = people[0], &frank = people[2];
  ScriptedFaces faces;
  auto& st = *faces.state;
  IdentificationLoop<ScriptedFaces> loop(faces, no_face_options());
  Rng rng(5);
  const Shot a = shoot(anna, 0, rng), f = shoot(frank, 0, rng);
  // The face names Anna, but a profile view does not become her body model.
  st.next = known("anna");
  PersonView v = a.view(1.0);
  v.orientation_deg = 95.f;
  auto out = loop(v);
  CHECK(out.status == IdentificationStatus::by_face);
  CHECK(out.side_view);
  CHECK(out.orientation_deg == 95.f);
  CHECK_FALSE(out.body_model_created);
  CHECK(loop.body_models().empty());
  v.orientation_deg = -10.f;
  out = loop(v);
  CHECK_FALSE(out.side_view);
  CHECK(out.body_model_created);
  // Anna's true measurements name her at every orientation, in profile too.
  st.next = no_face();
  for (const std::optional<float> o : {std::optional<float>(0.f), std::optional<float>(90.f), std::optional<float>(-60.f),
                                       std::optional<float>(125.f), std::optional<float>(),
                                       std::optional<float>(std::numeric_limits<float>::quiet_NaN())}) {
    v = a.view(2.0);
    v.orientation_deg = o;
    out = loop(v);
    CHECK(out.status == IdentificationStatus::by_body);
    CHECK(out.name == "anna");
  }
  // Her collapsed profile skeleton matches nobody. Claimed to be a frontal
  // view it raises the alert; in profile (either side, within 40 degrees of
  // it) the measurements are no evidence and the colour is hers: undetermined.
  for (const std::optional<float> o : {std::optional<float>(0.f), std::optional<float>(-30.f), std::optional<float>(135.f),
                                       std::optional<float>()}) {
    v = in_profile(a.view(3.0));
    v.orientation_deg = o;
    out = loop(v);
    CHECK_FALSE(out.side_view);
    CHECK(out.alert());
  }
  for (const float o : {90.f, -90.f, 55.f, -125.f}) {
    v = in_profile(a.view(3.0));
    v.orientation_deg = o;
    out = loop(v);
    CHECK(out.side_view);
    CHECK(out.status == IdentificationStatus::undetermined);
    CHECK(out.colour_rms < no_face_options().side_view_colour_max_rms);
  }
  // Frank, dressed otherwise, raises the alert in profile too: by his colour.
  v = in_profile(f.view(3.0));
  v.orientation_deg = 90.f;
  out = loop(v);
  CHECK(out.side_view);
  CHECK(out.alert());
  const float frank_rms = out.colour_rms;
  CHECK(frank_rms > no_face_options().side_view_colour_max_rms);
  // The profile colour gate decides: just above Frank's distance he is no evidence, just below it he alerts.
  for (const float gate : {frank_rms + 0.5f, frank_rms - 0.5f}) {
    IdentificationLoopOptions g = no_face_options();
    g.side_view_colour_max_rms = gate;
    IdentificationLoop<ScriptedFaces> gated(faces, g);
    gated.enrol_body("anna", loop(a.view(4.0)).signature, 4.0);
    const auto r = gated(v);
    CHECK(r.side_view);
    CHECK(r.colour_rms == doctest::Approx(frank_rms));
    CHECK(r.status == (gate > frank_rms ? IdentificationStatus::undetermined : IdentificationStatus::unknown_person));
  }
  {
    IdentificationLoopOptions bad = no_face_options();
    bad.side_view_colour_max_rms = 0;
    CHECK_THROWS_AS(IdentificationLoop<ScriptedFaces>(faces, bad), ConfigError);
  }
  // Off: profile views are judged like any other.
  IdentificationLoopOptions off = no_face_options();
  off.side_view_deg = 0;
  IdentificationLoop<ScriptedFaces> all(faces, off);
  all.enrol_body("anna", loop(a.view(4.0)).signature, 4.0);
  v = in_profile(a.view(5.0));
  v.orientation_deg = 90.f;
  out = all(v);
  CHECK_FALSE(out.side_view);
  CHECK(out.alert());
  off.side_view_deg = 95;
  CHECK_THROWS_AS(IdentificationLoop<ScriptedFaces>(faces, off), ConfigError);
  off.side_view_deg = -1;
  CHECK_THROWS_AS(IdentificationLoop<ScriptedFaces>(faces, off), ConfigError);
}

TEST_CASE("identification loop: bad input gives a status") {
  ScriptedFaces faces;
  IdentificationLoop<ScriptedFaces> loop(faces);
  PersonView v;  // no image at all
  auto out = loop(v);
  CHECK(out.status == IdentificationStatus::bad_input);
  CHECK_FALSE(out.message.empty());
  CHECK(faces.state->calls == 0);
  // No skeleton: the body cannot be used, the face can; no body model without features.
  Rng rng(3);
  const auto people = cast();
  const Shot s = shoot(people[0], 0, rng);
  v = s.view(1.0);
  v.skeleton = Skeleton{};
  faces.state->next = known("anna");
  out = loop(v);
  CHECK(out.status == IdentificationStatus::by_face);
  CHECK_FALSE(out.body_model_created);
  CHECK_FALSE(out.signature.anthropometrics);
  v = s.view(std::numeric_limits<double>::quiet_NaN());
  CHECK(loop(v).status == IdentificationStatus::bad_input);
  IdentificationLoopOptions o;
  o.body_model_lifetime_s = 0;
  CHECK_THROWS_AS(IdentificationLoop<ScriptedFaces>(faces, o), ConfigError);
}

TEST_CASE("identification loop with the face pipeline on ORL faces") {
  HAMON_REQUIRE_DATA(orl, "faces/orl");
  HAMON_REQUIRE_FACE_MODELS(models);
  identify::FaceEncoderOptions eo;
  eo.whole_image_fallback = true;  // ORL's tight crops defeat the cascades
  const identify::FaceEncoder encoder(models, eo);
  auto face = [&](int subject, int image) {
    return io::read_color(orl / ("s" + std::to_string(subject)) / (std::to_string(image) + ".pgm"));
  };
  // ORL subjects 1 and 2 are Anna's and Chloe's faces; subject 3 is a stranger's.
  identify::FaceDatabase db;
  for (int i = 1; i <= 3; ++i) {
    db.enrol("anna", encoder(face(1, i).view()).embedding);
    db.enrol("chloe", encoder(face(2, i).view()).embedding);
  }
  FaceIdentifierOptions fo;
  fo.fusion.match_threshold = db.calibrate_threshold().threshold;
  fo.fusion.memory_boost = 0.5f * fo.fusion.match_threshold * 0.1f;
  IdentificationLoop<FaceIdentifier<>> loop(FaceIdentifier<>(encoder, db, fo));
  const auto people = cast();
  Rng rng(21);
  double t = 0;
  auto see = [&](const Person& p, int variant, const ColorImage& f) {
    const Shot s = shoot(p, variant, rng);
    PersonView v = s.view(t += 1);
    v.face = f.view();
    return loop(v);
  };
  auto out = see(people[0], 0, face(1, 6));
  CHECK(out.status == IdentificationStatus::by_face);
  CHECK(out.name == "anna");
  CHECK(out.body_model_created);
  out = see(people[0], 2, face(1, 7));
  CHECK(out.status == IdentificationStatus::by_body);
  CHECK(out.name == "anna");
  loop.new_track();
  out = see(people[1], 0, face(2, 6));
  CHECK(out.status == IdentificationStatus::by_face);
  CHECK(out.name == "chloe");
  loop.new_track();
  std::vector<IdentificationStatus> stranger;
  for (int i = 1; i <= 3; ++i) stranger.push_back(see(people[2], i, face(3, i)).status);
  CHECK(stranger[0] == IdentificationStatus::undetermined);  // one face frame does not raise an alarm
  CHECK(stranger[1] == IdentificationStatus::undetermined);
  CHECK(stranger[2] == IdentificationStatus::unknown_person);
  // An empty face image is "no face", not an error.
  ColorImage none;
  out = see(people[2], 5, none);
  CHECK(out.status != IdentificationStatus::by_body);
  CHECK_THROWS_AS(FaceIdentifier<>(encoder, identify::FaceDatabase{}), ConfigError);
}
