#include "estimator/vio/feature_tracker.h"

#include <algorithm>
#include <numeric>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

namespace skygvins::vio {
namespace {
// Largest forward-backward KLT disagreement kept, px (VINS-Fusion feature_tracker: distance <= 0.5).
constexpr float kFlowBackMaxPx = 0.5f;
}  // namespace

struct FeatureTracker::State {
  cv::Mat prev;
  std::vector<cv::Mat> prev_pyr;  // KLT pyramid of prev (built once per frame, used forward and backward)
  std::vector<cv::Point2f> pts;
  std::vector<uint64_t> ids;
  std::vector<int> age;
  uint64_t next_id = 1;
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
    std::vector<cv::Point2f> prev_kept, next_kept;
    std::vector<uint64_t> ids;
    std::vector<int> age;
    for (size_t i = 0; i < next.size(); ++i) {
      const cv::Point2f& p = next[i];
      const bool inside = p.x >= 1 && p.y >= 1 && p.x < cur.cols - 1 && p.y < cur.rows - 1;
      if (status[i] && inside) {
        prev_kept.push_back(s.pts[i]);
        next_kept.push_back(p);
        ids.push_back(s.ids[i]);
        age.push_back(s.age[i] + 1);
      }
    }
    // Fundamental-matrix RANSAC on undistorted points re-projected with a virtual pinhole
    // of focal 460 px (VINS-Mono rejectWithF), so the pixel threshold is model independent.
    if (next_kept.size() >= 8) {
      std::vector<cv::Point2f> ua, ub;
      const double f = 460.0, cx = cur.cols / 2.0, cy = cur.rows / 2.0;
      for (size_t i = 0; i < next_kept.size(); ++i) {
        Eigen::Vector3d ra, rb;
        camera_->Lift(Eigen::Vector2d(prev_kept[i].x, prev_kept[i].y), &ra);
        camera_->Lift(Eigen::Vector2d(next_kept[i].x, next_kept[i].y), &rb);
        ua.emplace_back(f * ra.x() / ra.z() + cx, f * ra.y() / ra.z() + cy);
        ub.emplace_back(f * rb.x() / rb.z() + cx, f * rb.y() / rb.z() + cy);
      }
      std::vector<uchar> inl;
      cv::findFundamentalMat(ua, ub, cv::FM_RANSAC, options_.ransac_threshold_px, 0.99, inl);
      if (inl.size() == next_kept.size()) {
        size_t k = 0;
        for (size_t i = 0; i < next_kept.size(); ++i) {
          if (!inl[i]) { ++last_rejected_; continue; }
          next_kept[k] = next_kept[i];
          ids[k] = ids[i];
          age[k] = age[i];
          ++k;
        }
        next_kept.resize(k);
        ids.resize(k);
        age.resize(k);
      }
    }
    s.pts = std::move(next_kept);
    s.ids = std::move(ids);
    s.age = std::move(age);
    last_tracked_ = static_cast<int>(s.pts.size());
  } else {
    s.pts.clear();
    s.ids.clear();
    s.age.clear();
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
  for (size_t i : order) {
    const cv::Point pi(cvRound(s.pts[i].x), cvRound(s.pts[i].y));
    if (mask.at<uchar>(pi) == 0) continue;
    pts.push_back(s.pts[i]);
    ids.push_back(s.ids[i]);
    age.push_back(s.age[i]);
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
    }
  }
  s.pts = std::move(pts);
  s.ids = std::move(ids);
  s.age = std::move(age);
  s.prev = cur;
  s.prev_pyr = std::move(cur_pyr);
  std::vector<FeatureObservation> out;
  out.reserve(s.pts.size());
  for (size_t i = 0; i < s.pts.size(); ++i) out.push_back({s.ids[i], s.pts[i].x, s.pts[i].y});
  return out;
}

}  // namespace skygvins::vio
