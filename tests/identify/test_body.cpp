// Body-based re-identification on simply made people: skeletons of
// different proportions, standing at different places, drawn as flat
// clothing-coloured silhouettes under changing light, with joint noise.
#include <opencv2/imgproc.hpp>

#include "hamon/core/random.hpp"
#include "hamon/identify/anthropometrics.hpp"
#include "hamon/identify/body_colour.hpp"
#include "hamon/identify/body_reidentifier.hpp"
#include "hamon/io/opencv_image.hpp"
#include "test_support.hpp"

using namespace hamon;
using namespace hamon::identify;

namespace {
struct Person {
  float height = 1.75f, shoulders = 0.40f, hips = 0.30f, leg = 0.45f, arm = 0.60f;
  Rgb8 shirt{200, 40, 40}, shirt2{200, 40, 40}, trousers{40, 40, 140};
};

// A frontal skeleton with feet at (x, 0.9 m below the camera, z).
Skeleton skeleton(const Person& p, float x, float z, Rng& rng, float joint_noise) {
  Skeleton s;
  const float foot_y = 0.9f, knee_y = foot_y - p.leg, hip_y = knee_y - p.leg;
  const float head_y = foot_y - p.height, neck_y = head_y + 0.22f, torso_y = 0.5f * (neck_y + hip_y);
  auto set = [&](Joint j, float u, float v) {
    s[j] = Eigen::Vector3f(x + u + float(rng.normal(0, joint_noise)), v + float(rng.normal(0, joint_noise)),
                           z + float(rng.normal(0, joint_noise)));
    s.confidence_of(j) = 1;
  };
  set(Joint::head, 0, head_y);
  set(Joint::neck, 0, neck_y);
  set(Joint::torso, 0, torso_y);
  const float sh = 0.5f * p.shoulders, hp = 0.5f * p.hips, half_arm = 0.5f * p.arm;
  set(Joint::left_shoulder, -sh, neck_y + 0.03f);
  set(Joint::right_shoulder, sh, neck_y + 0.03f);
  set(Joint::left_elbow, -sh - 0.05f, neck_y + 0.03f + half_arm);
  set(Joint::right_elbow, sh + 0.05f, neck_y + 0.03f + half_arm);
  set(Joint::left_hand, -sh - 0.08f, neck_y + 0.03f + 2 * half_arm);
  set(Joint::right_hand, sh + 0.08f, neck_y + 0.03f + 2 * half_arm);
  set(Joint::left_hip, -hp, hip_y);
  set(Joint::right_hip, hp, hip_y);
  set(Joint::left_knee, -hp, knee_y);
  set(Joint::right_knee, hp, knee_y);
  set(Joint::left_foot, -hp, foot_y);
  set(Joint::right_foot, hp, foot_y);
  return s;
}

// Draws the person (true joints) on a textured background; light scales all
// colours; pixel noise added.
void draw(const Person& p, const Skeleton& truth, const Intrinsics& K, float light, Rng& rng, ColorImage& img, Mask& mask) {
  img = ColorImage(K.width, K.height);
  mask = Mask(K.width, K.height);
  cv::Mat m = io::mat_of(img.view()), mk = io::mat_of(mask.view());
  for (int v = 0; v < K.height; ++v)
    for (int u = 0; u < K.width; ++u) img(u, v) = {std::uint8_t(120 + (u * 3) % 40), std::uint8_t(110 + (v * 5) % 30), 100};
  auto pt = [&](Joint j) {
    const Eigen::Vector2f uv = K.project<float>(truth[j]);
    return cv::Point(cvRound(uv.x()), cvRound(uv.y()));
  };
  auto col = [](Rgb8 c) { return cv::Scalar(c.r, c.g, c.b); };
  const int limb = std::max(3, cvRound(K.fx * 0.12 / truth[Joint::torso].z()));
  // Torso in two colour bands (stripes when shirt2 differs).
  const cv::Point ls = pt(Joint::left_shoulder), rs = pt(Joint::right_shoulder), lh = pt(Joint::left_hip), rh = pt(Joint::right_hip);
  const int bands = 6;
  for (int b = 0; b < bands; ++b) {
    auto lerp = [&](cv::Point a, cv::Point c, float t) { return cv::Point(cvRound(a.x + (c.x - a.x) * t), cvRound(a.y + (c.y - a.y) * t)); };
    const float t0 = float(b) / bands, t1 = float(b + 1) / bands;
    std::vector<cv::Point> q{lerp(ls, lh, t0), lerp(rs, rh, t0), lerp(rs, rh, t1), lerp(ls, lh, t1)};
    cv::fillConvexPoly(m, q, col(b % 2 ? p.shirt2 : p.shirt));
    cv::fillConvexPoly(mk, q, cv::Scalar(255));
  }
  auto bone = [&](Joint a, Joint b, Rgb8 c) {
    cv::line(m, pt(a), pt(b), col(c), limb);
    cv::line(mk, pt(a), pt(b), cv::Scalar(255), limb);
  };
  const Rgb8 skin{220, 170, 140};
  bone(Joint::left_hip, Joint::left_knee, p.trousers);
  bone(Joint::right_hip, Joint::right_knee, p.trousers);
  bone(Joint::left_knee, Joint::left_foot, p.trousers);
  bone(Joint::right_knee, Joint::right_foot, p.trousers);
  bone(Joint::left_shoulder, Joint::left_elbow, p.shirt);
  bone(Joint::right_shoulder, Joint::right_elbow, p.shirt);
  bone(Joint::left_elbow, Joint::left_hand, skin);
  bone(Joint::right_elbow, Joint::right_hand, skin);
  cv::circle(m, pt(Joint::head), limb, col(skin), cv::FILLED);
  cv::circle(mk, pt(Joint::head), limb, cv::Scalar(255), cv::FILLED);
  for (auto& px : img.pixels()) {
    auto f = [&](std::uint8_t c) { return std::uint8_t(std::clamp(int(std::lround(c * light + rng.normal(0, 4))), 0, 255)); };
    px = {f(px.r), f(px.g), f(px.b)};
  }
}

std::vector<Person> six_people() {
  std::vector<Person> p(6);
  // Proportions overlap between some people and colours between others,
  // so that neither feature set alone is perfect.
  p[0] = {1.80f, 0.42f, 0.31f, 0.47f, 0.62f, {200, 40, 40}, {200, 40, 40}, {40, 40, 140}};
  p[1] = {1.62f, 0.36f, 0.33f, 0.41f, 0.55f, {200, 40, 40}, {200, 40, 40}, {40, 40, 140}};   // dressed like 0
  p[2] = {1.80f, 0.42f, 0.31f, 0.47f, 0.62f, {40, 150, 60}, {230, 230, 230}, {60, 60, 60}};  // built like 0
  p[3] = {1.70f, 0.39f, 0.30f, 0.44f, 0.58f, {230, 200, 40}, {40, 60, 200}, {120, 80, 40}};
  p[4] = {1.55f, 0.34f, 0.35f, 0.39f, 0.52f, {40, 60, 200}, {40, 60, 200}, {150, 140, 120}};
  p[5] = {1.90f, 0.46f, 0.33f, 0.50f, 0.66f, {150, 50, 160}, {150, 50, 160}, {30, 30, 30}};
  return p;
}

BodySignature observe(const Person& p, float x, float z, float light, Rng& rng, float joint_noise, const Intrinsics& K) {
  Rng exact(1);
  const Skeleton truth = skeleton(p, x, z, exact, 0);
  const Skeleton measured = skeleton(p, x, z, rng, joint_noise);
  ColorImage img;
  Mask mask;
  draw(p, truth, K, light, rng, img, mask);
  return {anthropometrics(measured), body_colour(img.view(), mask.view(), measured, K)};
}
}  // namespace

TEST_CASE("anthropometrics measure a known skeleton") {
  Rng rng(1);
  const Person p;
  const auto a = anthropometrics(skeleton(p, 0.2f, 3.0f, rng, 0));
  REQUIRE(a);
  CHECK(a->shoulder_width_m == doctest::Approx(0.40f));
  CHECK(a->hip_width_m == doctest::Approx(0.30f));
  CHECK(a->upper_leg_m == doctest::Approx(0.45f));
  CHECK(a->arm_m == doctest::Approx(2 * std::hypot(0.05f, 0.30f)).epsilon(0.05));
  // knee to head: 1.75 - 0.45 vertically, 0.15 sideways
  CHECK(a->body_height_m == doctest::Approx(std::hypot(1.30f, 0.15f)));
  CHECK(a->leg_torso_ratio == doctest::Approx(0.45f / (1.75f - 0.9f - 0.22f)).epsilon(0.01));
  Skeleton s = skeleton(p, 0, 3, rng, 0);
  s.confidence_of(Joint::neck) = 0;
  CHECK_FALSE(anthropometrics(s));
  s = skeleton(p, 0, 3, rng, 0);
  s.confidence_of(Joint::left_knee) = 0;  // one knee is enough
  REQUIRE(anthropometrics(s));
  CHECK(anthropometrics(s)->upper_leg_m == doctest::Approx(0.45f));
}

TEST_CASE("body_colour finds shirt and trouser colours, and survives light changes") {
  const auto K = Intrinsics::kinect_vga();
  Rng rng(2);
  const Person p = six_people()[3];  // yellow/blue stripes, brown trousers
  for (float light : {0.6f, 1.0f, 1.1f}) {
    const auto s = observe(p, 0.1f, 3.0f, light, rng, 0.01f, K);
    REQUIRE(s.colour);
    const auto& c = *s.colour;
    auto hue_dist = [](float a, float b) { return std::min(std::abs(a - b), 360 - std::abs(a - b)); };
    const float yellow = 52, blue = 231, brown = 30;
    const bool a = hue_dist(c.torso[0].hue_deg, yellow) < 10 && hue_dist(c.torso[1].hue_deg, blue) < 10;
    const bool b = hue_dist(c.torso[1].hue_deg, yellow) < 10 && hue_dist(c.torso[0].hue_deg, blue) < 10;
    CHECK((a || b));
    CHECK(hue_dist(c.legs.hue_deg, brown) < 10);
    CHECK(c.legs.saturation == doctest::Approx(0.67f).epsilon(0.1));
  }
  // No usable joints: no feature.
  ColorImage img(640, 480);
  Skeleton none;
  CHECK_FALSE(body_colour(img.view(), MaskView{}, none, K));
}

TEST_CASE("SVM re-identification of six people from one frame each") {
  const auto K = Intrinsics::kinect_vga();
  const auto people = six_people();
  const int frames = 10;  // per person; fewer make the 92.66 % bar a coin toss
  double acc[3] = {0, 0, 0};
  const BodyFeatures modes[3] = {BodyFeatures::anthropometrics, BodyFeatures::colour, BodyFeatures::both};
  for (int m = 0; m < 3; ++m) {
    BodyReidentifierOptions o;
    o.features = modes[m];
    BodyReidentifier reid(o);
    Rng rng(10);
    for (std::size_t i = 0; i < people.size(); ++i) {
      const auto s = observe(people[i], 0.0f, 3.0f, 1.0f, rng, 0.015f, K);
      CHECK(reid.enrol("p" + std::to_string(i), s) == int(i));
      if (i == 0) CHECK(reid(s).person == 0);  // a single person scores by distance
    }
    int ok = 0, n = 0;
    for (int f = 0; f < frames; ++f)
      for (std::size_t i = 0; i < people.size(); ++i) {
        const float x = float(rng.uniform(-0.6, 0.6)), z = float(rng.uniform(2.4, 3.8)), light = float(rng.uniform(0.6, 1.2));
        const auto match = reid(observe(people[i], x, z, light, rng, 0.015f, K));
        ++n;
        ok += match.person == int(i);
        CHECK(match.scores.size() == people.size());
      }
    acc[m] = 100.0 * ok / n;
  }
  MESSAGE("accuracy anthropometrics " << acc[0] << " %, colour " << acc[1] << " %, both " << acc[2] << " %");
  CHECK(acc[0] > 50);   // people 0 and 2 share a body
  CHECK(acc[1] > 50);   // people 0 and 1 share clothes
  CHECK(acc[2] > 92.66);  // seed Table 14, both
  CHECK(acc[2] >= std::max(acc[0], acc[1]));
}

TEST_CASE("BodyReidentifier: retraining on enrolment, unknown person, bad input") {
  BodyReidentifierOptions o;
  o.features = BodyFeatures::anthropometrics;
  o.min_score = 0.0f;
  BodyReidentifier reid(o);
  Rng rng(3);
  auto sig = [&](float height) {
    Person p;
    p.height = height;
    return BodySignature{anthropometrics(skeleton(p, 0, 3, rng, 0.005f)), std::nullopt};
  };
  CHECK(reid(sig(1.7f)).person == -1);  // nobody enrolled
  reid.enrol("short", sig(1.50f));
  reid.enrol("tall", sig(1.95f));
  CHECK(reid(sig(1.52f)).person == 0);
  CHECK(reid(sig(1.93f)).person == 1);
  reid.enrol("middle", sig(1.72f));  // retrained: three one-vs-rest SVMs
  CHECK(reid(sig(1.72f)).person == 2);
  CHECK(reid(sig(1.72f)).score > 0);
  CHECK(reid.size() == 3);
  BodySignature nothing;
  CHECK_THROWS_AS(reid.enrol("x", nothing), InputError);
  CHECK(reid(nothing).person == -1);
  o.augment = -1;
  CHECK_THROWS_AS(BodyReidentifier{o}, ConfigError);
}
