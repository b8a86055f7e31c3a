// Analytic reference trajectories for the control tests (test inputs with
// closed-form derivatives): hover, a slow circle and a figure-eight, each with
// the yaw along the horizontal velocity (no side-slip) where it moves.
#pragma once

#include <cmath>

#include "urbanflight/control/reference.hpp"

namespace urbanflight::testing {

// Horizontal curve p(t) = c + [x(t), y(t), 0] given with three derivatives.
class CurveReference : public ReferenceTrajectory {
 public:
  CurveReference(const Vec3& centre, double duration_s) : centre_(centre), duration_(duration_s) {}
  double duration() const override { return duration_; }
  void sample(double t, ReferenceSample* out) const noexcept override {
    Vec3 p, v, a, j;
    curve(t, &p, &v, &a, &j);
    *out = ReferenceSample{};
    out->position_m = centre_ + p;
    out->velocity_mps = v;
    out->acceleration_mps2 = a;
    out->jerk_mps3 = j;
    const double s2 = v.x() * v.x() + v.y() * v.y();
    out->yaw_rad = std::atan2(v.y(), v.x());
    out->yaw_rate_radps = s2 > 1e-12 ? (v.x() * a.y() - v.y() * a.x()) / s2 : 0.0;
  }

 protected:
  virtual void curve(double t, Vec3* p, Vec3* v, Vec3* a, Vec3* j) const noexcept = 0;

 private:
  Vec3 centre_;
  double duration_;
};

// Circle of radius r at angular rate w (speed r w), starting at [r, 0] moving +y.
class CircleReference final : public CurveReference {
 public:
  CircleReference(const Vec3& centre, double radius_m, double rate_radps, double duration_s)
      : CurveReference(centre, duration_s), r_(radius_m), w_(rate_radps) {}

 private:
  void curve(double t, Vec3* p, Vec3* v, Vec3* a, Vec3* j) const noexcept override {
    const double c = std::cos(w_ * t), s = std::sin(w_ * t);
    *p = Vec3(r_ * c, r_ * s, 0.0);
    *v = Vec3(-r_ * w_ * s, r_ * w_ * c, 0.0);
    *a = Vec3(-r_ * w_ * w_ * c, -r_ * w_ * w_ * s, 0.0);
    *j = Vec3(r_ * w_ * w_ * w_ * s, -r_ * w_ * w_ * w_ * c, 0.0);
  }
  double r_, w_;
};

// Figure-eight x = A sin(w t), y = (B/2) sin(2 w t); it starts at the centre with speed.
class FigureEightReference final : public CurveReference {
 public:
  FigureEightReference(const Vec3& centre, double a_m, double b_m, double rate_radps, double duration_s)
      : CurveReference(centre, duration_s), a_(a_m), b_(b_m), w_(rate_radps) {}

 private:
  void curve(double t, Vec3* p, Vec3* v, Vec3* a, Vec3* j) const noexcept override {
    const double w = w_, w2 = 2.0 * w_;
    const double s1 = std::sin(w * t), c1 = std::cos(w * t);
    const double s2 = std::sin(w2 * t), c2 = std::cos(w2 * t);
    const double hb = 0.5 * b_;
    *p = Vec3(a_ * s1, hb * s2, 0.0);
    *v = Vec3(a_ * w * c1, hb * w2 * c2, 0.0);
    *a = Vec3(-a_ * w * w * s1, -hb * w2 * w2 * s2, 0.0);
    *j = Vec3(-a_ * w * w * w * c1, -hb * w2 * w2 * w2 * c2, 0.0);
  }
  double a_, b_, w_;
};

// Vertical reference z(t) = z0 + sum_k A_k sin(w_k t) (altitude excitation), fixed x, y, yaw 0.
class VerticalSinesReference final : public ReferenceTrajectory {
 public:
  VerticalSinesReference(const Vec3& start, double a1, double w1, double a2, double w2, double duration_s)
      : start_(start), a1_(a1), w1_(w1), a2_(a2), w2_(w2), duration_(duration_s) {}
  double duration() const override { return duration_; }
  void sample(double t, ReferenceSample* out) const noexcept override {
    *out = ReferenceSample{};
    const double z = a1_ * std::sin(w1_ * t) + a2_ * std::sin(w2_ * t);
    const double v = a1_ * w1_ * std::cos(w1_ * t) + a2_ * w2_ * std::cos(w2_ * t);
    const double a = -a1_ * w1_ * w1_ * std::sin(w1_ * t) - a2_ * w2_ * w2_ * std::sin(w2_ * t);
    out->position_m = start_ + Vec3(0.0, 0.0, z);
    out->velocity_mps = Vec3(0.0, 0.0, v);
    out->acceleration_mps2 = Vec3(0.0, 0.0, a);
  }

 private:
  Vec3 start_;
  double a1_, w1_, a2_, w2_, duration_;
};

}  // namespace urbanflight::testing
