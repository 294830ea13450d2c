#pragma once
// Light, OpenCV-free image types for the sky module's public API (the server and fusion include it).
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace skygvins::sky {

enum class PixelFormat : uint8_t { kGray8, kBgr8, kRgb8 };

// Non-owning view of an 8-bit image, rows `stride` bytes apart. BGR is OpenCV's decoded order.
struct ImageView {
  int width = 0;
  int height = 0;
  PixelFormat format = PixelFormat::kBgr8;
  size_t stride = 0;  // bytes per row, >= width * channels()
  const uint8_t* data = nullptr;

  int channels() const { return format == PixelFormat::kGray8 ? 1 : 3; }
  const uint8_t* row(int y) const { return data + static_cast<size_t>(y) * stride; }
  // True if the view can be read; otherwise *why says which field is wrong.
  bool IsValid(std::string* why = nullptr) const;
};

// Owning 8-bit single-channel mask, row-major, stride == width. Sky masks use 255 = sky, 0 = not sky.
struct Mask {
  int width = 0;
  int height = 0;
  std::vector<uint8_t> data;

  void Reset(int w, int h, uint8_t value = 0) {
    width = w;
    height = h;
    data.assign(static_cast<size_t>(w) * h, value);
  }
  uint8_t at(int x, int y) const { return data[static_cast<size_t>(y) * width + x]; }
  uint8_t* row(int y) { return data.data() + static_cast<size_t>(y) * width; }
  const uint8_t* row(int y) const { return data.data() + static_cast<size_t>(y) * width; }
  ImageView view() const { return {width, height, PixelFormat::kGray8, static_cast<size_t>(width), data.data()}; }
};

}  // namespace skygvins::sky
