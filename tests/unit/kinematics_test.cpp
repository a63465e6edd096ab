// SPDX-License-Identifier: Apache-2.0
/// @file kinematics_test.cpp
/// Differential-drive kinematics (docs/MODEL.md §§0, 1 and 4.5): sinc, the
/// exact-arc integration of Eq 2 against a fine RK4 reference, angle wrapping, the tick
/// arithmetic, the wheel limit and the planar-velocity-to-wheels map.
///
/// Tolerances:
/// - sinc against a long-double reference: 4 ulp of the result (sin is faithfully rounded
///   by glibc, the division adds half an ulp; the Taylor branch truncates below 2e-28).
/// - integrate_arc against RK4 with 10^4 substeps: 1e-12 relative to the displacement
///   (plus 1e-15 m absolute for pure rotation, where it is 0), and 1e-12 rad on theta.
///   RK4's truncation error for h = dt / 10^4 <= 5e-5 s and |omega| <= 6.1 rad/s is below
///   (h omega)^4 ~ 1e-17 of the step; what remains is the reference's own rounding over
///   10^4 additions, observed at most 1.7e-13 relative (straight line, dt = 0.5), so
///   1e-12 relative keeps a margin of 6. A naive (v / omega)(sin(theta + omega dt) -
///   sin(theta)) form would be off by ~eps v / omega ~ 1e-8 m at omega ~ 4e-9 and fail.
/// - the carried heading pair against libm's cos and sin of theta after 10^6 steps:
///   1e-11 for random turns (observed 7e-15, a random walk of roundings), 2.5e-10 for one
///   constant turn (observed 1.1e-10: every tick rounds the same way; see the test).
/// - hand values: 1e-15 (a few ulp of numbers below 1).
#include "corral/world/kinematics.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <vector>

#include "corral/common/heading.h"
#include "corral/common/rng.h"
#include "corral/common/types.h"
#include "corral/common/wheels.h"

namespace corral::world {
namespace {

constexpr double kWheelBase = 0.23;  // m, section 1 default (Kobuki)
constexpr double kEps = std::numeric_limits<double>::epsilon();

// ---------------------------------------------------------------------------------
// sinc
// ---------------------------------------------------------------------------------

TEST(Sinc, IsOneAtZero) {
  // Given a = 0 (and -0). When sinc is evaluated. Then it is exactly 1 (section 1:
  // sinc(0) = 1), never 0/0 = NaN.
  EXPECT_EQ(sinc(0.0), 1.0);
  EXPECT_EQ(sinc(-0.0), 1.0);
}

TEST(Sinc, MatchesLongDoubleReferenceFromTinyToLarge) {
  // Given a geometric sweep of a from 1e-12 to 10, both signs, including the Taylor
  // threshold 1e-4 on both sides. When sinc(a) is evaluated. Then it equals
  // sinl(a) / a (80-bit) to 4 ulp of the result.
  std::vector<double> as;
  for (double a = 1e-12; a < 10.0; a *= 1.7) as.push_back(a);
  for (double a : {0.99999e-4, 1e-4, 1.00001e-4, std::nextafter(1e-4, 0.0), 0.5, 1.0, 3.0, 6.0})
    as.push_back(a);
  for (double a : as) {
    for (double s : {1.0, -1.0}) {
      const double x = s * a;
      const long double ref = std::sin(static_cast<long double>(x)) / static_cast<long double>(x);
      const double got = sinc(x);
      EXPECT_NEAR(got, static_cast<double>(ref), 4.0 * kEps * std::fabs(static_cast<double>(ref)))
          << "a = " << x;
    }
  }
}

TEST(Sinc, HandValues) {
  // Given a = 1e-5 (Taylor branch). Then sinc = 1 - a^2/6 + a^4/120
  // = 1 - 1.6667e-11 + 8.3e-23; compared to 1e-16 (the a^4 term is below half an ulp).
  EXPECT_NEAR(sinc(1e-5), 1.0 - 1e-10 / 6.0, 1e-16);
  // Given a = pi. Then sin(pi)/pi = 1.2246e-16 / 3.1416 = 3.9e-17 (sin of the double
  // nearest pi is not 0): essentially 0, to 1e-16.
  EXPECT_NEAR(sinc(kPi), 0.0, 1e-16);
  // Given a = pi/2. Then sinc = 1 / (pi/2) = 2/pi = 0.63662, to 1e-15.
  EXPECT_NEAR(sinc(kPi / 2.0), 2.0 / kPi, 1e-15);
}

// ---------------------------------------------------------------------------------
// integrate_arc
// ---------------------------------------------------------------------------------

TEST(IntegrateArc, StraightLine) {
  // Given theta = 0.3 and equal wheel speeds 0.5 m/s over dt = 0.05 s.
  // When integrated. Then x += 0.5 * 0.05 * cos(0.3) = 0.025 * 0.955336 = 0.0238834,
  // y += 0.025 * sin(0.3) = 0.025 * 0.295520 = 0.0073880, theta unchanged (omega = 0).
  const Pose p{1.0, -2.0, 0.3};
  const Pose q = integrate_arc(p, 0.5, 0.5, kWheelBase, 0.05);
  EXPECT_NEAR(q.x, 1.0 + 0.025 * std::cos(0.3), 1e-15);
  EXPECT_NEAR(q.y, -2.0 + 0.025 * std::sin(0.3), 1e-15);
  EXPECT_EQ(q.theta, 0.3);
}

TEST(IntegrateArc, PureRotation) {
  // Given opposite wheel speeds v_r = 0.23, v_l = -0.23: v = 0, omega = 0.46 / 0.23 = 2
  // rad/s. When integrated over dt = 0.1 s. Then the position is unchanged exactly
  // (chord = v dt sinc = 0) and theta += 0.2.
  const Pose p{0.5, 0.25, -1.0};
  const Pose q = integrate_arc(p, 0.23, -0.23, kWheelBase, 0.1);
  EXPECT_EQ(q.x, 0.5);
  EXPECT_EQ(q.y, 0.25);
  EXPECT_NEAR(q.theta, -0.8, 1e-15);
}

TEST(IntegrateArc, FullCircleReturnsHome) {
  // Given v_r = 0.7, v_l = 0.35: omega = 0.35 / 0.23 = 1.521739 rad/s, period
  // T = 2 pi / omega = 4.1289 s. When integrated in one step of T, and in 100 steps of
  // T / 100. Then the vehicle is back at its start (radius v / omega = 0.345 m) and
  // theta is back to the start heading. Tolerance 1e-12: one step leaves
  // v T sinc(pi) = 0.525 * 4.13 * 3.9e-17 ~ 1e-16; 100 steps accumulate ~100 roundings
  // of ~1e-16 each.
  const double omega = (0.7 - 0.35) / kWheelBase;
  const double T = 2.0 * kPi / omega;
  const Pose p{0.2, -0.4, 0.7};
  const Pose one = integrate_arc(p, 0.7, 0.35, kWheelBase, T);
  EXPECT_NEAR(one.x, p.x, 1e-12);
  EXPECT_NEAR(one.y, p.y, 1e-12);
  EXPECT_NEAR(wrap_angle(one.theta - p.theta), 0.0, 1e-12);
  Pose q = p;
  for (int k = 0; k < 100; ++k) q = integrate_arc(q, 0.7, 0.35, kWheelBase, T / 100.0);
  EXPECT_NEAR(q.x, p.x, 1e-12);
  EXPECT_NEAR(q.y, p.y, 1e-12);
  EXPECT_NEAR(wrap_angle(q.theta - p.theta), 0.0, 1e-12);
}

/// RK4 of Eq 2 (x' = v cos theta, y' = v sin theta, theta' = omega) with `n` substeps,
/// integrating the displacement from the origin (less rounding), theta unwrapped.
std::array<double, 3> rk4_displacement(double theta0, double v_r, double v_l, double l, double dt,
                                       int n) {
  const double v = 0.5 * (v_r + v_l);
  const double w = (v_r - v_l) / l;
  const double h = dt / n;
  double x = 0, y = 0, th = theta0;
  for (int i = 0; i < n; ++i) {
    // theta' = omega is constant, so each stage's theta is exact: th + c h omega.
    const double k1x = v * std::cos(th), k1y = v * std::sin(th);
    const double k2x = v * std::cos(th + 0.5 * h * w), k2y = v * std::sin(th + 0.5 * h * w);
    const double k3x = k2x, k3y = k2y;
    const double k4x = v * std::cos(th + h * w), k4y = v * std::sin(th + h * w);
    x += h / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x);
    y += h / 6.0 * (k1y + 2.0 * k2y + 2.0 * k3y + k4y);
    th = theta0 + (i + 1) * h * w;  // not accumulated
  }
  return {x, y, th};
}

TEST(IntegrateArc, MatchesFineRk4ReferenceIncludingOmegaToZero) {
  // Given several wheel pairs, including omega -> 0 (v_r - v_l = 1e-9 and 1e-6, i.e.
  // omega = 4.3e-9 and 4.3e-6 rad/s), headings and dt = 0.05 and 0.5 s.
  // When integrated with the exact arc. Then the displacement matches RK4 with 10^4
  // substeps to 1e-12 relative and the heading to 1e-12 rad (see the file comment).
  struct Wheels {
    double r, l;
  };
  const std::vector<Wheels> wheels = {
      {0.5, 0.5},        {0.7, 0.35}, {-0.4, 0.6},  {0.7, -0.7}, {0.3 + 1e-9, 0.3},
      {0.3 + 1e-6, 0.3}, {0.7, 0.0},  {-0.7, -0.2}, {0.0, 0.7},  {-0.3, -0.3 - 1e-9}};
  const Pose start{0.3, -0.2, 0.0};
  for (const auto& wh : wheels) {
    for (double theta : {0.3, 3.1, -2.0}) {
      for (double dt : {0.05, 0.5}) {
        Pose p = start;
        p.theta = theta;
        const Pose q = integrate_arc(p, wh.r, wh.l, kWheelBase, dt);
        const auto ref = rk4_displacement(theta, wh.r, wh.l, kWheelBase, dt, 10000);
        SCOPED_TRACE(testing::Message()
                     << "v_r=" << wh.r << " v_l=" << wh.l << " theta=" << theta << " dt=" << dt);
        const double tol = 1e-12 * std::hypot(ref[0], ref[1]) + 1e-15;
        EXPECT_NEAR(q.x - p.x, ref[0], tol);
        EXPECT_NEAR(q.y - p.y, ref[1], tol);
        EXPECT_NEAR(wrap_angle(q.theta - ref[2]), 0.0, 1e-12);
      }
    }
  }
}

TEST(IntegrateArc, SmallHalfAngleSeriesIsAsAccurateAsLibm) {
  // Given half angles omega dt / 2 swept geometrically from 1e-12 to 0.3 rad, both
  // signs, across the 0.125 rad bound below which integrate_arc takes cos and sin of
  // theta + half by the angle sum and a series (kinematics.cpp), at several headings.
  // When one step is integrated. Then the displacement equals the exact arc evaluated in
  // long double to 8 ulp of its length, on both sides of the bound alike (libm's own
  // cos/sin are within 1 ulp; the angle sum adds a few roundings).
  const double dt = 0.05, v = 0.4;
  std::vector<double> halves;
  for (double h = 1e-12; h < 0.3; h *= 1.37) halves.push_back(h);
  for (double h : {0.125, std::nextafter(0.125, 0.0), std::nextafter(0.125, 1.0), 0.124, 0.126})
    halves.push_back(h);
  for (double h : halves) {
    for (double sign : {1.0, -1.0}) {
      for (double theta : {0.0, 0.3, 1.5707963267948966, 3.1, -2.0, -3.14159}) {
        const double half = sign * h;
        const double omega = 2.0 * half / dt;
        const double vr = v + 0.5 * omega * kWheelBase, vl = v - 0.5 * omega * kWheelBase;
        const Pose p{0.0, 0.0, theta};  // at the origin, q.x and q.y are the displacement itself
        const Pose q = integrate_arc(p, vr, vl, kWheelBase, dt);
        // The same v, omega and half as integrate_arc computes them, then long double.
        const double vv = 0.5 * (vr + vl), om = (vr - vl) / kWheelBase, hh = 0.5 * om * dt;
        const long double H = hh, T = theta;
        const long double sincl = H == 0 ? 1.0L : std::sin(H) / H;
        const long double chord = static_cast<long double>(vv) * dt * sincl;
        const long double dx = chord * std::cos(T + H), dy = chord * std::sin(T + H);
        SCOPED_TRACE(testing::Message() << "half=" << half << " theta=" << theta);
        const double tol = 8.0 * kEps * static_cast<double>(std::fabs(chord));
        EXPECT_NEAR(q.x, static_cast<double>(dx), tol);
        EXPECT_NEAR(q.y, static_cast<double>(dy), tol);
      }
    }
  }
}

TEST(IntegrateArc, TheCarriedHeadingPairStaysOnTheHeading) {
  // Given a vehicle driven for 10^6 ticks of 0.05 s (14 hours) with wheel speeds drawn
  // within the shipped limit (|v_r|, |v_l| <= 0.7 m/s: |omega dt / 2| <= 0.076 rad, the
  // angle-sum branch throughout). When cos and sin of the heading are carried by
  // integrate_arc (docs/MODEL-CHOICES.md, heading direction). Then the pair stays within
  // 1e-11 of libm's cos and sin of the integrated theta, and of unit length to 1e-11: each
  // step rounds a few times (~1e-16) and the errors add like a random walk (observed
  // about 1e-14 here; 10^6 errors all of one sign would make 1e-10). The observation's
  // check (SampleRules::heading_matches) allows 1e-6.
  const double dt = 0.05;
  Pose p{0.0, 0.0, 0.4};
  CosSin h = cos_sin(p.theta);
  double worst = 0.0, worst_norm = 0.0;
  for (int k = 0; k < 1000000; ++k) {
    const rng::Key key = rng::Key(7, "carried heading").with(k);
    const double vr = 1.4 * rng::uniform(rng::Key(key).with(0)) - 0.7;
    const double vl = 1.4 * rng::uniform(rng::Key(key).with(1)) - 0.7;
    p = integrate_arc(p, h, vr, vl, kWheelBase, dt);
    p.x = p.y = 0.0;  // only the heading matters here
    const CosSin ref = cos_sin(p.theta);
    worst = std::max({worst, std::fabs(h.c - ref.c), std::fabs(h.s - ref.s)});
    worst_norm = std::max(worst_norm, std::fabs(std::hypot(h.c, h.s) - 1.0));
  }
  std::printf("carried pair after 10^6 random turns: worst %.3g from libm, worst |norm - 1| %.3g\n",
              worst, worst_norm);
  EXPECT_GT(worst, 0.0);  // it is carried, not recomputed
  EXPECT_LE(worst, 1e-11);
  EXPECT_LE(worst_norm, 1e-11);
  // A constant turn (circling, wheels 0.6 and 0.3) for 10^6 ticks: theta += omega dt then
  // rounds the same way tick after tick, so theta and the pair part linearly, up to half
  // an ulp of pi (2.2e-16) a tick: at most 2.2e-10 after 10^6 ticks.
  double worst_const = 0.0;
  h = cos_sin(p.theta);
  for (int k = 0; k < 1000000; ++k) {
    p = integrate_arc(p, h, 0.6, 0.3, kWheelBase, dt);
    p.x = p.y = 0.0;
    const CosSin ref = cos_sin(p.theta);
    worst_const = std::max({worst_const, std::fabs(h.c - ref.c), std::fabs(h.s - ref.s)});
  }
  std::printf("carried pair after 10^6 ticks of one turn: worst %.3g from libm\n", worst_const);
  EXPECT_LE(worst_const, 2.5e-10);
  // A turn beyond 0.125 rad in one tick takes libm's pair of the new heading.
  p = integrate_arc(p, h, 3.0, -3.0, kWheelBase, dt);  // |half| = 0.65 rad
  EXPECT_EQ(h.c, std::cos(p.theta));
  EXPECT_EQ(h.s, std::sin(p.theta));
  // And the step from a pose alone takes libm's pair of its theta: the same result as
  // carrying that pair in.
  const Pose a{1.0, 2.0, 0.7};
  CosSin ha = cos_sin(a.theta);
  const Pose q1 = integrate_arc(a, ha, 0.6, 0.3, kWheelBase, dt);
  const Pose q2 = integrate_arc(a, 0.6, 0.3, kWheelBase, dt);
  EXPECT_EQ(q1.x, q2.x);
  EXPECT_EQ(q1.y, q2.y);
  EXPECT_EQ(q1.theta, q2.theta);
}

TEST(IntegrateArc, ThetaIsWrappedIntoHalfOpenInterval) {
  // Given theta = 3.0 and v_r = 1.15, v_l = 0: omega = 1.15 / 0.23 = 5 rad/s, over
  // dt = 0.1 s. Then theta = 3.5 would exceed pi and is wrapped to 3.5 - 2 pi =
  // -2.783185. Likewise turning the other way from -3.0 gives -3.5 + 2 pi = 2.783185.
  // (Integration itself does not clip wheel speeds; the world does.) Tolerance 1e-14:
  // 3.0 + 0.5 and the subtraction of 2 pi round at ulp(4) = 8.9e-16.
  const Pose q = integrate_arc(Pose{0, 0, 3.0}, 1.15, 0.0, kWheelBase, 0.1);
  EXPECT_NEAR(q.theta, 3.5 - 2.0 * kPi, 1e-14);
  EXPECT_GT(q.theta, -kPi);
  EXPECT_LE(q.theta, kPi);
  const Pose r = integrate_arc(Pose{0, 0, -3.0}, 0.0, 1.15, kWheelBase, 0.1);
  EXPECT_NEAR(r.theta, -3.5 + 2.0 * kPi, 1e-14);
  // And for many large rotations the result stays in (-pi, pi].
  Pose s{0, 0, 0};
  for (int k = 0; k < 200; ++k) {
    s = integrate_arc(s, 0.7, -0.7, kWheelBase, 0.37);
    EXPECT_GT(s.theta, -kPi);
    EXPECT_LE(s.theta, kPi);
  }
}

// ---------------------------------------------------------------------------------
// wrap_angle
// ---------------------------------------------------------------------------------

TEST(WrapAngle, EdgeValues) {
  // Given the interval (-pi, pi] (docs/MODEL.md preamble).
  // Then pi stays pi, -pi becomes pi, 0 stays 0, values inside are unchanged bit for bit.
  EXPECT_EQ(wrap_angle(kPi), kPi);
  EXPECT_EQ(wrap_angle(-kPi), kPi);
  EXPECT_EQ(wrap_angle(0.0), 0.0);
  EXPECT_EQ(wrap_angle(1.234), 1.234);
  EXPECT_EQ(wrap_angle(-3.14159), -3.14159);
  EXPECT_EQ(wrap_angle(std::nextafter(-kPi, 0.0)), std::nextafter(-kPi, 0.0));
  // 3 pi / 2 -> -pi / 2; -3 pi / 2 -> pi / 2; 2 pi -> 0; 3 pi -> pi (the -pi end maps
  // to pi). Tolerance 1e-15: one subtraction of 2 pi (ulp(2 pi) = 8.9e-16).
  EXPECT_NEAR(wrap_angle(1.5 * kPi), -0.5 * kPi, 1e-15);
  EXPECT_NEAR(wrap_angle(-1.5 * kPi), 0.5 * kPi, 1e-15);
  EXPECT_NEAR(wrap_angle(2.0 * kPi), 0.0, 1e-15);
  const double w3 = wrap_angle(3.0 * kPi);
  EXPECT_NEAR(std::fabs(w3), kPi, 1e-15);
  EXPECT_GT(w3, -kPi);
  EXPECT_LE(w3, kPi);
  // Just above pi wraps to just above -pi, and just below -pi wraps to just below pi.
  const double above = wrap_angle(std::nextafter(kPi, 4.0));
  EXPECT_GT(above, -kPi);
  EXPECT_NEAR(above, -kPi, 1e-15);
  const double below = wrap_angle(std::nextafter(-kPi, -4.0));
  EXPECT_LE(below, kPi);
  EXPECT_NEAR(below, kPi, 1e-15);
}

TEST(WrapAngle, SweepStaysInRangeAndKeepsTheAngle) {
  // Given angles from -50 to 50 rad and a few large ones. Then the result is in
  // (-pi, pi] and differs from the input by a whole number of turns (to 1e-12: the
  // remainder of a 1e4 rad angle carries ~1e-12 of rounding).
  std::vector<double> as;
  for (double a = -50.0; a <= 50.0; a += 0.0731) as.push_back(a);
  for (double a : {1e3, -1e3, 1e4, -1e4}) as.push_back(a);
  for (double a : as) {
    const double w = wrap_angle(a);
    EXPECT_GT(w, -kPi) << a;
    EXPECT_LE(w, kPi) << a;
    const double turns = (a - w) / (2.0 * kPi);
    EXPECT_NEAR(turns, std::round(turns), 1e-12) << a;
  }
}

// ---------------------------------------------------------------------------------
// ticks and delay_ticks (section 0)
// ---------------------------------------------------------------------------------

TEST(Ticks, WholeTicksDespiteFloatingError) {
  // ticks(D) = ceil(D / dt - 1e-9).
  EXPECT_EQ(ticks(0.1, 0.05), 2);   // 0.1 / 0.05 = 2.0
  EXPECT_EQ(ticks(0.1, 0.1), 1);    // 1.0
  EXPECT_EQ(ticks(0.3, 0.1), 3);    // 0.3 / 0.1 = 2.9999999999999996 -> 3, not 3 + 1
  EXPECT_EQ(ticks(0.7, 0.1), 7);    // 6.999999999999999 -> 7
  EXPECT_EQ(ticks(0.15, 0.05), 3);  // 2.9999999999999996 -> 3
  EXPECT_EQ(ticks(60.0, 0.05), 1200);
  EXPECT_EQ(ticks(0.5, 0.05), 10);  // the default capture hold
  EXPECT_EQ(ticks(0.12, 0.05), 3);  // 2.4 -> ceil 3 (the first tick at or after)
  EXPECT_EQ(ticks(0.0, 0.05), 0);
  // An overshoot below the 1e-9-tick guard is absorbed: D = (2 + 1e-10) dt -> 2.
  EXPECT_EQ(ticks(0.05 * (2.0 + 1e-10), 0.05), 2);
  // A real overshoot of 1e-6 ticks is not: -> 3.
  EXPECT_EQ(ticks(0.05 * (2.0 + 1e-6), 0.05), 3);
}

TEST(Ticks, DelayTicksIsAtLeastOne) {
  // delay_ticks = max(1, ticks(tau)): a zero delay means "next tick" (section 2).
  EXPECT_EQ(delay_ticks(0.0, 0.05), 1);
  EXPECT_EQ(delay_ticks(0.01, 0.05), 1);  // ticks = ceil(0.2) = 1
  EXPECT_EQ(delay_ticks(0.05, 0.05), 1);
  EXPECT_EQ(delay_ticks(0.1, 0.05), 2);  // the default link delay
  EXPECT_EQ(delay_ticks(0.3, 0.1), 3);
}

// ---------------------------------------------------------------------------------
// limit_wheels (section 1) and planar_to_wheels (section 4.5)
// ---------------------------------------------------------------------------------

TEST(LimitWheels, ScalesTogetherKeepingCurvature) {
  // Given (1.4, 0.7) and a limit of 0.7. Then both are scaled by 0.7 / 1.4 = 0.5:
  // (0.7, 0.35); the ratio v_r / v_l = 2 (the curvature) is kept.
  double r = 1.4, l = 0.7;
  limit_wheels(r, l, 0.7);
  EXPECT_NEAR(r, 0.7, 1e-15);
  EXPECT_NEAR(l, 0.35, 1e-15);
  // Given (-2, 1): scale 0.7 / 2 = 0.35 -> (-0.7, 0.35).
  r = -2.0;
  l = 1.0;
  limit_wheels(r, l, 0.7);
  EXPECT_NEAR(r, -0.7, 1e-15);
  EXPECT_NEAR(l, 0.35, 1e-15);
  // Within the limit: unchanged bit for bit.
  r = 0.69;
  l = -0.7;
  limit_wheels(r, l, 0.7);
  EXPECT_EQ(r, 0.69);
  EXPECT_EQ(l, -0.7);
  // Non-finite: the vehicle stops.
  r = std::nan("");
  l = 0.3;
  limit_wheels(r, l, 0.7);
  EXPECT_EQ(r, 0.0);
  EXPECT_EQ(l, 0.0);
}

// Defaults of section 1 / 4.5: b = 0.05, l = 0.23, v_max = 0.7, omega_max = pi,
// wheel limit 0.7.
Wheels to_wheels(const Vec2& u, double theta) {
  return planar_to_wheels(u, theta, 0.05, kWheelBase, 0.7, kPi, 0.7);
}

TEST(PlanarToWheels, HandValues) {
  // Given theta = 0, u = (0.3, 0.01). Then v = 0.3, omega = 0.01 / 0.05 = 0.2,
  // v_r = 0.3 + 0.2 * 0.115 = 0.323, v_l = 0.3 - 0.023 = 0.277.
  auto w = to_wheels(Vec2(0.3, 0.01), 0.0);
  EXPECT_NEAR(w.v_r_mps, 0.323, 1e-15);
  EXPECT_NEAR(w.v_l_mps, 0.277, 1e-15);
  // Given theta = pi/2, u = (-0.01, 0.2). Then v = cos * -0.01 + sin * 0.2 = 0.2,
  // omega = (-1 * -0.01 + 0 * 0.2) / 0.05 = 0.2: the same 0.223 / 0.177 pair.
  w = to_wheels(Vec2(-0.01, 0.2), kPi / 2.0);
  EXPECT_NEAR(w.v_r_mps, 0.223, 1e-15);
  EXPECT_NEAR(w.v_l_mps, 0.177, 1e-15);
  // Given theta = pi (facing -x), u = (0.1, 0): v = -0.1 (reverse), omega = -0 / b = 0.
  w = to_wheels(Vec2(0.1, 0.0), kPi);
  EXPECT_NEAR(w.v_r_mps, -0.1, 1e-15);
  EXPECT_NEAR(w.v_l_mps, -0.1, 1e-15);
}

TEST(PlanarToWheels, ClipsLinearSpeed) {
  // v_max = 0.5 below the wheel limit 0.7, so that the wheel limit cannot do the clamp's
  // work (with v_max = wheel_max it would: the test would pass without the clamp).
  // Given theta = 0, u = (2, 0.01). Then v = 2 is clipped to 0.5 and omega = 0.01 / 0.05
  // = 0.2: v_r = 0.5 + 0.2 * 0.115 = 0.523, v_l = 0.477 (both within 0.7). Unclipped, v = 2
  // would give (2.023, 1.977), scaled by the wheel limit to (0.7, 0.684).
  const auto clipped = [](const Vec2& u) {
    return planar_to_wheels(u, 0.0, 0.05, kWheelBase, 0.5, kPi, 0.7);
  };
  const auto w = clipped(Vec2(2.0, 0.01));
  EXPECT_NEAR(w.v_r_mps, 0.523, 1e-15);
  EXPECT_NEAR(w.v_l_mps, 0.477, 1e-15);
  // Backwards likewise: u = (-2, 0.01) -> v = -0.5: (-0.477, -0.523).
  const auto b = clipped(Vec2(-2.0, 0.01));
  EXPECT_NEAR(b.v_r_mps, -0.477, 1e-15);
  EXPECT_NEAR(b.v_l_mps, -0.523, 1e-15);
  // And with the defaults (v_max = wheel limit = 0.7), straight ahead: (0.7, 0.7).
  const auto d = to_wheels(Vec2(2.0, 0.0), 0.0);
  EXPECT_NEAR(d.v_r_mps, 0.7, 1e-15);
  EXPECT_NEAR(d.v_l_mps, 0.7, 1e-15);
}

TEST(PlanarToWheels, ClipsTurnRate) {
  // Given theta = 0, u = (0, 1). Then v = 0, omega = 1 / 0.05 = 20 is clipped to pi:
  // v_r = pi * 0.115 = 0.361283, v_l = -0.361283 (inside the wheel limit).
  const auto w = to_wheels(Vec2(0.0, 1.0), 0.0);
  EXPECT_NEAR(w.v_r_mps, kPi * 0.115, 1e-15);
  EXPECT_NEAR(w.v_l_mps, -kPi * 0.115, 1e-15);
  // And the other way: u = (0, -1) -> omega = -pi.
  const auto c = to_wheels(Vec2(0.0, -1.0), 0.0);
  EXPECT_NEAR(c.v_r_mps, -kPi * 0.115, 1e-15);
  EXPECT_NEAR(c.v_l_mps, kPi * 0.115, 1e-15);
}

TEST(PlanarToWheels, ScalesWheelsIntoTheLimitKeepingCurvature) {
  // Given theta = 0, u = (0.6, 0.05): v = 0.6, omega = 1 (both within their clips),
  // v_r = 0.6 + 0.115 = 0.715 > 0.7, v_l = 0.485. Then both scale by 0.7 / 0.715:
  // v_r = 0.7, v_l = 0.485 * 0.7 / 0.715 = 0.474825.
  const auto w = to_wheels(Vec2(0.6, 0.05), 0.0);
  EXPECT_NEAR(w.v_r_mps, 0.7, 1e-15);
  EXPECT_NEAR(w.v_l_mps, 0.485 * 0.7 / 0.715, 1e-15);
  EXPECT_NEAR(w.v_r_mps / w.v_l_mps, 0.715 / 0.485, 1e-14);  // curvature kept
  // Given v clipped and omega clipped together: u = (5, 5), theta = 0: v = 0.7, omega =
  // pi, v_r = 0.7 + 0.361283 = 1.061283, v_l = 0.338717; scaled by 0.7 / 1.061283.
  const auto z = to_wheels(Vec2(5.0, 5.0), 0.0);
  const double vr = 0.7 + kPi * 0.115, vl = 0.7 - kPi * 0.115;
  EXPECT_NEAR(z.v_r_mps, 0.7, 1e-15);
  EXPECT_NEAR(z.v_l_mps, vl * 0.7 / vr, 1e-15);
}

TEST(PlanarToWheels, ControlPointMovesWithUWhenNothingClips) {
  // Given seeded headings in (-pi, pi] and |u| <= 0.1 (so v <= 0.1, omega <= 2 < pi and
  // wheels <= 0.1 + 2 * 0.115 = 0.33 < 0.7: nothing clips). When converted to wheels.
  // Then the control point's velocity v (cos, sin) + b omega (-sin, cos) is u again
  // (section 4.5 is the exact inverse of the near-identity map), to 1e-15.
  for (int k = 0; k < 200; ++k) {
    const double th =
        kPi - 2.0 * kPi * rng::uniform(rng::Key(7, "kinematics test").with(k).with(0));
    const double ux = 0.14 * (rng::uniform(rng::Key(7, "kinematics test").with(k).with(1)) - 0.5);
    const double uy = 0.14 * (rng::uniform(rng::Key(7, "kinematics test").with(k).with(2)) - 0.5);
    const auto w = to_wheels(Vec2(ux, uy), th);
    const double v = 0.5 * (w.v_r_mps + w.v_l_mps);
    const double om = (w.v_r_mps - w.v_l_mps) / kWheelBase;
    const double cx = v * std::cos(th) - 0.05 * om * std::sin(th);
    const double cy = v * std::sin(th) + 0.05 * om * std::cos(th);
    EXPECT_NEAR(cx, ux, 1e-15) << k;
    EXPECT_NEAR(cy, uy, 1e-15) << k;
  }
}

}  // namespace
}  // namespace corral::world
