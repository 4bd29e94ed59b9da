// Progress on stderr for long runs: strain reached, steps per second, ETA.
#pragma once

#include <algorithm>
#include <chrono>
#include <cstdio>

namespace rheodem {

class Progress {
 public:
  // last_step < 0: the number of steps is not known in advance (a stress-controlled run);
  // the ETA then follows the strain reached since `first_strain`.
  Progress(bool enabled, long first_step, long last_step, double first_strain = 0.0, double seconds_between = 2.0)
      : enabled_(enabled), first_(first_step), last_(last_step), first_strain_(first_strain),
        every_(seconds_between), start_(clock::now()), last_print_(start_) {}

  void update(long step, double strain, double total_strain, double viscosity, long particles) {
    if (!enabled_) return;
    const auto now = clock::now();
    const bool by_strain = last_ < 0;
    if (std::chrono::duration<double>(now - last_print_).count() < every_ &&
        (by_strain ? strain < total_strain : step < last_))
      return;
    last_print_ = now;
    const double elapsed = std::chrono::duration<double>(now - start_).count();
    const double rate = elapsed > 0.0 ? double(step - first_) / elapsed : 0.0;
    double eta = rate > 0.0 ? double(last_ - step) / rate : 0.0;
    if (by_strain) {
      const double done = strain - first_strain_;
      eta = done > 0.0 ? std::max(0.0, total_strain - strain) / done * elapsed : 0.0;
    }
    std::fprintf(stderr,
                 "  strain %.4f / %.4f (%5.1f%%)  %.3g steps/s  %.3g particle-steps/s  "
                 "eta/eta_f %.4g  ETA %s\n",
                 strain, total_strain, 100.0 * strain / total_strain, rate, rate * double(particles),
                 viscosity, format_seconds(eta).c_str());
  }

  double elapsed() const { return std::chrono::duration<double>(clock::now() - start_).count(); }

  static std::string format_seconds(double s) {
    char buf[64];
    const long t = long(s + 0.5);
    if (t >= 3600) std::snprintf(buf, sizeof buf, "%ldh%02ldm", t / 3600, (t / 60) % 60);
    else if (t >= 60) std::snprintf(buf, sizeof buf, "%ldm%02lds", t / 60, t % 60);
    else std::snprintf(buf, sizeof buf, "%lds", t);
    return buf;
  }

 private:
  using clock = std::chrono::steady_clock;
  bool enabled_;
  long first_, last_;
  double first_strain_;
  double every_;
  clock::time_point start_, last_print_;
};

}  // namespace rheodem
