// SPDX-License-Identifier: MIT
// The samples' renderer: a box in front of the camera, the sky beside it, the target
// sphere in front of the box and behind it, a moved box after updateTransforms, and a PNG
// written and read back through libpng.
#include <gtest/gtest.h>
#include <png.h>
#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <string>

#include "samples/common/PrimitiveMeshes.h"
#include "samples/render/SceneRenderer.h"

namespace ctsamples {
namespace {

constexpr int kWidth = 160;
constexpr int kHeight = 120;

// A 2 m green cube 6 m in front of a camera at the origin looking down -Z.
SceneGeometry greenBoxAhead() {
  SceneGeometry geometry;
  GeometryMesh mesh;
  mesh.key = "box";
  mesh.data = makeUnitBox();
  mesh.localBounds = mesh.data.bounds();
  geometry.meshes.push_back(mesh);
  GeometryInstance box;
  box.name = "box";
  box.mesh = 0;
  box.color = {0.1f, 0.8f, 0.1f};
  geometry.instances.push_back(box);
  geometry.setTransform(0, objectTransform(Vec3(0, 0, -6), Vec3::Zero(), Vec3::Constant(2)));
  return geometry;
}

struct Rgb {
  int r, g, b;
};

Rgb at(const Image& image, int x, int y) {
  const uint8_t* p = &image.rgb[(static_cast<size_t>(y) * image.width + x) * 3];
  return {p[0], p[1], p[2]};
}

const RenderCamera kCamera{Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, -1), 60};
// Somewhere the target cannot be: its radius 0 draws nothing.
const Eigen::Vector3d kNoTarget(0, 0, 0);

TEST(SceneRenderer, BoxAtTheCentreSkyInTheTopCorner) {
  const SceneRenderer renderer(greenBoxAhead());
  ASSERT_TRUE(renderer.ok()) << renderer.error();
  const Image image = renderer.render(kCamera, kNoTarget, 0, kWidth, kHeight);
  ASSERT_EQ(image.width, kWidth);
  ASSERT_EQ(image.height, kHeight);
  ASSERT_EQ(image.rgb.size(), static_cast<size_t>(kWidth * kHeight * 3));

  const Rgb centre = at(image, kWidth / 2, kHeight / 2);
  EXPECT_GT(centre.g, centre.r + 60) << "the box is green";
  EXPECT_GT(centre.g, centre.b + 60);
  const Rgb corner = at(image, 0, 0);
  EXPECT_GT(corner.b, corner.r) << "the sky is blue";
  EXPECT_GT(corner.b, 150);
  const Rgb bottom = at(image, 0, kHeight - 1);
  EXPECT_GT(bottom.r, bottom.b) << "below the horizon is the warmer ground gradient";
}

TEST(SceneRenderer, BoxCoversWhatItsSizeSays) {
  // The cube's front face at z = -5 spans +-1 m: +-11.3 degrees of the 60 degree field,
  // so about 0.346 of the height, centred.
  const SceneRenderer renderer(greenBoxAhead());
  const Image image = renderer.render(kCamera, kNoTarget, 0, kWidth, kHeight);
  int greenRows = 0;
  for (int y = 0; y < kHeight; ++y) {
    const Rgb p = at(image, kWidth / 2, y);
    if (p.g > p.r + 60 && p.g > p.b + 60) ++greenRows;
  }
  const double expected = kHeight * (1.0 / 5.0) / std::tan(30.0 * 3.14159265358979 / 180.0);
  EXPECT_NEAR(greenRows, expected, 2.0);
}

TEST(SceneRenderer, VisibleTargetIsRed) {
  const SceneRenderer renderer(greenBoxAhead());
  // Between the camera and the box, up and to the right of the centre.
  const Eigen::Vector3d target(0.6, 0.4, -3);
  const Image image = renderer.render(kCamera, target, 0.3, kWidth, kHeight);
  const double focal = (kHeight / 2.0) / std::tan(30.0 * 3.14159265358979 / 180.0);
  const int x = static_cast<int>(kWidth / 2.0 + focal * 0.6 / 3.0);
  const int y = static_cast<int>(kHeight / 2.0 - focal * 0.4 / 3.0);
  const Rgb p = at(image, x, y);
  EXPECT_GT(p.r, 150);
  EXPECT_GT(p.r, p.g + 100);
  EXPECT_GT(p.r, p.b + 100);
  const Rgb centre = at(image, kWidth / 2, kHeight / 2);
  EXPECT_GT(centre.g, centre.r + 60) << "the box around it stays green";
}

TEST(SceneRenderer, HiddenTargetShowsAsATint) {
  const SceneRenderer renderer(greenBoxAhead());
  const Image plain = renderer.render(kCamera, kNoTarget, 0, kWidth, kHeight);
  // Right behind the box, so it is hidden in full.
  const Image hidden = renderer.render(kCamera, Eigen::Vector3d(0, 0, -9), 0.6, kWidth, kHeight);
  const Rgb before = at(plain, kWidth / 2, kHeight / 2);
  const Rgb after = at(hidden, kWidth / 2, kHeight / 2);
  EXPECT_GT(after.r, before.r + 20) << "tinted red";
  EXPECT_LT(after.g, before.g) << "over the box, which stays in front";
  // Away from the target nothing changes.
  const Rgb cornerBefore = at(plain, 2, 2);
  const Rgb cornerAfter = at(hidden, 2, 2);
  EXPECT_EQ(cornerBefore.r, cornerAfter.r);
  EXPECT_EQ(cornerBefore.g, cornerAfter.g);
  EXPECT_EQ(cornerBefore.b, cornerAfter.b);
}

TEST(SceneRenderer, UpdateTransformsMovesTheBox) {
  SceneGeometry geometry = greenBoxAhead();
  SceneRenderer renderer(geometry);
  // Moved 2 m up: the centre now sees the horizon, and the box appears above it.
  geometry.setTransform(0, objectTransform(Vec3(0, 2, -6), Vec3::Zero(), Vec3::Constant(2)));
  renderer.updateTransforms(geometry);
  ASSERT_TRUE(renderer.ok()) << renderer.error();
  const Image image = renderer.render(kCamera, kNoTarget, 0, kWidth, kHeight);
  const Rgb centre = at(image, kWidth / 2, kHeight / 2);
  EXPECT_LT(centre.g, centre.r + 30) << "no box at the centre any more";
  const double focal = (kHeight / 2.0) / std::tan(30.0 * 3.14159265358979 / 180.0);
  const Rgb above = at(image, kWidth / 2, static_cast<int>(kHeight / 2.0 - focal * 2.0 / 5.0));
  EXPECT_GT(above.g, above.r + 60) << "the box is where it moved to";
}

TEST(SceneRenderer, ChangedInstancesAreRebuilt) {
  SceneGeometry geometry = greenBoxAhead();
  SceneRenderer renderer(geometry);
  GeometryInstance second = geometry.instances[0];
  second.color = {0.8f, 0.1f, 0.8f};
  geometry.instances.push_back(second);
  geometry.setTransform(1, objectTransform(Vec3(0, 0, -3), Vec3::Zero(), Vec3::Constant(1)));
  renderer.updateTransforms(geometry);
  ASSERT_TRUE(renderer.ok()) << renderer.error();
  const Rgb centre =
      at(renderer.render(kCamera, kNoTarget, 0, kWidth, kHeight), kWidth / 2, kHeight / 2);
  EXPECT_GT(centre.r, centre.g + 40) << "the new magenta box is in front";
  EXPECT_GT(centre.b, centre.g + 40);
}

TEST(SceneRenderer, CameraInsideTheBoxIsTinted) {
  const SceneRenderer renderer(greenBoxAhead());
  const RenderCamera inside{Eigen::Vector3d(0, 0, -6), Eigen::Vector3d(0, 0, -7), 60};
  const Rgb centre = at(renderer.render(inside, kNoTarget, 0, 32, 24), 16, 12);
  EXPECT_GT(centre.r, centre.g) << "back faces are tinted purple";
  EXPECT_GT(centre.b, centre.g);
}

TEST(WritePng, RoundTripsThroughLibpng) {
  const SceneRenderer renderer(greenBoxAhead());
  const Image image = renderer.render(kCamera, Eigen::Vector3d(0.6, 0.4, -3), 0.3, 37, 23);
  char path[] = "/tmp/cinetrack_render_test_XXXXXX";
  const int fd = mkstemp(path);
  ASSERT_GE(fd, 0);
  close(fd);
  ASSERT_TRUE(writePng(path, image));

  // The IHDR chunk first, with the size, 8-bit depth and RGB colour type.
  std::FILE* file = std::fopen(path, "rb");
  ASSERT_NE(file, nullptr);
  unsigned char header[33];
  const size_t got = std::fread(header, 1, sizeof header, file);
  std::fclose(file);
  ASSERT_EQ(got, sizeof header);
  EXPECT_EQ(png_sig_cmp(header, 0, 8), 0);
  EXPECT_EQ(std::memcmp(header + 12, "IHDR", 4), 0);
  auto be32 = [&](int offset) {
    return (uint32_t(header[offset]) << 24) | (uint32_t(header[offset + 1]) << 16) |
           (uint32_t(header[offset + 2]) << 8) | uint32_t(header[offset + 3]);
  };
  EXPECT_EQ(be32(16), 37u);
  EXPECT_EQ(be32(20), 23u);
  EXPECT_EQ(header[24], 8);  // bit depth
  EXPECT_EQ(header[25], 2);  // colour type RGB

  // And every pixel back as written.
  png_image read;
  std::memset(&read, 0, sizeof read);
  read.version = PNG_IMAGE_VERSION;
  ASSERT_NE(png_image_begin_read_from_file(&read, path), 0) << read.message;
  read.format = PNG_FORMAT_RGB;
  std::vector<uint8_t> pixels(PNG_IMAGE_SIZE(read));
  ASSERT_NE(png_image_finish_read(&read, nullptr, pixels.data(), 0, nullptr), 0) << read.message;
  EXPECT_EQ(pixels, image.rgb);
  std::remove(path);
}

TEST(WritePng, RefusesInconsistentImagesAndBadPaths) {
  Image empty;
  EXPECT_FALSE(writePng("/tmp/cinetrack_render_test_empty.png", empty));
  Image wrongSize;
  wrongSize.width = 4;
  wrongSize.height = 4;
  wrongSize.rgb.assign(10, 0);
  EXPECT_FALSE(writePng("/tmp/cinetrack_render_test_wrong.png", wrongSize));
  Image fine;
  fine.width = 2;
  fine.height = 2;
  fine.rgb.assign(12, 128);
  EXPECT_FALSE(writePng("/nonexistent-folder/x.png", fine));
}

}  // namespace
}  // namespace ctsamples
