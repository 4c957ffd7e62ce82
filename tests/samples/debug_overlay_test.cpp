// SPDX-License-Identifier: MIT
// The evaluation's debug overlay (samples/render/DebugOverlay.h): lines land where the
// renderer's camera puts them, worked out by hand for a camera at the origin looking down
// -Z with a 60 degree vertical field of view, and lines behind the camera are cut or left
// out.
#include <gtest/gtest.h>

#include "samples/render/DebugOverlay.h"

namespace ctsamples {
namespace {

constexpr int kWidth = 160;
constexpr int kHeight = 120;
const RenderCamera kCamera{Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, -1), 60};
constexpr OverlayColour kRed{255, 0, 0};

Image blank() {
  Image image;
  image.width = kWidth;
  image.height = kHeight;
  image.rgb.assign(static_cast<size_t>(kWidth) * kHeight * 3, 0);
  return image;
}

bool lit(const Image& image, int x, int y) {
  return image.rgb[(static_cast<size_t>(y) * kWidth + x) * 3] == 255;
}

int litPixels(const Image& image) {
  int n = 0;
  for (int y = 0; y < kHeight; ++y)
    for (int x = 0; x < kWidth; ++x) n += lit(image, x, y);
  return n;
}

TEST(DebugOverlay, AHorizontalLineAheadSpansWhatItsLengthSays) {
  // x = +-1 m at 5 m: ndc +-1 / (5 tan 30 * 4/3) = +-0.2598, pixels 59.2 .. 100.3 on the
  // row through the centre (59.5, rounded to 60).
  Image image = blank();
  DebugOverlay overlay;
  overlay.line(Eigen::Vector3d(-1, 0, -5), Eigen::Vector3d(1, 0, -5), kRed);
  drawOverlay(image, kCamera, overlay);
  EXPECT_TRUE(lit(image, 60, 60));
  EXPECT_TRUE(lit(image, 80, 60));
  EXPECT_TRUE(lit(image, 100, 60));
  EXPECT_FALSE(lit(image, 57, 60));
  EXPECT_FALSE(lit(image, 103, 60));
  EXPECT_FALSE(lit(image, 80, 55));
  EXPECT_EQ(litPixels(image), 42);  // one pixel per column from 59 to 100
}

TEST(DebugOverlay, LinesBehindTheCameraAreCutOrLeftOut) {
  Image image = blank();
  DebugOverlay overlay;
  overlay.line(Eigen::Vector3d(-1, 0, 5), Eigen::Vector3d(1, 0, 5), kRed);  // behind
  drawOverlay(image, kCamera, overlay);
  EXPECT_EQ(litPixels(image), 0);
  // From behind the camera to 5 m ahead, 1 m below: only the part ahead shows, reaching
  // the bottom edge and ending at the point's pixel, y = (1 + 0.3464) * 60 - 0.5 = 80.3.
  overlay.lines.clear();
  overlay.line(Eigen::Vector3d(0, -1, 5), Eigen::Vector3d(0, -1, -5), kRed);
  drawOverlay(image, kCamera, overlay);
  EXPECT_TRUE(lit(image, 80, 80));
  EXPECT_TRUE(lit(image, 80, kHeight - 1));
  EXPECT_FALSE(lit(image, 80, 78));
}

TEST(DebugOverlay, ShapesAreMadeOfLines) {
  DebugOverlay overlay;
  overlay.sphere(Eigen::Vector3d(0, 0, -5), 0.5, kRed, 16);
  EXPECT_EQ(overlay.lines.size(), 48u);
  for (const OverlayLine& l : overlay.lines) {
    EXPECT_NEAR((l.from - Eigen::Vector3d(0, 0, -5)).norm(), 0.5, 1e-12);
    EXPECT_NEAR((l.to - Eigen::Vector3d(0, 0, -5)).norm(), 0.5, 1e-12);
  }
  overlay.lines.clear();
  overlay.cross(Eigen::Vector3d(1, 2, 3), 0.25, kRed);
  ASSERT_EQ(overlay.lines.size(), 3u);
  EXPECT_TRUE(overlay.lines[1].from.isApprox(Eigen::Vector3d(1, 1.75, 3)));
  overlay.lines.clear();
  overlay.polyline({Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY()},
                   kRed);
  EXPECT_EQ(overlay.lines.size(), 2u);
}

}  // namespace
}  // namespace ctsamples
