/* SPDX-License-Identifier: MIT */
#pragma once
// Progress of long runs on stderr. On a terminal, one line redrawn in place (a bar, the
// share done, what runs now and the time left); otherwise, so logs stay readable, a plain
// line every few seconds and one at the end.

#include <chrono>
#include <cstdint>
#include <string>

namespace ctsamples {

class ProgressBar {
 public:
  explicit ProgressBar(uint64_t totalUnits);
  ~ProgressBar();
  ProgressBar(const ProgressBar&) = delete;
  ProgressBar& operator=(const ProgressBar&) = delete;

  // done units so far (of the total), and a label for what is running.
  void update(uint64_t done, const std::string& label);
  // Ends the line (terminal) or prints the last line.
  void finish();

 private:
  void draw(bool force);

  uint64_t total_;
  uint64_t done_ = 0;
  std::string label_;
  bool terminal_;
  bool finished_ = false;
  std::chrono::steady_clock::time_point start_, lastDraw_;
};

}  // namespace ctsamples
