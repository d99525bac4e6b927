// Image headers read before decoding (issue 19): a PNG or PGM claiming more cells than the grid
// limit is refused by size, naming the file, before OpenCV allocates it; readers of label, mask
// and terrain images use the same check.
#include "latnav/io/ImageHeader.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "PngHeader.hpp"

namespace latnav::io {
namespace {

namespace fs = std::filesystem;

using testing::pngHeader;
const auto writeFile = testing::writeTempFile;

TEST(ImageHeader, PngAndPgmSizesComeFromTheHeader) {
  const auto png = imageHeaderSize(pngHeader(640, 480));
  ASSERT_TRUE(png);
  EXPECT_EQ(png->width, 640);
  EXPECT_EQ(png->height, 480);
  const std::string pgm = "P5\n# a comment\n 1200 800\n255\n";
  const auto p = imageHeaderSize({pgm.begin(), pgm.end()});
  ASSERT_TRUE(p);
  EXPECT_EQ(p->width, 1200);
  EXPECT_EQ(p->height, 800);
  const std::string bad = "P5\n600 1e308\n255\n";
  EXPECT_EQ(imageHeaderSize({bad.begin(), bad.end()})->width, -1);
  const std::string jpeg = "\xff\xd8\xff\xe0";
  EXPECT_FALSE(imageHeaderSize({jpeg.begin(), jpeg.end()}));
}

TEST(ImageHeader, AHugeImageIsRefusedBySizeBeforeDecoding) {
  const std::string huge = writeFile("huge.png", pngHeader(100000, 100000));
  const auto s = checkImageFileSize(huge);
  ASSERT_FALSE(s);
  EXPECT_NE(s.error().message.find(huge + ": the image is "), std::string::npos) << s.error().message;
  EXPECT_NE(s.error().message.find("100000 x 100000"), std::string::npos) << s.error().message;
  EXPECT_TRUE(checkImageFileSize(writeFile("small.png", pngHeader(64, 48))));
  EXPECT_TRUE(checkImageFileSize("/nonexistent/latnav.png"));  // the decoder reports it
  fs::remove(huge);
}

}  // namespace
}  // namespace latnav::io
