#pragma once
// 8-bit mono picture files for the replay source and pelletctl camera-grab: binary PGM (P5, a
// pure parser, fuzzable) and PNG (OpenCV, inside image_files.cpp only).
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "hal/camera/camera_frame.h"

namespace pelletcell::camera {

// A binary PGM ("P5", maxval 1..255, '#' comments in the header) -> width, height, pixels
// (scaled to 0..255 when maxval < 255). FileFormatError naming `source` and what is wrong.
CameraFrame parse_pgm(std::span<const std::uint8_t> bytes, const std::string& source = "pgm");
std::vector<std::uint8_t> encode_pgm(const CameraFrame& frame);

// By extension (.pgm or .png, any case). read: FileFormatError for an unreadable or non-8-bit
// file; colour PNGs are converted to mono. write: FileFormatError if it cannot be written.
CameraFrame read_image_file(const std::string& path);
void write_image_file(const std::string& path, const CameraFrame& frame);

// The .pgm/.png files directly in `directory`, sorted by name. FileFormatError if it is not a
// readable directory.
std::vector<std::string> list_image_files(const std::string& directory);

}  // namespace pelletcell::camera
