// PGM parsing against hand-written files, PNG and PGM written and read back, bad files refused
// with the file named, and a randomized mutation loop over the PGM parser.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <random>

#include "core/common/error.h"
#include "hal/camera/image_files.h"
#include "tests/camera/temp_dir.h"

using namespace pelletcell;
using namespace pelletcell::camera;
using Catch::Matchers::Contains;

namespace {
std::vector<std::uint8_t> bytes_of(const std::string& text) { return {text.begin(), text.end()}; }

CameraFrame gradient(int width, int height) {
  CameraFrame frame;
  frame.width = width;
  frame.height = height;
  for (int v = 0; v < height; ++v)
    for (int u = 0; u < width; ++u) frame.pixels.push_back(static_cast<std::uint8_t>((u * 11 + v * 37) % 256));
  return frame;
}
}  // namespace

TEST_CASE("a hand-written binary PGM with a comment parses to its pixels", "[camera][files]") {
  std::vector<std::uint8_t> file = bytes_of("P5\n# from a test\n3 2\n255\n");
  for (std::uint8_t p : {0, 10, 20, 200, 254, 255}) file.push_back(p);
  const CameraFrame frame = parse_pgm(file);
  CHECK(frame.width == 3);
  CHECK(frame.height == 2);
  CHECK(frame.pixels == std::vector<std::uint8_t>{0, 10, 20, 200, 254, 255});
  CHECK(frame.at(0, 1) == 200);
}

TEST_CASE("a PGM with maxval below 255 is scaled to the full range", "[camera][files]") {
  std::vector<std::uint8_t> file = bytes_of("P5 2 2 15\n");
  for (std::uint8_t p : {0, 5, 15, 20}) file.push_back(p);
  const CameraFrame frame = parse_pgm(file);
  CHECK(frame.pixels == std::vector<std::uint8_t>{0, 85, 255, 255});  // 5/15 of 255 = 85; 20 clamps to maxval
}

TEST_CASE("bad PGM files are refused naming the source and the fault", "[camera][files]") {
  const auto error = [](const std::string& text) {
    try {
      parse_pgm(bytes_of(text), "frame.pgm");
    } catch (const FileFormatError& e) {
      return std::string(e.what());
    }
    return std::string("(parsed)");
  };
  CHECK_THAT(error("P2 1 1 255\n7"), Contains("frame.pgm") && Contains("P5"));
  CHECK_THAT(error(""), Contains("P5"));
  CHECK_THAT(error("P5 0 1 255\n"), Contains("size 0 x 1"));
  CHECK_THAT(error("P5 20000 1 255\n"), Contains("size 20000 x 1"));
  CHECK_THAT(error("P5 1 1 65535\n\x01\x02"), Contains("maxval 65535"));
  CHECK_THAT(error("P5 2 2 255\nabc"), Contains("3 pixel bytes for 2 x 2"));
  CHECK_THAT(error("P5 2 x 255\n"), Contains("expected the height"));
  CHECK_THAT(error("P5 2 2 255"), Contains("no whitespace after maxval"));
  CHECK_THAT(error("P5 99999999 2 255\n"), Contains("too many digits"));
}

TEST_CASE("PGM and PNG files are written and read back bit for bit", "[camera][files]") {
  const test::TempDir dir("camera-files");
  const CameraFrame frame = gradient(33, 21);
  for (const char* name : {"a.pgm", "b.png", "C.PNG"}) {
    const std::string path = dir.path() + "/" + name;
    write_image_file(path, frame);
    const CameraFrame back = read_image_file(path);
    CHECK(back.width == 33);
    CHECK(back.height == 21);
    CHECK(back.pixels == frame.pixels);
  }
  CHECK(list_image_files(dir.path()) ==
        std::vector<std::string>{dir.path() + "/C.PNG", dir.path() + "/a.pgm", dir.path() + "/b.png"});
}

TEST_CASE("unreadable or unsupported picture files are refused by name", "[camera][files]") {
  const test::TempDir dir("camera-bad-files");
  const std::string text = dir.path() + "/not-a.png";
  std::ofstream(text) << "hello";
  CHECK_THROWS_WITH(read_image_file(text), Contains("not-a.png"));
  CHECK_THROWS_WITH(read_image_file(dir.path() + "/missing.pgm"), Contains("missing.pgm") && Contains("cannot be read"));
  CHECK_THROWS_WITH(read_image_file(dir.path() + "/frame.jpg"), Contains("not a .pgm or .png"));
  CHECK_THROWS_WITH(write_image_file(dir.path() + "/frame.bmp", gradient(2, 2)), Contains("write .pgm or .png"));
  CHECK_THROWS_WITH(write_image_file(dir.path() + "/no/such/dir/f.png", gradient(2, 2)), Contains("f.png"));
  CHECK_THROWS_WITH(list_image_files(dir.path() + "/nowhere"), Contains("not a directory"));
}

TEST_CASE("random mutations of a PGM parse or fail with FileFormatError", "[camera][files][fuzz]") {
  std::vector<std::uint8_t> good = bytes_of("P5\n# c\n4 3\n255\n");
  for (int i = 0; i < 12; ++i) good.push_back(static_cast<std::uint8_t>(i * 20));
  std::mt19937 random(7);
  int parsed = 0, refused = 0;
  for (int round = 0; round < 20000; ++round) {
    std::vector<std::uint8_t> bytes = good;
    for (int f = 0; f < 1 + round % 3; ++f) {
      bytes[std::uniform_int_distribution<std::size_t>(0, bytes.size() - 1)(random)] =
          static_cast<std::uint8_t>(std::uniform_int_distribution<int>(0, 255)(random));
    }
    bytes.resize(std::uniform_int_distribution<std::size_t>(bytes.size() / 2, bytes.size())(random));
    try {
      const CameraFrame frame = parse_pgm(bytes);
      ++parsed;
      REQUIRE(frame.pixels.size() == static_cast<std::size_t>(frame.width) * static_cast<std::size_t>(frame.height));
    } catch (const FileFormatError&) {
      ++refused;
    }
  }
  CHECK(parsed > 0);
  CHECK(refused > 0);
}
