#include "estimator/vio/feature_tracker.h"

#include <algorithm>
#include <array>
#include <numeric>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

namespace skygvins::vio {
namespace {
// Largest forward-backward KLT disagreement kept, px (VINS-Fusion feature_tracker: distance <= 0.5).
constexpr float kFlowBackMaxPx = 0.5f;

// Tracks of at least kSpanFrames + 1 frames are also checked with a fundamental-matrix RANSAC between
// their positions kSpanFrames frames apart (threshold kSpanThresholdPx): a corner on an occlusion
// edge (a T-junction of two surfaces at different depths) slides by a fraction of a pixel per frame,
// within the frame-to-frame threshold, but the slide adds up. Both values are this project's choice,
// measured with bench/vio_images/front_end_accuracy (bridge01 seed 1, 30-90 s, 21 px window): corners
// on depth edges are ~20 % of the tracks; observations in tracks that no 3D point fits within 2 px
// (true poses) fall from 23 % to 7 % of theirs, from 16 % to 3 % on the background, 4 % to 0.3 % on
// road patches. The frame-to-frame check alone (two frames) is unchanged.
constexpr int kSpanFrames = 5;
constexpr double kSpanThresholdPx = 1.5;

// Inlier flags of a fundamental-matrix RANSAC between a[i] and b[i] (empty if it did not run).
std::vector<uchar> FInliers(const CameraProjection& camera, int width, int height, const std::vector<cv::Point2f>& a,
                            const std::vector<cv::Point2f>& b, double threshold_px) {
  // Undistorted points re-projected with a virtual pinhole of focal 460 px (VINS-Mono rejectWithF),
  // so the pixel threshold is model independent.
  std::vector<uchar> inl;
  if (a.size() < 8) return inl;
  std::vector<cv::Point2f> ua, ub;
  const double f = 460.0, cx = width / 2.0, cy = height / 2.0;
  for (size_t i = 0; i < a.size(); ++i) {
    Eigen::Vector3d ra, rb;
    camera.Lift(Eigen::Vector2d(a[i].x, a[i].y), &ra);
    camera.Lift(Eigen::Vector2d(b[i].x, b[i].y), &rb);
    ua.emplace_back(f * ra.x() / ra.z() + cx, f * ra.y() / ra.z() + cy);
    ub.emplace_back(f * rb.x() / rb.z() + cx, f * rb.y() / rb.z() + cy);
  }
  cv::findFundamentalMat(ua, ub, cv::FM_RANSAC, threshold_px, 0.99, inl);
  if (inl.size() != a.size()) inl.clear();
  return inl;
}
}  // namespace

struct FeatureTracker::State {
  cv::Mat prev;
  std::vector<cv::Mat> prev_pyr;  // KLT pyramid of prev (built once per frame, used forward and backward)
  std::vector<cv::Point2f> pts;
  std::vector<uint64_t> ids;
  std::vector<int> age;
  std::vector<std::array<cv::Point2f, kSpanFrames>> hist;  // position at frame f in slot f % kSpanFrames
  uint64_t next_id = 1;
  int64_t frame = 0;
};

FeatureTracker::FeatureTracker(const FrontEndOptions& options,
                               std::shared_ptr<const CameraProjection> camera)
    : options_(options), camera_(std::move(camera)), state_(std::make_unique<State>()) {}

FeatureTracker::~FeatureTracker() = default;

void FeatureTracker::Reset() { *state_ = State(); }

std::vector<FeatureObservation> FeatureTracker::Track(const GrayImageView& image) {
  State& s = *state_;
  // Wrap without copying, then clone once so the previous frame survives the caller's buffer.
  const cv::Mat cur = cv::Mat(image.height, image.width, CV_8UC1, const_cast<uint8_t*>(image.data),
                              static_cast<size_t>(image.stride)).clone();
  last_tracked_ = 0;
  last_rejected_ = 0;
  const cv::Size win(options_.klt_window, options_.klt_window);
  std::vector<cv::Mat> cur_pyr;
  cv::buildOpticalFlowPyramid(cur, cur_pyr, win, options_.klt_pyramid_levels);
  if (!s.prev.empty() && !s.pts.empty()) {
    std::vector<cv::Point2f> next;
    std::vector<uchar> status;
    std::vector<float> err;
    cv::calcOpticalFlowPyrLK(s.prev_pyr, cur_pyr, s.pts, next, status, err, win, options_.klt_pyramid_levels);
    // Forward-backward check (VINS-Fusion FLOW_BACK): track the results back into the previous
    // frame and keep a point only if it returns to within kFlowBackMaxPx of where it started. It
    // catches drift along edges and on thin or foreshortened texture, which the F-RANSAC cannot see
    // when the error runs along the epipolar line (forward motion, points beside the focus of expansion).
    {
      std::vector<cv::Point2f> back = s.pts;
      std::vector<uchar> status_back;
      std::vector<float> err_back;
      cv::calcOpticalFlowPyrLK(cur_pyr, s.prev_pyr, next, back, status_back, err_back, win, options_.klt_pyramid_levels,
                               cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 30, 0.01),
                               cv::OPTFLOW_USE_INITIAL_FLOW);
      // Where the backward track itself fails (its window leaves the image at a coarse pyramid level,
      // for points that started near the border) it says nothing, and the forward result stands.
      for (size_t i = 0; i < next.size(); ++i) {
        const cv::Point2f d = back[i] - s.pts[i];
        if (status_back[i] && d.x * d.x + d.y * d.y > kFlowBackMaxPx * kFlowBackMaxPx) status[i] = 0;
      }
    }
    std::vector<size_t> kept;  // indices into s.* / next
    for (size_t i = 0; i < next.size(); ++i) {
      const cv::Point2f& p = next[i];
      const bool inside = p.x >= 1 && p.y >= 1 && p.x < cur.cols - 1 && p.y < cur.rows - 1;
      if (status[i] && inside) kept.push_back(i);
    }
    // Drops the kept tracks whose flag in `inl` (parallel to `which`, positions into kept) is 0.
    auto drop = [&](const std::vector<size_t>& which, const std::vector<uchar>& inl) {
      std::vector<char> bad(kept.size(), 0);
      for (size_t j = 0; j < which.size(); ++j)
        if (!inl[j]) bad[which[j]] = 1;
      size_t k = 0;
      for (size_t j = 0; j < kept.size(); ++j) {
        if (bad[j]) {
          ++last_rejected_;
          continue;
        }
        kept[k++] = kept[j];
      }
      kept.resize(k);
    };
    {  // frame to frame (VINS-Mono rejectWithF, GVINS F_threshold)
      std::vector<cv::Point2f> a, b;
      std::vector<size_t> which;
      for (size_t j = 0; j < kept.size(); ++j) {
        a.push_back(s.pts[kept[j]]);
        b.push_back(next[kept[j]]);
        which.push_back(j);
      }
      const auto inl = FInliers(*camera_, cur.cols, cur.rows, a, b, options_.ransac_threshold_px);
      if (!inl.empty()) drop(which, inl);
    }
    {  // over kSpanFrames frames, for the tracks that long
      std::vector<cv::Point2f> a, b;
      std::vector<size_t> which;
      const int slot = static_cast<int>(s.frame % kSpanFrames);  // holds frame - kSpanFrames
      for (size_t j = 0; j < kept.size(); ++j)
        if (s.age[kept[j]] >= kSpanFrames) {
          a.push_back(s.hist[kept[j]][slot]);
          b.push_back(next[kept[j]]);
          which.push_back(j);
        }
      const auto inl = FInliers(*camera_, cur.cols, cur.rows, a, b, kSpanThresholdPx);
      if (!inl.empty()) drop(which, inl);
    }
    std::vector<cv::Point2f> pts;
    std::vector<uint64_t> ids;
    std::vector<int> age;
    std::vector<std::array<cv::Point2f, kSpanFrames>> hist;
    for (size_t i : kept) {
      pts.push_back(next[i]);
      ids.push_back(s.ids[i]);
      age.push_back(s.age[i] + 1);
      hist.push_back(s.hist[i]);
    }
    s.pts = std::move(pts);
    s.ids = std::move(ids);
    s.age = std::move(age);
    s.hist = std::move(hist);
    last_tracked_ = static_cast<int>(s.pts.size());
  } else {
    s.pts.clear();
    s.ids.clear();
    s.age.clear();
    s.hist.clear();
  }
  // Keep the longest tracks first, at least min_distance apart, then add new corners.
  std::vector<size_t> order(s.pts.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return s.age[a] > s.age[b]; });
  cv::Mat mask(cur.rows, cur.cols, CV_8UC1, cv::Scalar(255));
  const int r = static_cast<int>(options_.min_distance_px);
  std::vector<cv::Point2f> pts;
  std::vector<uint64_t> ids;
  std::vector<int> age;
  std::vector<std::array<cv::Point2f, kSpanFrames>> hist;
  for (size_t i : order) {
    const cv::Point pi(cvRound(s.pts[i].x), cvRound(s.pts[i].y));
    if (mask.at<uchar>(pi) == 0) continue;
    pts.push_back(s.pts[i]);
    ids.push_back(s.ids[i]);
    age.push_back(s.age[i]);
    hist.push_back(s.hist[i]);
    cv::circle(mask, pi, r, cv::Scalar(0), -1);
  }
  const int want = options_.max_features - static_cast<int>(pts.size());
  if (want > 0) {
    std::vector<cv::Point2f> corners;
    cv::goodFeaturesToTrack(cur, corners, want, options_.corner_quality, options_.min_distance_px, mask);
    for (const auto& c : corners) {
      pts.push_back(c);
      ids.push_back(s.next_id++);
      age.push_back(1);
      hist.emplace_back();
    }
  }
  const int slot = static_cast<int>(s.frame % kSpanFrames);
  for (size_t i = 0; i < pts.size(); ++i) hist[i][slot] = pts[i];
  ++s.frame;
  s.pts = std::move(pts);
  s.ids = std::move(ids);
  s.age = std::move(age);
  s.hist = std::move(hist);
  s.prev = cur;
  s.prev_pyr = std::move(cur_pyr);
  std::vector<FeatureObservation> out;
  out.reserve(s.pts.size());
  for (size_t i = 0; i < s.pts.size(); ++i) out.push_back({s.ids[i], s.pts[i].x, s.pts[i].y});
  return out;
}

}  // namespace skygvins::vio
