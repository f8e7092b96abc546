// An ode::System that forwards to another and adds up the wall time of each kind of callback:
// where an integration's time goes, measured around the model's side of the interface.
#pragma once

#include <array>
#include <chrono>

#include "ode/system.hpp"

namespace psos::bench {

class TimedSystem final : public ode::System {
 public:
  enum Part { kRhs, kJacobian, kOutput, kStep, kParts };

  explicit TimedSystem(ode::System& inner) : inner_(inner) {}

  double seconds(Part p) const { return seconds_[p]; }
  long calls(Part p) const { return calls_[p]; }

  ode::Shape shape() const override { return inner_.shape(); }
  double absolute_tolerance(int k) const override { return inner_.absolute_tolerance(k); }
  std::string component_name(int k) const override { return inner_.component_name(k); }
  std::vector<double> discontinuities(double t0, double t1) const override {
    return inner_.discontinuities(t0, t1);
  }
  ode::Status rhs(double t, const double* y, double* ydot) override {
    const Timer timer(*this, kRhs);
    return inner_.rhs(t, y, ydot);
  }
  void begin_jacobian(double t, const double* y_base) override {
    const Timer timer(*this, kJacobian);  // one call a Jacobian; its columns add time only
    inner_.begin_jacobian(t, y_base);
  }
  ode::Status jacobian_column(double t, const double* y, int j, double* ydot) override {
    const Timer timer(*this, kJacobian, 0);
    return inner_.jacobian_column(t, y, j, ydot);
  }
  bool step_agrees(double t, const double* y, const double* ydot) override {
    const Timer timer(*this, kStep, 0);  // one call a step, counted by accept_step
    return inner_.step_agrees(t, y, ydot);
  }
  void accept_step(double t, const double* y, ode::AtPoint at) override {
    const Timer timer(*this, kStep);
    inner_.accept_step(t, y, at);
  }
  void output(double t, const double* y, ode::AtPoint at) override {
    const Timer timer(*this, kOutput);
    inner_.output(t, y, at);
  }
  const std::string& last_error() const override { return inner_.last_error(); }

 private:
  using Clock = std::chrono::steady_clock;
  struct Timer {
    Timer(TimedSystem& s, Part p, int count = 1) : s(s), p(p), start(Clock::now()) {
      s.calls_[p] += count;
    }
    ~Timer() { s.seconds_[p] += std::chrono::duration<double>(Clock::now() - start).count(); }
    TimedSystem& s;
    Part p;
    Clock::time_point start;
  };

  ode::System& inner_;
  std::array<double, kParts> seconds_{};
  std::array<long, kParts> calls_{};
};

}  // namespace psos::bench
