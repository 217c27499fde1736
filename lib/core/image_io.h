// SPDX-License-Identifier: AGPL-3.0-or-later
// Image files: EXR (OpenEXR), PNG (libpng), JPEG (libjpeg-turbo), WebP (libwebp) and Radiance
// HDR (read here). The only file that includes those libraries' headers.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "core/status.h"

namespace probebake {

// A float image with named channels, row-major, channel-interleaved, row 0 at the top.
struct Image {
  int width = 0, height = 0;
  std::vector<std::string> channels;
  std::vector<bool> half;  // per channel: store as half (true) or float (false)
  std::vector<float> pixels;
  std::vector<std::pair<std::string, std::string>> attributes;  // string metadata
};

// Writes `image` as a ZIP-compressed OpenEXR file to `temporary`, reads it back to verify (a
// full disk can leave a short file behind a finished write), and syncs it. The caller renames
// it into place. Errors name `target`, the file the user asked for.
Status writeExrTemporary(const Image& image, const std::string& temporary,
                         const std::string& target);

// A tone-mapped 8-bit sRGB PNG preview of an image's R, G, B channels, for a README or a quick
// look: exposure scales the 99th-percentile luminance to 1, then clamp and sRGB encoding.
// Deterministic. Written to `temporary` and synced; errors name `target`.
Status writePngPreviewTemporary(const Image& image, const std::string& temporary,
                                const std::string& target);

// Reads an OpenEXR (R, G, B by name; else Y; else its first channels) or Radiance RGBE (.hdr,
// -Y H +X W) image as linear float RGB, row 0 at the top. Other formats are refused, by name.
Status readRgbImage(const std::string& path, int* width, int* height, std::vector<float>* rgb);

// Decodes an encoded material texture (PNG, JPEG or WebP, recognised by its signature) into 8-bit
// RGBA as stored: colour stays sRGB-encoded, alpha unassociated; grey and grey+alpha images
// are expanded. Textures larger than 8192 x 8192 (256 MiB decoded) are refused.
Status decodeTextureImage(const std::vector<unsigned char>& bytes, int* width, int* height,
                          std::vector<uint8_t>* rgba);

}  // namespace probebake
