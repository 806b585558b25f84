// Progress reporting and cancellation for long native loops.
//
// The caller supplies a callback taking the overall fraction done (0..1) and returning false to
// cancel. Loops call tick() as often as they like: the clock is read every 1024 ticks and the
// callback runs at most every `interval` (50 ms by default), so a poll costs nothing measurable
// and a cancel request is honoured within about one interval. Cancel throws Canceled.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <stdexcept>

namespace optimaltin {

struct Canceled : std::runtime_error {
  Canceled() : std::runtime_error("canceled") {}
};

class Progress {
 public:
  using Callback = std::function<bool(double)>;

  explicit Progress(Callback callback = {},
                    std::chrono::milliseconds interval = std::chrono::milliseconds(50))
      : callback_(std::move(callback)), interval_(interval), last_(Clock::now()) {}

  // Sub-range of the overall fraction that the next stage reports into.
  void set_stage(double begin, double end) {
    begin_ = begin;
    end_ = end;
  }

  // `fraction` is the part of the current stage done (0..1).
  void tick(double fraction) {
    if (!callback_ || (++ticks_ & 1023u) != 0) return;
    auto now = Clock::now();
    if (now - last_ < interval_) return;
    last_ = now;
    report(fraction);
  }

  // Report now (stage boundaries); also polls for cancel.
  void report(double fraction) {
    if (callback_ && !callback_(begin_ + (end_ - begin_) * fraction)) throw Canceled();
  }

 private:
  using Clock = std::chrono::steady_clock;
  Callback callback_;
  std::chrono::milliseconds interval_;
  Clock::time_point last_;
  std::uint32_t ticks_ = 0;
  double begin_ = 0.0, end_ = 1.0;
};

}  // namespace optimaltin
