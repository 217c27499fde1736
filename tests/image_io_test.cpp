// SPDX-License-Identifier: AGPL-3.0-or-later
// core/image_io: textures decode as stored (every PNG colour type and depth, JPEG, WebP),
// damaged images are refused, EXRs round-trip, Radiance HDR reads in both row encodings.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <string>
#include <vector>

#include "core/image_io.h"
#include "test_util.h"

namespace probebake {
namespace {

// Test images, made for these tests: the PNGs written byte by byte (zlib for the data) with
// the values the checks name; the JPEGs and the WebP encoded from flat colours by oiiotool
// (JPEG R, G, B = 0.8, 0.4, 0.2 and grey 0.5; the WebP holds straight 140, 68, 40, 128, as
// oiiotool --dumpdata reads it back).
const char* kGrey16 =
    "iVBORw0KGgoAAAANSUhEUgAAAAIAAAABEAAAAACB2fwVAAAADUlEQVR4nGNoaGB+AQAEcwHs6fq/qwAAAABJRU5ErkJg"
    "gg==";
const char* kGreyAlpha =
    "iVBORw0KGgoAAAANSUhEUgAAAAIAAAABCAQAAABeK7cBAAAADUlEQVR4nGPgEjnxHwAC+AHmXJDsqwAAAABJRU5ErkJg"
    "gg==";
const char* kPaletteTrns =
    "iVBORw0KGgoAAAANSUhEUgAAAAIAAAABCAMAAADD/I+4AAAABlBMVEUBAgP6+/z9XuajAAAAAXRSTlOArV5bRgAAAAtJ"
    "REFUeJxjYGAEAAAEAAK/ej9KAAAAAElFTkSuQmCC";
const char* kRgb16 =
    "iVBORw0KGgoAAAANSUhEUgAAAAEAAAABEAIAAADA54+dAAAAD0lEQVR4nGP4/5+BoYEBAAv8An+Ii83zAAAAAElFTkSu"
    "QmCC";
const char* kGrey2Bit =
    "iVBORw0KGgoAAAANSUhEUgAAAAQAAAABAgAAAACW50iwAAAACklEQVR4nGOQBgAAHQAcjvT1IQAAAABJRU5ErkJggg==";
const char* kJpegRgb =
    "/9j/4AAQSkZJRgABAQAAAQABAAD/4QEURXhpZgAASUkqALgAAABvaWlvdG9vbCAtLWNyZWF0ZSA4eDggMyAtLWZpbGw6"
    "Y29sb3I9MC44LDAuNCwwLjIgMCwwLDgsOCAtZCB1aW50OCAtbyByZ2IuanBnAE9wZW5JbWFnZUlPIDIuNC43LjEgOiBv"
    "aWlvdG9vbCAtLWNyZWF0ZSA4eDggMyAtLWZpbGw6Y29sb3I9MC44LDAuNCwwLjIgMCwwLDgsOCAtZCB1aW50OCAtbyBy"
    "Z2IuanBnAAIAMQECAGMAAABVAAAAaYcEAAEAAADWAAAAAAAAAAQAAJAHAAQAAAAwMjMwAZEHAAQAAAABAgMAE5ICAE0A"
    "AAAIAAAAAKAHAAQAAAAwMTAwAAAAAP/tAINQaG90b3Nob3AgMy4wADhCSU0EBAAAAAAAZxwCQQBiT3BlbkltYWdlSU8g"
    "Mi40LjcuMSA6IG9paW90b29sIC0tY3JlYXRlIDh4OCAzIC0tZmlsbDpjb2xvcj0wLjgsMC40LDAuMiAwLDAsOCw4IC1k"
    "IHVpbnQ4IC1vIHJnYi5qcGf/2wBDAAEBAQEBAQEBAQEBAQEBAQIBAQEBAQIBAQECAgICAgICAgIDAwQDAwMDAwICAwQD"
    "AwQEBAQEAgMFBQQEBQQEBAT/2wBDAQEBAQEBAQIBAQIEAwIDBAQEBAQEBAQEBAQEBAQEBAQEBAQEBAQEBAQEBAQEBAQE"
    "BAQEBAQEBAQEBAQEBAQEBAT/wAARCAAIAAgDASIAAhEBAxEB/8QAHwAAAQUBAQEBAQEAAAAAAAAAAAECAwQFBgcICQoL"
    "/8QAtRAAAgEDAwIEAwUFBAQAAAF9AQIDAAQRBRIhMUEGE1FhByJxFDKBkaEII0KxwRVS0fAkM2JyggkKFhcYGRolJico"
    "KSo0NTY3ODk6Q0RFRkdISUpTVFVWV1hZWmNkZWZnaGlqc3R1dnd4eXqDhIWGh4iJipKTlJWWl5iZmqKjpKWmp6ipqrKz"
    "tLW2t7i5usLDxMXGx8jJytLT1NXW19jZ2uHi4+Tl5ufo6erx8vP09fb3+Pn6/8QAHwEAAwEBAQEBAQEBAQAAAAAAAAEC"
    "AwQFBgcICQoL/8QAtREAAgECBAQDBAcFBAQAAQJ3AAECAxEEBSExBhJBUQdhcRMiMoEIFEKRobHBCSMzUvAVYnLRChYk"
    "NOEl8RcYGRomJygpKjU2Nzg5OkNERUZHSElKU1RVVldYWVpjZGVmZ2hpanN0dXZ3eHl6goOEhYaHiImKkpOUlZaXmJma"
    "oqOkpaanqKmqsrO0tba3uLm6wsPExcbHyMnK0tPU1dbX2Nna4uPk5ebn6Onq8vP09fb3+Pn6/9oADAMBAAIRAxEAPwCv"
    "RRRX+U5/twf/2Q==";
const char* kJpegGrey =
    "/9j/4AAQSkZJRgABAQAAAQABAAD/4QEGRXhpZgAASUkqAKoAAABvaWlvdG9vbCAtLWNyZWF0ZSA4eDggMSAtLWZpbGw6"
    "Y29sb3I9MC41IDAsMCw4LDggLWQgdWludDggLW8gZ3JleS5qcGcAT3BlbkltYWdlSU8gMi40LjcuMSA6IG9paW90b29s"
    "IC0tY3JlYXRlIDh4OCAxIC0tZmlsbDpjb2xvcj0wLjUgMCwwLDgsOCAtZCB1aW50OCAtbyBncmV5LmpwZwACADEBAgBc"
    "AAAATgAAAGmHBAABAAAAyAAAAAAAAAAEAACQBwAEAAAAMDIzMAGRBwAEAAAAAQIDABOSAgBGAAAACAAAAACgBwAEAAAA"
    "MDEwMAAAAAD/7QB8UGhvdG9zaG9wIDMuMAA4QklNBAQAAAAAAGAcAkEAW09wZW5JbWFnZUlPIDIuNC43LjEgOiBvaWlv"
    "dG9vbCAtLWNyZWF0ZSA4eDggMSAtLWZpbGw6Y29sb3I9MC41IDAsMCw4LDggLWQgdWludDggLW8gZ3JleS5qcGf/2wBD"
    "AAEBAQEBAQEBAQEBAQEBAQIBAQEBAQIBAQECAgICAgICAgIDAwQDAwMDAwICAwQDAwQEBAQEAgMFBQQEBQQEBAT/wAAL"
    "CAAIAAgBAREA/8QAHwAAAQUBAQEBAQEAAAAAAAAAAAECAwQFBgcICQoL/8QAtRAAAgEDAwIEAwUFBAQAAAF9AQIDAAQR"
    "BRIhMUEGE1FhByJxFDKBkaEII0KxwRVS0fAkM2JyggkKFhcYGRolJicoKSo0NTY3ODk6Q0RFRkdISUpTVFVWV1hZWmNk"
    "ZWZnaGlqc3R1dnd4eXqDhIWGh4iJipKTlJWWl5iZmqKjpKWmp6ipqrKztLW2t7i5usLDxMXGx8jJytLT1NXW19jZ2uHi"
    "4+Tl5ufo6erx8vP09fb3+Pn6/9oACAEBAAA/ACv/2Q==";
const char* kWebpRgba =
    "UklGRmAAAABXRUJQVlA4WAoAAAAQAAAABwAABwAAQUxQSAUAAAABKGBEBABWUDggNAAAABACAJ0BKggACAAAAAAloAJ0"
    "ugH4AfoAA8gA/v7zWH/9JUuIqq/9JW//gy6l6RP/8E8AAAA=";

std::vector<unsigned char> fromBase64(const std::string& in) {
  static const std::string kAlphabet =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::vector<unsigned char> out;
  uint32_t bits = 0;
  int count = 0;
  for (char c : in) {
    const size_t v = kAlphabet.find(c);
    if (v == std::string::npos) continue;  // '=' padding
    bits = (bits << 6) | uint32_t(v);
    if ((count += 6) >= 8) out.push_back(uint8_t(bits >> (count -= 8)));
  }
  return out;
}

struct Decoded {
  Status status = Status::ok();
  int width = 0, height = 0;
  std::vector<uint8_t> rgba;
};

Decoded decode(const std::vector<unsigned char>& bytes) {
  Decoded d;
  d.status = decodeTextureImage(bytes, &d.width, &d.height, &d.rgba);
  return d;
}

std::vector<uint8_t> texels(std::initializer_list<int> v) { return {v.begin(), v.end()}; }

TEST(ImageIo, EveryPngColourTypeAndDepthDecodesToRgbaAsStored) {
  const Decoded grey16 = decode(fromBase64(kGrey16));
  ASSERT_TRUE(grey16.status.isOk()) << grey16.status.message();
  EXPECT_EQ(grey16.width, 2);
  EXPECT_EQ(grey16.height, 1);
  // 16 bits to 8 rounds: 32896 = 0x8080 -> 128, 1000 -> 1000 x 255 / 65535 = 3.89 -> 4.
  EXPECT_EQ(grey16.rgba, texels({128, 128, 128, 255, 4, 4, 4, 255}));
  EXPECT_EQ(decode(fromBase64(kGreyAlpha)).rgba, texels({10, 10, 10, 20, 200, 200, 200, 255}));
  EXPECT_EQ(decode(fromBase64(kPaletteTrns)).rgba, texels({1, 2, 3, 128, 250, 251, 252, 255}));
  EXPECT_EQ(decode(fromBase64(kRgb16)).rgba, texels({255, 0, 128, 255}));
  EXPECT_EQ(decode(fromBase64(kGrey2Bit)).rgba,
            texels({0, 0, 0, 255, 85, 85, 85, 255, 170, 170, 170, 255, 255, 255, 255, 255}));
}

TEST(ImageIo, JpegAndWebpDecodeToTheirFlatColours) {
  auto near = [](const Decoded& d, std::vector<int> want, int tolerance) {
    ASSERT_TRUE(d.status.isOk()) << d.status.message();
    ASSERT_EQ(d.rgba.size(), size_t(d.width) * size_t(d.height) * 4);
    for (size_t i = 0; i < d.rgba.size(); ++i)
      ASSERT_NEAR(int(d.rgba[i]), want[i % 4], tolerance) << "byte " << i;
  };
  const Decoded rgb = decode(fromBase64(kJpegRgb));
  EXPECT_EQ(rgb.width, 8);
  near(rgb, {204, 102, 51, 255}, 3);  // 0.8, 0.4, 0.2 of 255; lossy
  near(decode(fromBase64(kJpegGrey)), {128, 128, 128, 255}, 2);
  near(decode(fromBase64(kWebpRgba)), {140, 68, 40, 128}, 4);
}

TEST(ImageIo, DamagedOrOversizedTexturesAreRefusedWithoutOutput) {
  for (const char* b64 : {kRgb16, kJpegRgb, kWebpRgba}) {
    std::vector<unsigned char> bytes = fromBase64(b64);
    bytes.resize(bytes.size() * 2 / 3);  // cut short
    const Decoded d = decode(bytes);
    EXPECT_EQ(d.status.code(), ErrorCode::kBadInput) << b64;
    EXPECT_NE(d.status.message().find("cannot decode"), std::string::npos) << d.status.message();
    EXPECT_EQ(d.status.message().find('\n'), std::string::npos);
  }
  // A PNG header claiming 9000 x 1 (the data is never reached).
  std::vector<unsigned char> wide = fromBase64(kGrey16);
  wide[16] = 0, wide[17] = 0, wide[18] = 0x23, wide[19] = 0x28;  // IHDR width 9000
  EXPECT_EQ(decode(wide).status.code(), ErrorCode::kBadInput);
  EXPECT_EQ(decode({'G', 'I', 'F', '8', '9', 'a', 0, 0, 0, 0, 0, 0}).status.code(), ErrorCode::kUnsupported);
}

TEST(ImageIo, ExrChannelsRoundTripAndReadAsRgb) {
  testing::TempDir dir;
  Image img;
  img.width = 3;
  img.height = 2;
  img.channels = {"R", "G", "B", "extra"};
  img.half = {true, false, false, true};
  img.attributes = {{"probebake:note", "a value"}};
  for (int i = 0; i < 6; ++i) img.pixels.insert(img.pixels.end(), {0.1f * i, 1e5f + i, -2.0f * i, 7.0f});
  const std::string path = dir.file("a.exr");
  ASSERT_TRUE(writeExrTemporary(img, path, path).isOk());
  int w = 0, h = 0;
  std::vector<float> rgb;
  ASSERT_TRUE(readRgbImage(path, &w, &h, &rgb).isOk());
  ASSERT_EQ(w, 3);
  ASSERT_EQ(h, 2);
  for (int i = 0; i < 6; ++i) {
    EXPECT_NEAR(rgb[size_t(i) * 3], 0.1f * i, 0.1f * i / 1024);  // half: 11 significant bits
    EXPECT_EQ(rgb[size_t(i) * 3 + 1], 1e5f + i);                  // float: exact
    EXPECT_EQ(rgb[size_t(i) * 3 + 2], -2.0f * i);
  }
  // Grey (Y) and unnamed channels.
  Image grey = img;
  grey.channels = {"Y", "extra", "more", "last"};
  ASSERT_TRUE(writeExrTemporary(grey, dir.file("y.exr"), "y.exr").isOk());
  ASSERT_TRUE(readRgbImage(dir.file("y.exr"), &w, &h, &rgb).isOk());
  EXPECT_NEAR(rgb[3], 0.1f, 1e-4f);
  EXPECT_EQ(rgb[4], rgb[3]);
  EXPECT_EQ(rgb[5], rgb[3]);
  Image two = img;
  two.channels = {"a", "b"};
  two.half = {false, false};
  two.pixels = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12};
  ASSERT_TRUE(writeExrTemporary(two, dir.file("ab.exr"), "ab.exr").isOk());
  ASSERT_TRUE(readRgbImage(dir.file("ab.exr"), &w, &h, &rgb).isOk());
  EXPECT_EQ(rgb[0], 1.0f);
  EXPECT_EQ(rgb[1], 2.0f);
  EXPECT_EQ(rgb[2], 2.0f);
  // The same image gives the same bytes.
  ASSERT_TRUE(writeExrTemporary(img, dir.file("b.exr"), "b.exr").isOk());
  auto bytes = [](const std::string& p) {
    std::ifstream f(p, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(f), {});
  };
  EXPECT_EQ(bytes(path), bytes(dir.file("b.exr")));
  // A cut EXR is refused by name.
  dir.write("cut.exr", bytes(path).substr(0, bytes(path).size() / 2));
  const Status cut = readRgbImage(dir.file("cut.exr"), &w, &h, &rgb);
  EXPECT_EQ(cut.code(), ErrorCode::kBadInput);
  EXPECT_NE(cut.message().find("cut.exr"), std::string::npos);
}

// An 8 x 2 Radiance file: row 0 flat, row 1 run-length, both the same RGBE pixels.
std::string radiance(const std::string& resolution, bool cut = false) {
  std::string s = "#?RADIANCE\n# made by a test\nFORMAT=32-bit_rle_rgbe\n\n" + resolution + "\n";
  const unsigned char pixel[4] = {128, 64, 32, 129};
  for (int x = 0; x < 8; ++x) s.append(reinterpret_cast<const char*>(pixel), 4);
  s += std::string("\x02\x02\x00\x08", 4);
  for (unsigned char c : pixel) s += char(128 + 8), s += char(c);
  return cut ? s.substr(0, s.size() - 3) : s;
}

TEST(ImageIo, RadianceHdrReadsFlatAndRunLengthRows) {
  testing::TempDir dir;
  int w = 0, h = 0;
  std::vector<float> rgb;
  ASSERT_TRUE(readRgbImage(dir.write("a.hdr", radiance("-Y 2 +X 8")), &w, &h, &rgb).isOk());
  ASSERT_EQ(w, 8);
  ASSERT_EQ(h, 2);
  // (mantissa + 0.5) / 256 x 2^(exponent - 128)
  for (size_t i = 0; i < 16; ++i) {
    EXPECT_EQ(rgb[i * 3], 128.5f / 128) << i;
    EXPECT_EQ(rgb[i * 3 + 1], 64.5f / 128) << i;
    EXPECT_EQ(rgb[i * 3 + 2], 32.5f / 128) << i;
  }
  EXPECT_EQ(readRgbImage(dir.write("b.hdr", radiance("+Y 2 +X 8")), &w, &h, &rgb).code(), ErrorCode::kBadInput);
  const Status cut = readRgbImage(dir.write("c.hdr", radiance("-Y 2 +X 8", true)), &w, &h, &rgb);
  EXPECT_EQ(cut.code(), ErrorCode::kBadInput);
  EXPECT_NE(cut.message().find("c.hdr"), std::string::npos);
  EXPECT_EQ(readRgbImage(dir.write("d.png", "\x89PNG\r\n\x1a\n"), &w, &h, &rgb).code(), ErrorCode::kBadInput);
  EXPECT_EQ(readRgbImage(dir.file("missing.exr"), &w, &h, &rgb).code(), ErrorCode::kIo);
}

}  // namespace
}  // namespace probebake
