// SPDX-License-Identifier: AGPL-3.0-or-later
#include "core/image_io.h"

#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <ImfOutputFile.h>
#include <ImfStringAttribute.h>
#include <half.h>
#include <png.h>
#include <webp/decode.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <exception>
#include <fstream>
#include <iterator>
#include <memory>
#include <stdexcept>

// jpeglib.h needs FILE and size_t declared before it.
#include <jpeglib.h>

#include "core/atomic_file.h"
#include "probebake/constants.h"

namespace probebake {
namespace {

constexpr int kMaxTextureSide = 8192;
constexpr int64_t kMaxImagePixels = int64_t(1) << 28;

// A library's message on one line: newlines become spaces.
std::string oneLine(std::string s) {
  for (char& c : s)
    if (c == '\n' || c == '\r') c = ' ';
  return s;
}

// An environment map of w x h: at most kMaxImagePixels.
Status imageSizeProblem(const std::string& path, int64_t w, int64_t h) {
  if (w > 0 && h > 0 && w * h <= kMaxImagePixels) return Status::ok();
  return {ErrorCode::kBadInput, path + ": image size " + std::to_string(w) + "x" + std::to_string(h) + " is not usable"};
}

Status textureSizeProblem(int64_t w, int64_t h, int channels) {
  if (w > 0 && h > 0 && w <= kMaxTextureSide && h <= kMaxTextureSide) return Status::ok();
  return {ErrorCode::kBadInput, "image of " + std::to_string(w) + "x" + std::to_string(h) + "x" +
                                    std::to_string(channels) + " is not usable"};
}

// ---- PNG (libpng): errors come back through longjmp with their message, never on stderr.

struct PngState {
  const unsigned char* data;
  size_t size, at = 0;
  char message[256] = {};
};

void pngError(png_structp png, png_const_charp msg) {
  auto* s = static_cast<PngState*>(png_get_error_ptr(png));
  std::snprintf(s->message, sizeof s->message, "%s", msg);
  png_longjmp(png, 1);
}

void pngWarning(png_structp, png_const_charp) {}

void pngRead(png_structp png, png_bytep out, png_size_t n) {
  auto* s = static_cast<PngState*>(png_get_io_ptr(png));
  if (n > s->size - s->at) png_error(png, "the PNG data ends early");
  std::memcpy(out, s->data + s->at, n);
  s->at += n;
}

// Decodes into 8-bit RGBA, as stored: no gamma conversion, 16-bit scaled to 8 with rounding.
Status decodePng(const std::vector<unsigned char>& bytes, int* width, int* height,
                 std::vector<uint8_t>* rgba) {
  PngState state{bytes.data(), bytes.size()};
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &state, pngError, pngWarning);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (!info) {
    png_destroy_read_struct(&png, nullptr, nullptr);
    return {ErrorCode::kInternal, "libpng cannot start a read"};
  }
  std::vector<png_bytep> rows;  // sized before any longjmp can skip its destructor's work
  png_uint_32 w = 0, h = 0;
  bool too_large = false;
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_read_struct(&png, &info, nullptr);
    return {ErrorCode::kBadInput, std::string("cannot decode: ") + oneLine(state.message)};
  }
  png_set_read_fn(png, &state, pngRead);
  png_set_user_limits(png, kMaxTextureSide, kMaxTextureSide);
  png_read_info(png, info);
  w = png_get_image_width(png, info);
  h = png_get_image_height(png, info);
  if (textureSizeProblem(w, h, 4).isOk()) {
    const int type = png_get_color_type(png, info);
    if (png_get_bit_depth(png, info) == 16) png_set_scale_16(png);
    if (type == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(png);
    if (type == PNG_COLOR_TYPE_GRAY && png_get_bit_depth(png, info) < 8)
      png_set_expand_gray_1_2_4_to_8(png);
    if (png_get_valid(png, info, PNG_INFO_tRNS)) png_set_tRNS_to_alpha(png);
    if (type == PNG_COLOR_TYPE_GRAY || type == PNG_COLOR_TYPE_GRAY_ALPHA) png_set_gray_to_rgb(png);
    png_set_filler(png, 0xFF, PNG_FILLER_AFTER);  // no-op where alpha is there
    png_set_interlace_handling(png);
    png_read_update_info(png, info);
    rgba->assign(size_t(w) * size_t(h) * 4, 0);
    rows.resize(h);
    for (png_uint_32 y = 0; y < h; ++y) rows[y] = rgba->data() + size_t(y) * size_t(w) * 4;
    png_read_image(png, rows.data());
  } else {
    too_large = true;
  }
  png_destroy_read_struct(&png, &info, nullptr);
  if (too_large) return textureSizeProblem(w, h, 4);
  *width = int(w);
  *height = int(h);
  return Status::ok();
}

// ---- JPEG (libjpeg-turbo): the same, with a bound on progressive scans (a file of thousands
// of tiny scans otherwise decodes for minutes).

struct JpegError {
  jpeg_error_mgr mgr;
  std::jmp_buf jump;
  char message[JMSG_LENGTH_MAX] = {};
};

void jpegErrorExit(j_common_ptr cinfo) {
  auto* e = reinterpret_cast<JpegError*>(cinfo->err);
  (*cinfo->err->format_message)(cinfo, e->message);
  std::longjmp(e->jump, 1);
}

void jpegQuiet(j_common_ptr) {}

// libjpeg takes damaged data (a file cut short, a bad Huffman code) as a warning and decodes
// grey in its place: taken here as the error it is.
void jpegWarningIsError(j_common_ptr cinfo, int level) {
  if (level < 0) jpegErrorExit(cinfo);
}

void jpegScanLimit(j_common_ptr cinfo) {
  auto* d = reinterpret_cast<j_decompress_ptr>(cinfo);
  if (d->is_decompressor && d->input_scan_number > 500) {
    std::snprintf(reinterpret_cast<JpegError*>(cinfo->err)->message, JMSG_LENGTH_MAX,
                  "more than 500 progressive scans");
    std::longjmp(reinterpret_cast<JpegError*>(cinfo->err)->jump, 1);
  }
}

Status decodeJpeg(const std::vector<unsigned char>& bytes, int* width, int* height,
                  std::vector<uint8_t>* rgba) {
  jpeg_decompress_struct cinfo{};
  JpegError err{};
  jpeg_progress_mgr progress{};
  std::vector<uint8_t> row;
  cinfo.err = jpeg_std_error(&err.mgr);
  err.mgr.error_exit = jpegErrorExit;
  err.mgr.output_message = jpegQuiet;
  err.mgr.emit_message = jpegWarningIsError;
  if (setjmp(err.jump)) {
    jpeg_destroy_decompress(&cinfo);
    return {ErrorCode::kBadInput, std::string("cannot decode: ") + oneLine(err.message)};
  }
  jpeg_create_decompress(&cinfo);
  progress.progress_monitor = jpegScanLimit;
  cinfo.progress = &progress;
  jpeg_mem_src(&cinfo, bytes.data(), static_cast<unsigned long>(bytes.size()));
  jpeg_read_header(&cinfo, TRUE);
  const bool cmyk = cinfo.jpeg_color_space == JCS_CMYK || cinfo.jpeg_color_space == JCS_YCCK;
  cinfo.out_color_space = cmyk ? JCS_CMYK : cinfo.num_components == 1 ? JCS_GRAYSCALE : JCS_RGB;
  const Status size = textureSizeProblem(cinfo.image_width, cinfo.image_height, cinfo.num_components);
  if (!size.isOk()) {
    jpeg_destroy_decompress(&cinfo);
    return size;
  }
  jpeg_start_decompress(&cinfo);
  const size_t w = cinfo.output_width, h = cinfo.output_height, nc = size_t(cinfo.output_components);
  rgba->assign(w * h * 4, 255);
  row.resize(w * nc);
  while (cinfo.output_scanline < cinfo.output_height) {
    const size_t y = cinfo.output_scanline;
    JSAMPROW r = row.data();
    jpeg_read_scanlines(&cinfo, &r, 1);
    for (size_t x = 0; x < w; ++x) {
      const uint8_t* p = &row[x * nc];
      uint8_t* q = &(*rgba)[(y * w + x) * 4];
      if (cmyk) {  // Adobe's inverted CMYK, as Photoshop writes it
        for (int c = 0; c < 3; ++c) q[c] = uint8_t((unsigned(p[c]) * p[3] + 127) / 255);
      } else if (nc == 1) {
        q[0] = q[1] = q[2] = p[0];
      } else {
        q[0] = p[0], q[1] = p[1], q[2] = p[2];
      }
    }
  }
  jpeg_finish_decompress(&cinfo);
  jpeg_destroy_decompress(&cinfo);
  *width = int(w);
  *height = int(h);
  return Status::ok();
}

// ---- WebP (libwebp).

Status decodeWebp(const std::vector<unsigned char>& bytes, int* width, int* height,
                  std::vector<uint8_t>* rgba) {
  WebPBitstreamFeatures features;
  if (WebPGetFeatures(bytes.data(), bytes.size(), &features) != VP8_STATUS_OK)
    return {ErrorCode::kBadInput, "cannot decode: not a readable WebP bitstream"};
  PB_RETURN_IF_ERROR(textureSizeProblem(features.width, features.height, features.has_alpha ? 4 : 3));
  const size_t stride = size_t(features.width) * 4;
  rgba->assign(stride * size_t(features.height), 0);
  if (!WebPDecodeRGBAInto(bytes.data(), bytes.size(), rgba->data(), rgba->size(), int(stride)))
    return {ErrorCode::kBadInput, "cannot decode: the WebP data is damaged"};
  *width = features.width;
  *height = features.height;
  return Status::ok();
}

// ---- Radiance RGBE (.hdr): flat or new-style run-length rows, -Y H +X W.

Status readRadiance(const std::string& path, const std::vector<unsigned char>& bytes, int* width,
                    int* height, std::vector<float>* rgb) {
  auto bad = [&](const std::string& why) { return Status{ErrorCode::kBadInput, path + ": " + why}; };
  size_t at = 0;
  auto line = [&]() {
    std::string s;
    while (at < bytes.size() && bytes[at] != '\n') s += char(bytes[at++]);
    if (at < bytes.size()) ++at;
    return s;
  };
  bool rgbe = false;
  for (std::string l = line(); !l.empty(); l = line()) {
    if (l.rfind("FORMAT=", 0) == 0) rgbe = l == "FORMAT=32-bit_rle_rgbe";
    else if (l[0] != '#' && l.find('=') == std::string::npos) return bad("damaged Radiance header");
    if (at >= bytes.size()) return bad("the Radiance header does not end");
  }
  if (!rgbe) return bad("not a 32-bit_rle_rgbe Radiance image (XYZE is not read)");
  int w = 0, h = 0;
  char tail = 0;
  const std::string res = line();
  if (std::sscanf(res.c_str(), "-Y %d +X %d%c", &h, &w, &tail) != 2 || w <= 0 || h <= 0)
    return bad("Radiance orientation '" + res.substr(0, 40) + "' is not read (only -Y H +X W)");
  PB_RETURN_IF_ERROR(imageSizeProblem(path, w, h));
  std::vector<uint8_t> scan(size_t(w) * 4);
  rgb->assign(size_t(w) * size_t(h) * 3, 0.0f);
  for (int y = 0; y < h; ++y) {
    if (at + 4 > bytes.size()) return bad("the Radiance pixels end early");
    const bool rle = w >= 8 && w < 32768 && bytes[at] == 2 && bytes[at + 1] == 2 &&
                     ((bytes[at + 2] << 8) | bytes[at + 3]) == w;
    if (rle) {
      at += 4;
      for (int c = 0; c < 4; ++c)
        for (int x = 0; x < w;) {
          if (at >= bytes.size()) return bad("the Radiance pixels end early");
          int n = bytes[at++];
          const bool run = n > 128;
          if (run) n -= 128;
          if (n == 0 || x + n > w || at + (run ? 1u : unsigned(n)) > bytes.size())
            return bad("damaged Radiance run in row " + std::to_string(y));
          for (int k = 0; k < n; ++k, ++x) scan[size_t(x) * 4 + size_t(c)] = bytes[run ? at : at + size_t(k)];
          at += run ? 1 : size_t(n);
        }
    } else {
      if (at + scan.size() > bytes.size()) return bad("the Radiance pixels end early");
      std::copy_n(bytes.begin() + ptrdiff_t(at), scan.size(), scan.begin());
      at += scan.size();
    }
    for (int x = 0; x < w; ++x) {
      const uint8_t* p = &scan[size_t(x) * 4];
      const float f = p[3] ? std::ldexp(1.0f, int(p[3]) - (128 + 8)) : 0.0f;
      for (int c = 0; c < 3; ++c)
        (*rgb)[(size_t(y) * size_t(w) + size_t(x)) * 3 + size_t(c)] = p[3] ? (p[c] + 0.5f) * f : 0.0f;
    }
  }
  *width = w;
  *height = h;
  return Status::ok();
}

// ---- OpenEXR: R, G, B by name (or Y, or the first channels in the file), float.

Status readExr(const std::string& path, int* width, int* height, std::vector<float>* rgb) {
  try {
    Imf::InputFile in(path.c_str(), 1);
    const Imath::Box2i dw = in.header().dataWindow();
    const int64_t w = int64_t(dw.max.x) - dw.min.x + 1, h = int64_t(dw.max.y) - dw.min.y + 1;
    PB_RETURN_IF_ERROR(imageSizeProblem(path, w, h));
    const Imf::ChannelList& channels = in.header().channels();
    std::vector<std::string> names;
    if (channels.findChannel("R") && channels.findChannel("G") && channels.findChannel("B")) {
      names = {"R", "G", "B"};
    } else if (channels.findChannel("Y")) {
      names = {"Y", "Y", "Y"};
    } else {
      for (auto it = channels.begin(); it != channels.end() && names.size() < 3; ++it)
        names.push_back(it.name());
      if (names.empty()) return {ErrorCode::kBadInput, path + ": the EXR has no channels"};
      while (names.size() < 3) names.push_back(names.back());
    }
    rgb->assign(size_t(w) * size_t(h) * 3, 0.0f);
    Imf::FrameBuffer fb;
    // The frame buffer's origin is the data window's: (min.x, min.y) lands on pixel 0.
    char* base = reinterpret_cast<char*>(rgb->data()) -
                 (int64_t(dw.min.y) * w + dw.min.x) * int64_t(3 * sizeof(float));
    for (int c = 0; c < 3; ++c) {
      if (c > 0 && names[size_t(c)] == names[size_t(c) - 1]) continue;  // copied below
      fb.insert(names[size_t(c)], Imf::Slice(Imf::FLOAT, base + c * sizeof(float), 3 * sizeof(float),
                                             size_t(w) * 3 * sizeof(float)));
    }
    in.setFrameBuffer(fb);
    in.readPixels(dw.min.y, dw.max.y);
    for (size_t i = 0; i < size_t(w) * size_t(h); ++i)
      for (int c = 1; c < 3; ++c)
        if (names[size_t(c)] == names[size_t(c) - 1]) (*rgb)[i * 3 + size_t(c)] = (*rgb)[i * 3 + size_t(c) - 1];
    *width = int(w);
    *height = int(h);
    return Status::ok();
  } catch (const std::exception& e) {
    return {ErrorCode::kBadInput, path + ": cannot decode: " + oneLine(e.what())};
  }
}

}  // namespace

Status writeExrTemporary(const Image& image, const std::string& temporary,
                         const std::string& target) {
  const int nc = int(image.channels.size());
  if (image.width <= 0 || image.height <= 0 || nc == 0 || image.half.size() != size_t(nc) ||
      image.pixels.size() != size_t(image.width) * size_t(image.height) * size_t(nc))
    return {ErrorCode::kInternal, target + ": inconsistent image buffer"};
  const size_t pixel = size_t(nc) * sizeof(float), row = pixel * size_t(image.width);
  try {
    // No timestamps, software strings or host names: identical input gives identical bytes.
    Imf::Header header(image.width, image.height);
    header.compression() = Imf::ZIP_COMPRESSION;
    for (const auto& [key, value] : image.attributes) header.insert(key, Imf::StringAttribute(value));
    Imf::FrameBuffer fb;
    char* base = reinterpret_cast<char*>(const_cast<float*>(image.pixels.data()));
    // OpenEXR writes a channel only from a slice of its own type: half channels are rounded
    // to nearest into planes of their own.
    const size_t count = size_t(image.width) * size_t(image.height);
    std::vector<std::vector<Imath::half>> planes;
    planes.resize(size_t(nc));
    for (int c = 0; c < nc; ++c) {
      const std::string& name = image.channels[size_t(c)];
      if (image.half[size_t(c)]) {
        planes[size_t(c)].resize(count);
        for (size_t i = 0; i < count; ++i) planes[size_t(c)][i] = Imath::half(image.pixels[i * size_t(nc) + size_t(c)]);
        header.channels().insert(name, Imf::Channel(Imf::HALF));
        fb.insert(name, Imf::Slice(Imf::HALF, reinterpret_cast<char*>(planes[size_t(c)].data()),
                                   sizeof(Imath::half), sizeof(Imath::half) * size_t(image.width)));
      } else {
        header.channels().insert(name, Imf::Channel(Imf::FLOAT));
        fb.insert(name, Imf::Slice(Imf::FLOAT, base + size_t(c) * sizeof(float), pixel, row));
      }
    }
    {
      Imf::OutputFile out(temporary.c_str(), header, 1);
      out.setFrameBuffer(fb);
      out.writePixels(image.height);
    }  // the destructor writes the line offsets
    // Verify by reading back: a full disk can leave a short file behind a finished write.
    Imf::InputFile in(temporary.c_str(), 1);
    const Imath::Box2i dw = in.header().dataWindow();
    std::vector<float> check(image.pixels.size());
    Imf::FrameBuffer back;
    char* cb = reinterpret_cast<char*>(check.data());
    for (int c = 0; c < nc; ++c)
      back.insert(image.channels[size_t(c)], Imf::Slice(Imf::FLOAT, cb + size_t(c) * sizeof(float), pixel, row));
    if (dw.max.x + 1 != image.width || dw.max.y + 1 != image.height)
      throw std::runtime_error("the written EXR does not read back");
    in.setFrameBuffer(back);
    in.readPixels(0, image.height - 1);
  } catch (const std::exception& e) {
    std::remove(temporary.c_str());
    return {ErrorCode::kIo, target + ": cannot write: " + oneLine(e.what())};
  }
  return syncFile(temporary);
}

Status writePngPreviewTemporary(const Image& image, const std::string& temporary,
                                const std::string& target) {
  const size_t nc = image.channels.size(), n = size_t(image.width) * size_t(image.height);
  std::vector<float> lum;
  lum.reserve(n);
  for (size_t i = 0; i < n; ++i) {
    const float* p = &image.pixels[i * nc];
    const float l = luminance(p[0], p[1], p[2]);
    if (l > 0) lum.push_back(l);
  }
  float white = 1.0f;
  if (!lum.empty()) {
    const size_t k = std::min(lum.size() - 1, size_t(0.99 * double(lum.size())));
    std::nth_element(lum.begin(), lum.begin() + ptrdiff_t(k), lum.end());
    white = lum[k] > 0 ? lum[k] : 1.0f;
  }
  std::vector<unsigned char> rgb(n * 3);
  for (size_t i = 0; i < n; ++i)
    for (size_t c = 0; c < 3; ++c) {
      const float v = std::clamp(image.pixels[i * nc + c] / white, 0.0f, 1.0f);
      const float s = v <= 0.0031308f ? 12.92f * v : 1.055f * std::pow(v, 1.0f / 2.4f) - 0.055f;
      rgb[i * 3 + c] = static_cast<unsigned char>(std::lround(s * 255.0f));
    }
  png_image png{};
  png.version = PNG_IMAGE_VERSION;
  png.width = png_uint_32(image.width);
  png.height = png_uint_32(image.height);
  png.format = PNG_FORMAT_RGB;
  if (!png_image_write_to_file(&png, temporary.c_str(), 0, rgb.data(), 0, nullptr)) {
    const std::string why = oneLine(png.message);
    png_image_free(&png);
    std::remove(temporary.c_str());
    return {ErrorCode::kIo, target + ": cannot write: " + why};
  }
  return syncFile(temporary);
}

Status readRgbImage(const std::string& path, int* width, int* height, std::vector<float>* rgb) {
  unsigned char magic[10] = {};
  {
    std::ifstream f(path, std::ios::binary);
    if (!f) return {ErrorCode::kIo, path + ": cannot read image: " + std::strerror(errno)};
    f.read(reinterpret_cast<char*>(magic), sizeof magic);
  }
  if (magic[0] == 0x76 && magic[1] == 0x2f && magic[2] == 0x31 && magic[3] == 0x01)
    return readExr(path, width, height, rgb);
  if (std::memcmp(magic, "#?RADIANCE", 10) == 0 || std::memcmp(magic, "#?RGBE", 6) == 0) {
    std::ifstream f(path, std::ios::binary);
    const std::vector<unsigned char> bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
    if (!f.eof() && f.fail()) return {ErrorCode::kIo, path + ": cannot read image"};
    return readRadiance(path, bytes, width, height, rgb);
  }
  return {ErrorCode::kBadInput, path + ": not an OpenEXR or Radiance HDR image"};
}

Status decodeTextureImage(const std::vector<unsigned char>& bytes, int* width, int* height,
                          std::vector<uint8_t>* rgba) {
  if (bytes.size() >= 8 && std::memcmp(bytes.data(), "\x89PNG\r\n\x1a\n", 8) == 0)
    return decodePng(bytes, width, height, rgba);
  if (bytes.size() >= 3 && bytes[0] == 0xFF && bytes[1] == 0xD8 && bytes[2] == 0xFF)
    return decodeJpeg(bytes, width, height, rgba);
  if (bytes.size() >= 12 && std::memcmp(bytes.data(), "RIFF", 4) == 0 &&
      std::memcmp(bytes.data() + 8, "WEBP", 4) == 0)
    return decodeWebp(bytes, width, height, rgba);
  const bool ktx2 = bytes.size() >= 12 && std::memcmp(bytes.data(), "\xABKTX 20", 7) == 0;
  return {ErrorCode::kUnsupported, ktx2 ? "KTX2 images are not decoded" : "not a PNG, JPEG or WebP image"};
}

}  // namespace probebake
