#include "estimator/sky/otsu.h"

#include <algorithm>
#include <cstring>

#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>
#endif

namespace skygvins::sky {
namespace {

// ITU-R BT.601 luma weights 0.299, 0.587, 0.114 in 14-bit fixed point, as cv::cvtColor uses for
// 8-bit images (4899 + 9617 + 1868 = 16384).
constexpr uint32_t kR2Y = 4899, kG2Y = 9617, kB2Y = 1868, kYShift = 14;

// BORDER_REFLECT_101 index (gfedcb|abcdefgh|gfedcba), the default border of cv::blur.
int Reflect101(int i, int n) {
  if (n == 1) return 0;
  while (i < 0 || i >= n) {
    if (i < 0) i = -i;
    if (i >= n) i = 2 * n - 2 - i;
  }
  return i;
}

#if defined(__x86_64__) && defined(__GNUC__)
// 32 pixels per step: two groups of 16 interleaved pixels (48 bytes) in the two 128-bit lanes,
// deinterleaved with byte shuffles, then b*cb + g*cg and r*cr + 2^13 as 16-bit pair dot products.
__attribute__((target("avx2"))) int GreyRowAvx2(const uint8_t* s, uint8_t* out, int w, uint32_t cb, uint32_t cr) {
  const __m256i m_b0 = _mm256_setr_epi8(0, 3, 6, 9, 12, 15, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1,
                                        0, 3, 6, 9, 12, 15, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1);
  const __m256i m_b1 = _mm256_setr_epi8(-1, -1, -1, -1, -1, -1, 2, 5, 8, 11, 14, -1, -1, -1, -1, -1,
                                        -1, -1, -1, -1, -1, -1, 2, 5, 8, 11, 14, -1, -1, -1, -1, -1);
  const __m256i m_b2 = _mm256_setr_epi8(-1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, 1, 4, 7, 10, 13,
                                        -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, 1, 4, 7, 10, 13);
  const __m256i m_g0 = _mm256_setr_epi8(1, 4, 7, 10, 13, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1,
                                        1, 4, 7, 10, 13, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1);
  const __m256i m_g1 = _mm256_setr_epi8(-1, -1, -1, -1, -1, 0, 3, 6, 9, 12, 15, -1, -1, -1, -1, -1,
                                        -1, -1, -1, -1, -1, 0, 3, 6, 9, 12, 15, -1, -1, -1, -1, -1);
  const __m256i m_g2 = _mm256_setr_epi8(-1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, 2, 5, 8, 11, 14,
                                        -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, 2, 5, 8, 11, 14);
  const __m256i m_r0 = _mm256_setr_epi8(2, 5, 8, 11, 14, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1,
                                        2, 5, 8, 11, 14, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1);
  const __m256i m_r1 = _mm256_setr_epi8(-1, -1, -1, -1, -1, 1, 4, 7, 10, 13, -1, -1, -1, -1, -1, -1,
                                        -1, -1, -1, -1, -1, 1, 4, 7, 10, 13, -1, -1, -1, -1, -1, -1);
  const __m256i m_r2 = _mm256_setr_epi8(-1, -1, -1, -1, -1, -1, -1, -1, -1, -1, 0, 3, 6, 9, 12, 15,
                                        -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, 0, 3, 6, 9, 12, 15);
  const __m256i c_bg = _mm256_set1_epi32(static_cast<int>((kG2Y << 16) | cb));
  const __m256i c_r1 = _mm256_set1_epi32(static_cast<int>(((1u << (kYShift - 1)) << 16) | cr));
  const __m256i one = _mm256_set1_epi16(1), zero = _mm256_setzero_si256();
  int x = 0;
  for (; x + 32 <= w; x += 32) {
    const uint8_t* p = s + 3 * x;
#define SKY_LOAD2(off)                                                                             \
  _mm256_inserti128_si256(_mm256_castsi128_si256(_mm_loadu_si128(reinterpret_cast<const __m128i*>(p + (off)))), \
                          _mm_loadu_si128(reinterpret_cast<const __m128i*>(p + 48 + (off))), 1)
    const __m256i a0 = SKY_LOAD2(0), a1 = SKY_LOAD2(16), a2 = SKY_LOAD2(32);
#undef SKY_LOAD2
    const __m256i b = _mm256_or_si256(_mm256_or_si256(_mm256_shuffle_epi8(a0, m_b0), _mm256_shuffle_epi8(a1, m_b1)),
                                      _mm256_shuffle_epi8(a2, m_b2));
    const __m256i g = _mm256_or_si256(_mm256_or_si256(_mm256_shuffle_epi8(a0, m_g0), _mm256_shuffle_epi8(a1, m_g1)),
                                      _mm256_shuffle_epi8(a2, m_g2));
    const __m256i r = _mm256_or_si256(_mm256_or_si256(_mm256_shuffle_epi8(a0, m_r0), _mm256_shuffle_epi8(a1, m_r1)),
                                      _mm256_shuffle_epi8(a2, m_r2));
    __m256i half[2];
    for (int hi = 0; hi < 2; ++hi) {
      const __m256i b16 = hi ? _mm256_unpackhi_epi8(b, zero) : _mm256_unpacklo_epi8(b, zero);
      const __m256i g16 = hi ? _mm256_unpackhi_epi8(g, zero) : _mm256_unpacklo_epi8(g, zero);
      const __m256i r16 = hi ? _mm256_unpackhi_epi8(r, zero) : _mm256_unpacklo_epi8(r, zero);
      const __m256i y0 = _mm256_srli_epi32(
          _mm256_add_epi32(_mm256_madd_epi16(_mm256_unpacklo_epi16(b16, g16), c_bg),
                           _mm256_madd_epi16(_mm256_unpacklo_epi16(r16, one), c_r1)), kYShift);
      const __m256i y1 = _mm256_srli_epi32(
          _mm256_add_epi32(_mm256_madd_epi16(_mm256_unpackhi_epi16(b16, g16), c_bg),
                           _mm256_madd_epi16(_mm256_unpackhi_epi16(r16, one), c_r1)), kYShift);
      half[hi] = _mm256_packs_epi32(y0, y1);
    }
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(out + x), _mm256_packus_epi16(half[0], half[1]));
  }
  return x;
}
#define SKY_HAVE_AVX2_GREY 1
#endif

// Row kernels, written so that GCC vectorises them; compiled twice (AVX2 and baseline x86-64)
// and picked at load time by the CPU (GCC target_clones), so the binary stays portable.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define SKY_HOT __attribute__((target_clones("avx2", "default")))
#else
#define SKY_HOT
#endif

SKY_HOT void GreyRowInterleaved(const uint8_t* __restrict s, uint8_t* __restrict out, int w, uint32_t c0, uint32_t c2) {
  for (int x = 0; x < w; ++x) {
    const uint32_t v = s[3 * x] * c0 + s[3 * x + 1] * kG2Y + s[3 * x + 2] * c2 + (1u << (kYShift - 1));
    out[x] = static_cast<uint8_t>(v >> kYShift);
  }
}

SKY_HOT void AddRow(uint16_t* __restrict col, const uint8_t* __restrict g, int w) {
  for (int x = 0; x < w; ++x) col[x] = static_cast<uint16_t>(col[x] + g[x]);
}

SKY_HOT void SlideRow(uint16_t* __restrict col, const uint8_t* __restrict add, const uint8_t* __restrict sub, int w) {
  for (int x = 0; x < w; ++x) col[x] = static_cast<uint16_t>(col[x] + add[x] - sub[x]);
}

// 5-tap box of the column sums, divided by 25 with rounding: floor((s + 12) * 5243 / 2^17) is
// exact for every s <= 25 * 255 (checked in the tests against cv::blur).
// (In 16-bit lanes: the high half of the 16x16 product, then one more shift.)
SKY_HOT void BoxRow5(const uint16_t* __restrict c, uint8_t* __restrict o, int w) {
  for (int x = 0; x < w; ++x) {
    const uint16_t s = static_cast<uint16_t>(c[x] + c[x + 1] + c[x + 2] + c[x + 3] + c[x + 4] + 12);
    o[x] = static_cast<uint8_t>(static_cast<uint16_t>((static_cast<uint32_t>(s) * 5243u) >> 16) >> 1);
  }
}

SKY_HOT void BoxRowK(const uint16_t* __restrict c, uint8_t* __restrict o, int w, int k, uint32_t half, uint32_t m) {
  for (int x = 0; x < w; ++x) {
    uint32_t s = 0;
    for (int j = 0; j < k; ++j) s += c[x + j];
    o[x] = static_cast<uint8_t>(((s + half) * m) >> 24);
  }
}

SKY_HOT void ThresholdRow(const uint8_t* __restrict b, uint8_t* __restrict m, int n, uint8_t t) {
  for (int x = 0; x < n; ++x) m[x] = b[x] > t ? 255 : 0;
}

void GreyRow(const ImageView& img, int y, uint8_t* out) {
  const uint8_t* s = img.row(y);
  const int w = img.width;
  if (img.format == PixelFormat::kGray8) {
    std::memcpy(out, s, static_cast<size_t>(w));
    return;
  }
  const bool bgr = img.format == PixelFormat::kBgr8;
  const uint32_t c0 = bgr ? kB2Y : kR2Y, c2 = bgr ? kR2Y : kB2Y;
  int done = 0;
#ifdef SKY_HAVE_AVX2_GREY
  if (__builtin_cpu_supports("avx2")) done = GreyRowAvx2(s, out, w, c0, c2);
#endif
  GreyRowInterleaved(s + 3 * done, out + done, w - done, c0, c2);
}

}  // namespace

OtsuResult OtsuThreshold(const Histogram256& hist) {
  // Integer class sums (exact), sigma_b^2 in double: w0 w1 (mu0 - mu1)^2 (eq. 22).
  OtsuResult r;
  uint64_t n = 0, s = 0;
  for (int i = 0; i < 256; ++i) {
    n += hist[i];
    s += static_cast<uint64_t>(i) * hist[i];
  }
  r.count = n;
  if (n == 0) return r;
  r.mean = static_cast<double>(s) / static_cast<double>(n);
  const double inv_n = 1.0 / static_cast<double>(n);
  uint64_t n0 = 0, s0 = 0;
  double best = -1.0;
  int best_t = 0;
  for (int t = 0; t < 255; ++t) {
    n0 += hist[t];
    s0 += static_cast<uint64_t>(t) * hist[t];
    if (n0 == 0) continue;
    const uint64_t n1 = n - n0;
    if (n1 == 0) break;
    const double w0 = static_cast<double>(n0) * inv_n, w1 = static_cast<double>(n1) * inv_n;
    const double mu0 = static_cast<double>(s0) / static_cast<double>(n0);
    const double mu1 = static_cast<double>(s - s0) / static_cast<double>(n1);
    const double sb = w0 * w1 * (mu0 - mu1) * (mu0 - mu1);
    if (sb > best) {
      best = sb;
      best_t = t;
    }
  }
  if (best < 0.0) {  // a single grey level: everything is one class
    int level = 0;
    while (hist[level] == 0) ++level;
    r.threshold = level;
    return r;
  }
  r.threshold = best_t;
  r.between_class_variance = best;
  r.valid = true;
  return r;
}

bool PaperPipelineOptions::IsValid(std::string* why) const {
  if (blur_kernel < 1 || blur_kernel > 15 || blur_kernel % 2 == 0) {
    if (why) *why = "blur_kernel must be odd and in [1, 15], got " + std::to_string(blur_kernel);
    return false;
  }
  return true;
}

void GreyBoxBlur(const ImageView& img, const ValidRegion& region, int k, PaperPipelineWorkspace* ws, uint8_t* out,
                 Histogram256* hist_region, Histogram256* hist_outside) {
  const int w = img.width, h = img.height, r = k / 2;
  const int ring_rows = 2 * r + 2;
  ws->grey_ring.resize(static_cast<size_t>(ring_rows) * w);
  ws->colsum.assign(static_cast<size_t>(w + 2 * r), 0);
  std::vector<int> slot_row(static_cast<size_t>(ring_rows), -1);
  auto grey = [&](int src) -> const uint8_t* {
    const int slot = src % ring_rows;
    uint8_t* row = ws->grey_ring.data() + static_cast<size_t>(slot) * w;
    if (slot_row[static_cast<size_t>(slot)] != src) {
      GreyRow(img, src, row);
      slot_row[static_cast<size_t>(slot)] = src;
    }
    return row;
  };
  uint16_t* col = ws->colsum.data() + r;  // col[-r .. w + r)
  // Divide by k^2 with rounding: (x + d/2) * m >> 24 is exact for x <= 255 d, d <= 225.
  const uint32_t d = static_cast<uint32_t>(k * k);
  const uint32_t m = ((1u << 24) + d - 1) / d, half = d / 2;
  // Border-column source indices (reflect-101), precomputed.
  std::vector<int> left(static_cast<size_t>(r)), right(static_cast<size_t>(r));
  for (int i = 0; i < r; ++i) {
    left[static_cast<size_t>(i)] = Reflect101(-1 - i, w);
    right[static_cast<size_t>(i)] = Reflect101(w + i, w);
  }
  Histogram256 hin{}, hout{};
  std::array<uint32_t, 256> h2{}, h3{}, h4{};  // extra partial histograms break store-to-load chains

  for (int y = 0; y < h; ++y) {
    if (y == 0) {
      for (int j = -r; j <= r; ++j) AddRow(col, grey(Reflect101(j, h)), w);
    } else {
      const uint8_t* ga = grey(Reflect101(y + r, h));
      const uint8_t* gs = grey(Reflect101(y - r - 1, h));
      SlideRow(col, ga, gs, w);
    }
    for (int i = 0; i < r; ++i) {
      col[-1 - i] = col[left[static_cast<size_t>(i)]];
      col[w + i] = col[right[static_cast<size_t>(i)]];
    }
    uint8_t* o = out + static_cast<size_t>(y) * w;
    const uint16_t* c = col - r;
    if (k == 5) BoxRow5(c, o, w);
    else if (k == 1) std::copy(c, c + w, o);  // one row, one column: the grey itself
    else BoxRowK(c, o, w, k, half, m);
    const RowSpan sp = region.rows[static_cast<size_t>(y)];
    for (int x = 0; x < sp.begin; ++x) ++hout[o[x]];
    for (int x = sp.end; x < w; ++x) ++hout[o[x]];
    int x = sp.begin;
    for (; x + 4 <= sp.end; x += 4) {
      ++hin[o[x]];
      ++h2[o[x + 1]];
      ++h3[o[x + 2]];
      ++h4[o[x + 3]];
    }
    for (; x < sp.end; ++x) ++hin[o[x]];
  }
  for (int i = 0; i < 256; ++i) hin[i] += h2[i] + h3[i] + h4[i];
  *hist_region = hin;
  *hist_outside = hout;
}

bool RunPaperPipeline(const ImageView& img, const ValidRegion& region, const PaperPipelineOptions& opt,
                      PaperPipelineWorkspace* ws, Mask* sky, PaperPipelineResult* out, std::string* error) {
  std::string why;
  if (!img.IsValid(&why) || !opt.IsValid(&why)) {
    if (error) *error = why;
    return false;
  }
  if (!region.Matches(img.width, img.height)) {
    if (error) *error = "valid region is " + std::to_string(region.width) + "x" + std::to_string(region.height) +
                        " and does not match the image " + std::to_string(img.width) + "x" + std::to_string(img.height);
    return false;
  }
  const int w = img.width, h = img.height;
  ws->blurred.resize(static_cast<size_t>(w) * h);
  GreyBoxBlur(img, region, opt.blur_kernel, ws, ws->blurred.data(), &out->hist_region, &out->hist_outside);
  Histogram256 hist = out->hist_region;
  if (!opt.histogram_in_region)
    for (int i = 0; i < 256; ++i) hist[i] += out->hist_outside[i];
  out->otsu = OtsuThreshold(hist);
  const uint8_t t = static_cast<uint8_t>(out->otsu.threshold);
  if (sky->width != w || sky->height != h || sky->data.size() != static_cast<size_t>(w) * h) sky->Reset(w, h);
  for (int y = 0; y < h; ++y) {
    const RowSpan sp = region.rows[static_cast<size_t>(y)];
    uint8_t* m = sky->row(y);
    const uint8_t* b = ws->blurred.data() + static_cast<size_t>(y) * w;
    std::memset(m, 0, static_cast<size_t>(sp.begin));
    ThresholdRow(b + sp.begin, m + sp.begin, sp.end - sp.begin, t);
    std::memset(m + sp.end, 0, static_cast<size_t>(w - sp.end));
  }
  return true;
}

}  // namespace skygvins::sky
