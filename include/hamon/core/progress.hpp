#pragma once
/// \file
/// Progress reporting for long work (training, evaluation, rendering).
/// Algorithms take a `Progress` callback; example apps pass a TerminalProgressBar.
#include <chrono>
#include <cstddef>
#include <cstdio>
#include <functional>
#include <string>
#include <string_view>

namespace hamon {

/// Called with (done, total, stage). May be empty: algorithms then report nothing.
using Progress = std::function<void(std::size_t done, std::size_t total, std::string_view stage)>;

inline void report(const Progress& p, std::size_t done, std::size_t total, std::string_view stage) {
  if (p) p(done, total, stage);
}

/// A one-line progress bar on a terminal stream, redrawn at most 10 times a
/// second; when the stream is not a terminal it prints a line per 10 %.
class TerminalProgressBar {
 public:
  explicit TerminalProgressBar(std::FILE* out = stderr, int width = 30) : out_(out), width_(width) {}

  void operator()(std::size_t done, std::size_t total, std::string_view stage) {
    const auto now = std::chrono::steady_clock::now();
    const bool finished = total > 0 && done >= total;
    if (std::string(stage) != stage_) {
      stage_ = std::string(stage);
      last_decile_ = -1;
      start_ = now;
    }
    const double frac = total ? double(done) / double(total) : 0.0;
    const int decile = int(frac * 10);
    if (!finished && now - last_draw_ < std::chrono::milliseconds(100) && decile == last_decile_) return;
    last_draw_ = now;
    const double secs = std::chrono::duration<double>(now - start_).count();
    if (is_tty()) {
      const int filled = int(frac * width_);
      std::fprintf(out_, "\r%-24.24s [%s%s] %zu/%zu %.1fs", stage_.c_str(), std::string(filled, '#').c_str(),
                   std::string(width_ - filled, '.').c_str(), done, total, secs);
      if (finished) std::fputc('\n', out_);
    } else if (decile != last_decile_ || finished) {
      std::fprintf(out_, "%s: %zu/%zu (%d%%) %.1fs\n", stage_.c_str(), done, total, int(frac * 100), secs);
    }
    last_decile_ = decile;
    std::fflush(out_);
  }

 private:
  bool is_tty() const;
  std::FILE* out_;
  int width_;
  std::string stage_;
  int last_decile_ = -1;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now(), last_draw_{};
};

}  // namespace hamon

#include <unistd.h>
inline bool hamon::TerminalProgressBar::is_tty() const { return ::isatty(::fileno(out_)) != 0; }
