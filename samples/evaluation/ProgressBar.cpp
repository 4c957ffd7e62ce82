// SPDX-License-Identifier: MIT
#include "samples/evaluation/ProgressBar.h"

#include <unistd.h>

#include <algorithm>
#include <cstdio>

namespace ctsamples {
namespace {

std::string formatDuration(double seconds) {
  const long s = static_cast<long>(seconds + 0.5);
  char text[32];
  if (s >= 3600)
    std::snprintf(text, sizeof text, "%ldh%02ldm", s / 3600, (s / 60) % 60);
  else
    std::snprintf(text, sizeof text, "%ldm%02lds", s / 60, s % 60);
  return text;
}

}  // namespace

ProgressBar::ProgressBar(uint64_t totalUnits)
    : total_(std::max<uint64_t>(totalUnits, 1)),
      terminal_(isatty(fileno(stderr)) != 0),
      start_(std::chrono::steady_clock::now()),
      lastDraw_(start_) {}

ProgressBar::~ProgressBar() {
  finish();
}

void ProgressBar::update(uint64_t done, const std::string& label) {
  done_ = std::min(done, total_);
  label_ = label;
  draw(false);
}

void ProgressBar::finish() {
  if (finished_) return;
  finished_ = true;
  draw(true);
  if (terminal_) std::fputc('\n', stderr);
  std::fflush(stderr);
}

void ProgressBar::draw(bool force) {
  const auto now = std::chrono::steady_clock::now();
  const double sinceDraw = std::chrono::duration<double>(now - lastDraw_).count();
  // A terminal redraws a few times a second; a log gets a line every 10 s.
  if (!force && sinceDraw < (terminal_ ? 0.2 : 10.0)) return;
  lastDraw_ = now;
  const double share = static_cast<double>(done_) / static_cast<double>(total_);
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  const std::string left =
      done_ > 0 ? formatDuration(elapsed * (1.0 - share) / share) : std::string("?");
  if (terminal_) {
    constexpr int kWidth = 30;
    const int filled = static_cast<int>(share * kWidth);
    std::string bar(static_cast<size_t>(filled), '=');
    bar.resize(kWidth, ' ');
    std::fprintf(stderr, "\r[%s] %3.0f%%  %s  elapsed %s, left %s\x1b[K", bar.c_str(),
                 100.0 * share, label_.c_str(), formatDuration(elapsed).c_str(), left.c_str());
  } else {
    std::fprintf(stderr, "progress %3.0f%%  %s  elapsed %s, left %s\n", 100.0 * share,
                 label_.c_str(), formatDuration(elapsed).c_str(), left.c_str());
  }
  std::fflush(stderr);
}

}  // namespace ctsamples
