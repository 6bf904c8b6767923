// PNG for the CLI (libpng): files written atomically (the file appears complete or not at
// all), or the encoded bytes in memory (images embedded in `loadkit view`'s page).
//
//   cli::write_png("out/frame.png", rgb, 300, 300, 3);   // channels: 1 gray, 3 RGB
//   std::string png = cli::encode_png(rgb, 300, 300, 3);
//
// encode_png encodes in memory; write_png then writes it with engine::write_file_atomic
// (NAME.tmp, fsync, rename). Both throw cli::Error with a one-line message.
#pragma once

#include <cstdint>
#include <string>

namespace cli {

std::string encode_png(const std::uint8_t* pixels, int width, int height, int channels);
void write_png(const std::string& path, const std::uint8_t* pixels, int width, int height,
               int channels);

}  // namespace cli
