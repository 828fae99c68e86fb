#include <hamon/body.hpp>
#include <hamon/body/makehuman.hpp>

#include <fstream>

#include "test_support.hpp"

using namespace hamon;
using namespace hamon::body;

namespace {
const Human10& coarse_human() {
  static const Human10 h(Human10Options{0.02f});  // coarse: motions need only the skeleton
  return h;
}
const BodyRig<Human10>& rig() {
  static const BodyRig<Human10> r(coarse_human());
  return r;
}
MotionBody mbody() { return MotionBody::of(rig()); }

Eigen::Vector3d J(const MotionBody& mb, const HumanPose& p, Joint j) { return mb.joints(p)[index(j)]; }

double lowest_contact(const MotionBody& mb, const HumanPose& p) {
  const auto j = mb.joints(p);
  double low = 1e9;
  for (std::size_t i = 0; i < kJointCount; ++i) {
    const bool foot = i == index(Joint::left_foot) || i == index(Joint::right_foot);
    low = std::min(low, j[i].z() - p.scale * (foot ? mb.ankle_height : kContactRadius[i]));
  }
  return low;
}

// Properties every motion must have over its whole duration.
void check_motion(const MotionBody& mb, const Motion& m, const char* name, double limit_tol = 0.1) {
  INFO(name);
  const auto limits = Human10Layout::human_limits();
  int outside = 0, n = 0;
  for (double t = 0; t <= m.duration + 1e-9; t += m.duration / 40, ++n) {
    const HumanPose p = m(t);
    for (const auto& q : p.rotations) REQUIRE(std::abs(q.norm() - 1) < 1e-9);
    REQUIRE(p.translation.allFinite());
    CHECK(std::abs(lowest_contact(mb, p)) < 1e-6);  // on the floor, not in it
    outside += !limits.contains(p, limit_tol);
  }
  CHECK_MESSAGE(outside == 0, name << ": " << outside << " of " << n << " samples outside the joint limits");
  // continuity: no jumps between close samples
  for (double t = 0; t + 0.01 <= m.duration; t += m.duration / 25) {
    const auto a = mb.joints(m(t)), b = mb.joints(m(t + 0.01));
    for (std::size_t j = 0; j < kJointCount; ++j) CHECK((a[j] - b[j]).norm() < 0.1);
  }
}
}  // namespace

TEST_CASE("motions: every procedural motion stays on the floor, in the limits and continuous") {
  const auto mb = mbody();
  check_motion(mb, motions::stand(mb), "stand");
  check_motion(mb, motions::walk(mb), "walk");
  check_motion(mb, motions::turn_around(mb), "turn_around");
  check_motion(mb, motions::sit_down(mb), "sit_down");
  check_motion(mb, motions::stand_up(mb), "stand_up");
  check_motion(mb, motions::sit_idle(mb), "sit_idle");
  check_motion(mb, motions::wave(mb), "wave");
  check_motion(mb, motions::wave(mb, 4, true), "wave seated");
  check_motion(mb, motions::drink(mb), "drink");
  check_motion(mb, motions::drink(mb, 5, true), "drink seated");
  check_motion(mb, motions::reach_forward(mb), "reach_forward");
  check_motion(mb, motions::bend(mb), "bend");
  check_motion(mb, motions::fall_and_lie(mb), "fall");
  check_motion(mb, motions::fall_and_lie(mb, 5, true), "fall backwards");
  check_motion(mb, motions::leg_crossing(mb), "leg_crossing");
}

TEST_CASE("motions: each one does what its name says") {
  const auto mb = mbody();
  const HumanPose stand = motions::stand(mb)(0);
  const double head0 = J(mb, stand, Joint::head).z();
  CHECK(head0 > 1.5);
  // walk: moves forward at the speed, legs alternate
  const Motion w = motions::walk(mb, 4, 1.2);
  CHECK(w(4).translation.y() - w(0).translation.y() == doctest::Approx(4.8).epsilon(0.01));
  double max_sep = 0, min_sep = 1;
  for (double t = 0; t < 2; t += 0.05) {
    const double d = J(mb, w(t), Joint::left_foot).y() - J(mb, w(t), Joint::right_foot).y();
    max_sep = std::max(max_sep, d), min_sep = std::min(min_sep, d);
  }
  CHECK(max_sep > 0.3);
  CHECK(min_sep < -0.3);
  // turn around: heading changes by pi
  const Motion tr = motions::turn_around(mb);
  CHECK(std::abs(std::remainder(heading(tr(tr.duration)) - heading(tr(0)) - M_PI, 2 * M_PI)) < 1e-6);
  // sit down: hips drop to the seat, feet stay, knees forward
  const Motion sd = motions::sit_down(mb);
  const HumanPose seated = sd(sd.duration);
  const double seat = motions::seat_height(mb);
  CHECK(seat > 0.35);
  CHECK(seat < 0.55);
  CHECK(J(mb, seated, Joint::left_hip).z() == doctest::Approx(seat + 0.09).epsilon(1e-6));
  CHECK((J(mb, seated, Joint::left_foot) - J(mb, sd(0), Joint::left_foot)).norm() < 0.05);
  CHECK(J(mb, seated, Joint::left_knee).y() - J(mb, seated, Joint::left_hip).y() > 0.35);
  const Motion su = motions::stand_up(mb);
  CHECK(J(mb, su(su.duration), Joint::head).z() == doctest::Approx(head0).epsilon(0.01));
  // wave: right hand above the head in the middle
  const Motion wv = motions::wave(mb);
  CHECK(J(mb, wv(2), Joint::right_hand).z() > J(mb, wv(2), Joint::head).z());
  CHECK(J(mb, wv(0), Joint::right_hand).z() < 1.0);
  // drink: hand at the mouth in the middle, both standing and seated
  for (bool sitting : {false, true}) {
    const Motion dr = motions::drink(mb, 5, sitting);
    const HumanPose p = dr(2.5);
    const double hand_head = (J(mb, p, Joint::right_hand) - J(mb, p, Joint::head)).norm();
    CHECK(hand_head < 0.16);
    CHECK(J(mb, dr(0), Joint::right_hand).z() < J(mb, dr(0), Joint::torso).z());
  }
  // reach forward: the hand goes far in front of the shoulder at the given height
  const Motion rf = motions::reach_forward(mb, 4, 1.1);
  const HumanPose pr = rf(2);
  CHECK(J(mb, pr, Joint::right_hand).y() - J(mb, pr, Joint::right_shoulder).y() > 0.45);
  CHECK(J(mb, pr, Joint::right_hand).z() == doctest::Approx(1.1).epsilon(0.05));
  // bend: the head comes down a lot
  const Motion bd = motions::bend(mb);
  CHECK(head0 - J(mb, bd(2), Joint::head).z() > 0.4);
  // fall: lying on the floor at the end, far from where the feet were
  for (bool back : {false, true}) {
    const Motion fl = motions::fall_and_lie(mb, 5, back);
    const HumanPose lie = fl(fl.duration);
    CHECK(J(mb, lie, Joint::head).z() < 0.25);
    CHECK(J(mb, lie, Joint::torso).z() < 0.25);
    const double dy = J(mb, lie, Joint::head).y() - J(mb, fl(0), Joint::head).y();
    CHECK((back ? -dy : dy) > 1.2);
    CHECK(J(mb, fl(0.2), Joint::head).z() == doctest::Approx(head0).epsilon(0.02));
  }
  // leg crossing: the left knee crosses over to the right of the left hip, above the right knee
  const Motion lc = motions::leg_crossing(mb);
  const HumanPose pc = lc(lc.duration);
  CHECK(J(mb, pc, Joint::left_knee).x() > J(mb, pc, Joint::left_hip).x() + 0.1);
  CHECK((pc.translation - lc(0).translation).norm() < 0.01);  // still on the seat
  CHECK(J(mb, pc, Joint::left_knee).z() > J(mb, pc, Joint::right_knee).z() + 0.05);
  CHECK_THROWS_AS(motions::walk(mb, 1, -1), ConfigError);
}

TEST_CASE("motions: a scripted scene - walk in, turn, sit, drink - is continuous") {
  const auto mb = mbody();
  MotionSequence seq;
  seq.then(motions::walk(mb, 3)).then(motions::turn_around(mb)).then(motions::sit_down(mb)).then(motions::drink(mb, 5, true));
  CHECK(seq.duration() == doctest::Approx(3 + 2 + 2.5 + 5));
  double worst = 0;
  for (double t = 0; t + 0.02 < seq.duration(); t += 0.02) {
    const auto a = mb.joints(seq(t)), b = mb.joints(seq(t + 0.02));
    for (std::size_t j = 0; j < kJointCount; ++j) worst = std::max(worst, (a[j] - b[j]).norm());
  }
  MESSAGE("largest joint step in 20 ms: " << worst);
  CHECK(worst < 0.1);
  // after walking 3 m along +y and turning, the person sits facing -y
  const HumanPose end = seq(seq.duration());
  CHECK(end.translation.y() > 2.8);
  // (the walk ends with its torso counter-rotated by ~0.07 rad, the sequence keeps it)
  CHECK(std::abs(std::remainder(heading(end) - M_PI, 2 * M_PI)) < 0.1);
  // placement on the floor
  const Motion m = placed(motions::stand(mb), 2, 1, M_PI / 2);
  CHECK(m(0).translation.head<2>().isApprox(Eigen::Vector2d(2, 1), 0.05));
  CHECK(heading(m(0)) == doctest::Approx(M_PI / 2).epsilon(0.01));
  // a seq as a Motion poses the body
  const PosedBody b = pose_body(rig(), seq.motion()(4.0));
  CHECK(b.mesh.vertex_count() == coarse_human().skin().vertex_count());
}

TEST_CASE("BVH: reads the CMU walk and retargets it to Human10") {
  HAMON_REQUIRE_DATA(dir, "mocap");
  const Bvh bvh = read_bvh(dir / "cmu_02_01_walk.bvh");
  CHECK(bvh.frame_count() == 343);
  CHECK(bvh.frame_time == doctest::Approx(1.0 / 120).epsilon(1e-3));
  CHECK(bvh.find("LeftUpLeg") >= 0);
  CHECK(bvh.channel_count == int(bvh.frames.cols()));
  const auto mb = mbody();
  const Motion m = retarget_bvh(bvh, mb);
  CHECK(m.duration == doctest::Approx(342.0 / 120).epsilon(1e-3));
  // the person walks: the root covers distance, feet touch the floor
  const double dist = (m(m.duration).translation - m(0).translation).head<2>().norm();
  MESSAGE("CMU walk: root travels " << dist << " m in " << m.duration << " s");
  CHECK(dist > 1.5);
  double min_foot = 1e9;
  for (int fr = 0; fr < bvh.frame_count(); fr += 3) {
    const HumanPose p = m(fr * bvh.frame_time);
    min_foot = std::min({min_foot, J(mb, p, Joint::left_foot).z(), J(mb, p, Joint::right_foot).z()});
    CHECK(J(mb, p, Joint::head).z() > 1.4);
  }
  CHECK(min_foot == doctest::Approx(mb.ankle_height).epsilon(1e-6));
  // retargeted bone directions equal the capture's (converted: y up -> z up)
  const int f = 100;
  const auto P = bvh.positions(f);
  const HumanPose p = m(f * bvh.frame_time);
  auto bdir = [&](const char* a, const char* b) {
    const Eigen::Vector3d d = P[std::size_t(bvh.find(b))] - P[std::size_t(bvh.find(a))];
    return Eigen::Vector3d(d.x(), -d.z(), d.y()).normalized();  // CMU: x right? checked by the hips below
  };
  auto hdir = [&](Joint a, Joint b) { return (J(mb, p, b) - J(mb, p, a)).normalized(); };
  // the CMU rest pose has the right hip at -x, so the detected conversion flips x and y;
  // compare in a frame-independent way: angles between bones
  auto angle = [](const Eigen::Vector3d& a, const Eigen::Vector3d& b) { return std::acos(std::clamp(a.dot(b), -1.0, 1.0)); };
  CHECK(angle(bdir("LeftUpLeg", "LeftLeg"), bdir("LeftLeg", "LeftFoot")) ==
        doctest::Approx(angle(hdir(Joint::left_hip, Joint::left_knee), hdir(Joint::left_knee, Joint::left_foot))).epsilon(0.02));
  CHECK(angle(bdir("LeftUpLeg", "LeftLeg"), bdir("RightUpLeg", "RightLeg")) ==
        doctest::Approx(angle(hdir(Joint::left_hip, Joint::left_knee), hdir(Joint::right_hip, Joint::right_knee))).epsilon(0.02));
  CHECK(angle(bdir("RightArm", "RightForeArm"), bdir("LeftArm", "LeftForeArm")) ==
        doctest::Approx(angle(hdir(Joint::right_shoulder, Joint::right_elbow), hdir(Joint::left_shoulder, Joint::left_elbow))).epsilon(0.02));
  // left stays left: in the torso frame the left hip is at -x
  const Eigen::Vector3d lh = p.rotations[0].conjugate() * (J(mb, p, Joint::left_hip) - p.translation);
  CHECK(lh.x() < -0.05);
  // the walk is mostly within the anatomical limits
  const auto limits = Human10Layout::human_limits();
  int inside = 0, n = 0;
  for (double t = 0; t <= m.duration; t += 0.1, ++n) inside += limits.contains(m(t), 0.1);
  MESSAGE("CMU walk within limits: " << inside << " / " << n);
  CHECK(inside > 0.8 * n);
}

TEST_CASE("BVH: the MakeHuman BVH files parse and retarget") {
  HAMON_REQUIRE_DATA(dir, "makehuman");
  const auto mb = mbody();
  for (const char* f : {"tpose.bvh", "walk1.bvh", "zombieWalk1.bvh", "dance1.bvh", "benchmark.bvh"}) {
    INFO(f);
    const Bvh bvh = read_bvh(dir / f);
    CHECK(bvh.frame_count() >= 1);
    const Motion m = retarget_bvh(bvh, mb);
    const HumanPose p = m(0);
    CHECK(J(mb, p, Joint::head).z() > J(mb, p, Joint::torso).z());
    if (std::string(f) == "tpose.bvh") {
      // T-pose: arms horizontal, pointing away from the body
      const Eigen::Vector3d ua = (J(mb, p, Joint::left_elbow) - J(mb, p, Joint::left_shoulder)).normalized();
      CHECK(std::abs(ua.z()) < 0.2);
      const Eigen::Vector3d lx = p.rotations[0].conjugate() * ua;
      CHECK(lx.x() < -0.9);
    }
  }
}

TEST_CASE("BVH: malformed files give FileError with the line number") {
  const auto tmp = test::temp_dir("bvh-bad");
  auto expect = [&](const std::string& text, const std::string& needle) {
    std::ofstream(tmp / "m.bvh") << text;
    try {
      (void)read_bvh(tmp / "m.bvh");
      FAIL_CHECK("no error for " << needle);
    } catch (const FileError& e) {
      CHECK_MESSAGE(std::string(e.what()).find(needle) != std::string::npos, std::string(e.what()));
    }
  };
  const std::string head =
      "HIERARCHY\nROOT Hips\n{\n OFFSET 0 0 0\n CHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation\n"
      " JOINT Leg\n {\n  OFFSET 0 -1 0\n  CHANNELS 3 Zrotation Yrotation Xrotation\n  End Site\n  {\n   OFFSET 0 -1 0\n  }\n }\n}\n";
  expect(head + "MOTION\nFrames: 2\nFrame Time: 0.1\n0 0 0 0 0 0 0 0 0\n0 0 0 0 0 0 0 0\n", "ends in frame 2");
  expect(head + "MOTION\nFrames: 1\nFrame Time: 0.1\n0 0 0 0 x 0 0 0 0\n", "line 19");
  expect("HIERARCHY\nROOT Hips\n{\n OFFSET 0 0\n CHANNELS 0\n}\n", "line 5");
  expect("HIERARCHY\nROOT Hips\n{\n OFFSET 0 0 0\n CHANNELS 2 Xposition Wrotation\n}\n", "unknown channel");
  expect(head + "MOTION\nFrames: -3\n", "frame count");
  std::ofstream(tmp / "ok.bvh") << head << "MOTION\nFrames: 1\nFrame Time: 0.1\n1 2 3 0 0 90 0 0 0\n";
  const Bvh ok = read_bvh(tmp / "ok.bvh");
  REQUIRE(ok.joints.size() == 3);
  const auto P = ok.positions(0);
  CHECK((P[0] - Eigen::Vector3d(1, 2, 3)).norm() < 1e-12);
  CHECK((P[2] - Eigen::Vector3d(1, 2, 3) - Eigen::Vector3d(0, 0, -2)).norm() < 1e-9);  // 90 deg about x turns -y into -z
  CHECK_THROWS_AS((void)read_bvh(tmp / "missing.bvh"), FileError);
}

TEST_CASE("motions drive the MakeHuman template too") {
  HAMON_REQUIRE_DATA(dir, "makehuman");
  const MakeHuman10 mh = MakeHuman10::load(dir);
  const BodyRig<MakeHuman10> r(mh);
  const auto mb = MotionBody::of(r);
  const HumanPose p = motions::drink(mb)(2.5);
  const PosedBody b = pose_body(r, p);
  CHECK((b.joints[Joint::right_hand] - b.joints[Joint::head]).norm() < 0.18f);
  CHECK(b.mesh.bounds().first.z() > -0.03f);
  check_motion(mb, motions::walk(mb), "walk (MakeHuman)");
}

TEST_CASE("corrupted BVH files: FileErrors, never a crash") {
  const auto tmp = test::temp_dir("bvh-corrupt");
  std::ofstream(tmp / "ok.bvh")
      << "HIERARCHY\nROOT Hips\n{\n OFFSET 0 0 0\n CHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation\n"
         " JOINT Leg\n {\n  OFFSET 0 -1 0\n  CHANNELS 3 Zrotation Yrotation Xrotation\n  End Site\n  {\n   OFFSET 0 -1 0\n  }\n }\n}\n"
         "MOTION\nFrames: 3\nFrame Time: 0.1\n1 2 3 0 0 90 0 0 0\n1 2 3 0 0 80 0 0 10\n1 2 3 0 0 70 0 0 20\n";
  REQUIRE(read_bvh(tmp / "ok.bvh").frame_count() == 3);
  const auto n = test::check_corruptions(tmp / "ok.bvh", [](const auto& p) { (void)read_bvh(p); }, 256, 512);
  // A cut inside the last number may still read as a number.
  CHECK(n.truncated_loaded <= 3);
  CHECK(n.changed > n.changed_loaded);
}
