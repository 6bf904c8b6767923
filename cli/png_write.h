// PNG writing for the CLI (libpng), atomic: the file appears complete or not at all.
//
//   cli::write_png("out/frame.png", rgb, 300, 300, 3);   // channels: 1 gray, 3 RGB
//
// Writes NAME.tmp, then renames it to NAME. Throws cli::Error with a one-line message.
#pragma once

#include <cstdint>
#include <string>

namespace cli {

void write_png(const std::string& path, const std::uint8_t* pixels, int width, int height,
               int channels);

}  // namespace cli
