#include "estimator/vio/feature_tracker.h"

#include <algorithm>
#include <deque>
#include <numeric>
#include <unordered_map>
#include <Eigen/Dense>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

namespace skygvins::vio {
namespace {
// Largest forward-backward KLT disagreement kept, px (VINS-Fusion feature_tracker: distance <= 0.5).
constexpr float kFlowBackMaxPx = 0.5f;
// Reference refinement (FrontEndOptions::reference_mode): Gauss-Newton iterations and the motion of
// the patch centre below which it has converged, px.
constexpr int kRefineIterations = 30;
constexpr double kRefineConvergedPx = 0.01;
constexpr double kRefineMinStep = 1.0 / 64;  // step-halving floor
// Prior on the affine part of the warp: it stays near the previous frame's (weight sigma_I^2 /
// sigma_M^2 for an image noise of 2 grey levels and a 0.1 change of the 2x2 matrix per frame). It
// only matters in the directions the patch does not constrain (a corner of one rectangle says little
// about shear), where the affine part would otherwise wander and pull the position along.
constexpr double kAffinePriorWeight = 2.0 * 2.0 / (0.1 * 0.1);
// Fewest tracks alive over the span for the long-baseline epipolar test to run (twice the 8 of the
// 8-point algorithm, so that RANSAC has a consensus to find).
constexpr size_t kEpipolarMinTracks = 16;

// Reference patch of one feature for the inverse compositional alignment (Baker & Matthews 2004,
// "Lucas-Kanade 20 years on"): template, its gradients and the inverse Gauss-Newton Hessian are
// computed once, where the feature is anchored. The warp maps a patch offset x to c + M x.
struct Anchor {
  bool valid = false;
  int age = 0;                            // frames since anchored
  std::vector<float> t, gx, gy;           // zero-mean template and its gradients, row-major n x n
  double t_ss = 0;                        // sum of t^2
  Eigen::Matrix<double, 6, 6> h_inv = Eigen::Matrix<double, 6, 6>::Zero();  // affine (with the prior): (M - I) row-major, then translation
  Eigen::Matrix2d h_inv_t = Eigen::Matrix2d::Zero();                          // translation only
  Eigen::Matrix2d M = Eigen::Matrix2d::Identity();
};

// Bilinear sample; the caller keeps (x, y) inside [0, cols - 1) x [0, rows - 1).
inline float Bilinear(const cv::Mat& f, double x, double y) {
  const int x0 = static_cast<int>(x), y0 = static_cast<int>(y);
  const float ax = static_cast<float>(x - x0), ay = static_cast<float>(y - y0);
  const float* r0 = f.ptr<float>(y0) + x0;
  const float* r1 = f.ptr<float>(y0 + 1) + x0;
  return (1 - ay) * ((1 - ax) * r0[0] + ax * r0[1]) + ay * ((1 - ax) * r1[0] + ax * r1[1]);
}

bool Inside(const cv::Mat& f, double x, double y) { return x >= 0 && y >= 0 && x < f.cols - 1 && y < f.rows - 1; }

// The patch of `img` (float) around p, side 2 * half + 1. False when it leaves the image or has no
// texture to align on.
bool MakeAnchor(const cv::Mat& img, const cv::Point2f& p, int half, Anchor* a) {
  *a = Anchor();
  const int n = 2 * half + 1, m = n + 2;  // with a one-pixel border for the central differences
  if (!Inside(img, p.x - half - 1, p.y - half - 1) || !Inside(img, p.x + half + 1, p.y + half + 1)) return false;
  std::vector<float> raw(static_cast<size_t>(m * m));
  for (int y = 0; y < m; ++y)
    for (int x = 0; x < m; ++x) raw[y * m + x] = Bilinear(img, p.x + x - half - 1, p.y + y - half - 1);
  a->t.resize(static_cast<size_t>(n * n));
  a->gx.resize(a->t.size());
  a->gy.resize(a->t.size());
  double mean = 0;
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) {
      const int i = (y + 1) * m + x + 1;
      a->t[y * n + x] = raw[i];
      a->gx[y * n + x] = 0.5f * (raw[i + 1] - raw[i - 1]);
      a->gy[y * n + x] = 0.5f * (raw[i + m] - raw[i - m]);
      mean += raw[i];
    }
  mean /= n * n;
  Eigen::Matrix<double, 6, 6> h = Eigen::Matrix<double, 6, 6>::Zero();
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) {
      const int i = y * n + x;
      a->t[i] -= static_cast<float>(mean);
      a->t_ss += static_cast<double>(a->t[i]) * a->t[i];
      const double gx = a->gx[i], gy = a->gy[i], u = x - half, v = y - half;
      Eigen::Matrix<double, 6, 1> sd;
      sd << gx * u, gx * v, gy * u, gy * v, gx, gy;
      h += sd * sd.transpose();
    }
  const Eigen::Matrix2d ht = h.bottomRightCorner<2, 2>();
  // A flat patch (no gradient to align on): no reference.
  if (!(ht.determinant() > 1e-9 * ht.trace() * ht.trace()) || ht.trace() <= 0 || a->t_ss <= 0) return false;
  h.topLeftCorner<4, 4>().diagonal().array() += kAffinePriorWeight;
  Eigen::FullPivLU<Eigen::Matrix<double, 6, 6>> lu(h);
  if (!lu.isInvertible()) return false;
  a->h_inv = lu.inverse();
  a->h_inv_t = ht.inverse();
  a->valid = true;
  return true;
}

// Aligns the anchor's patch with `img` (float) from the warp (*c, a->M), inverse compositional with
// the template's mean and contrast normalized out. On success *c, *M hold the warp and *zncc the
// zero-mean normalized correlation of the aligned patches.
bool Refine(const cv::Mat& img, const Anchor& a, int half, bool affine, cv::Point2f* c, Eigen::Matrix2d* M, double* zncc) {
  const int n = 2 * half + 1;
  Eigen::Vector2d cc(c->x, c->y);
  const Eigen::Matrix2d M_pred = affine ? a.M : Eigen::Matrix2d::Identity();
  const Eigen::Matrix2d M_pred_inv = M_pred.inverse();
  Eigen::Matrix2d MM = M_pred;
  std::vector<float> w(static_cast<size_t>(n * n));
  bool converged = false;
  // Gauss-Newton with step halving: a step that lowers the correlation (or leaves the image) is
  // taken back and halved, which stops the 2-cycles a full step can fall into on stretched patches.
  double best_zncc = -2, step = 1;
  Eigen::Vector2d best_cc = cc;
  Eigen::Matrix2d best_MM = MM;
  Eigen::Matrix<double, 6, 1> best_b = Eigen::Matrix<double, 6, 1>::Zero();
  for (int it = 0; it < kRefineIterations; ++it) {
    // The patch's corners decide whether the warped patch is inside the image.
    bool inside = true;
    for (int sx : {-half, half})
      for (int sy : {-half, half}) {
        const Eigen::Vector2d q = cc + MM * Eigen::Vector2d(sx, sy);
        inside = inside && Inside(img, q.x(), q.y());
      }
    bool worse = !inside;
    if (inside) {
      double mean = 0;
      for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) {
          const Eigen::Vector2d q = cc + MM * Eigen::Vector2d(x - half, y - half);
          const float v = Bilinear(img, q.x(), q.y());
          w[y * n + x] = v;
          mean += v;
        }
      mean /= n * n;
      double w_ss = 0, wt = 0;
      for (int i = 0; i < n * n; ++i) {
        w[i] -= static_cast<float>(mean);
        w_ss += static_cast<double>(w[i]) * w[i];
        wt += static_cast<double>(w[i]) * a.t[i];
      }
      const double z = w_ss > 0 ? wt / std::sqrt(w_ss * a.t_ss) : -2;
      worse = z < best_zncc;
      if (!worse) {
        const double gain = std::sqrt(a.t_ss / w_ss);
        Eigen::Matrix<double, 6, 1> b = Eigen::Matrix<double, 6, 1>::Zero();
        for (int y = 0; y < n; ++y)
          for (int x = 0; x < n; ++x) {
            const int i = y * n + x;
            const double e = gain * w[i] - a.t[i], gx = a.gx[i], gy = a.gy[i], u = x - half, v = y - half;
            b(0) += gx * u * e;
            b(1) += gx * v * e;
            b(2) += gy * u * e;
            b(3) += gy * v * e;
            b(4) += gx * e;
            b(5) += gy * e;
          }
        best_zncc = z;
        best_cc = cc;
        best_MM = MM;
        best_b = b;
        step = std::min(1.0, 2 * step);
      }
    }
    if (worse) {
      if (it == 0) return false;  // the prediction itself is outside the image or flat
      cc = best_cc;
      MM = best_MM;
      step *= 0.5;
      if (step < kRefineMinStep) {  // no step improves it: the best warp is the optimum
        converged = true;
        break;
      }
    }
    Eigen::Matrix<double, 6, 1> b = best_b;
    // Compose with the inverse of the increment: W <- W o W(dp)^-1, W(dp): x -> (I + P) x + t.
    Eigen::Vector2d dt;
    Eigen::Matrix2d P = Eigen::Matrix2d::Zero();
    if (affine) {
      // Prior: with E = M_pred^-1 M - I, the step's M (I + P)^-1 deviates by about E - P.
      const Eigen::Matrix2d E = M_pred_inv * MM - Eigen::Matrix2d::Identity();
      b.head<4>() += kAffinePriorWeight * Eigen::Vector4d(E(0, 0), E(0, 1), E(1, 0), E(1, 1));
      const Eigen::Matrix<double, 6, 1> dp = step * (a.h_inv * b);
      P << dp(0), dp(1), dp(2), dp(3);
      dt = dp.tail<2>();
    } else {
      dt = step * (a.h_inv_t * b.tail<2>());
    }
    const Eigen::Matrix2d IP = Eigen::Matrix2d::Identity() + P;
    if (!(std::abs(IP.determinant()) > 1e-6)) return false;
    MM = MM * IP.inverse();
    cc -= MM * dt;
    if (!MM.allFinite() || !cc.allFinite()) return false;
    // Converged once the patch centre stops moving (the affine part may still creep along a direction
    // the patch hardly constrains, which leaves the centre where it is).
    if ((MM * dt).norm() < kRefineConvergedPx) {
      converged = true;
      break;
    }
  }
  if (!converged) return false;
  *zncc = best_zncc;
  *c = cv::Point2f(static_cast<float>(best_cc.x()), static_cast<float>(best_cc.y()));
  *M = best_MM;
  return true;
}
}  // namespace

struct FeatureTracker::State {
  cv::Mat prev;
  std::vector<cv::Mat> prev_pyr;  // KLT pyramid of prev (built once per frame, used forward and backward)
  std::vector<cv::Point2f> pts;
  std::vector<uint64_t> ids;
  std::vector<int> age;
  std::vector<Anchor> anchors;  // reference patches (FrontEndOptions::reference_mode), else unused
  // The last epipolar_span_frames frames' features (id -> pixel), oldest first.
  std::deque<std::unordered_map<uint64_t, cv::Point2f>> history;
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
  last_epipolar_rejected_.clear();
  const cv::Size win(options_.klt_window, options_.klt_window);
  std::vector<cv::Mat> cur_pyr;
  cv::buildOpticalFlowPyramid(cur, cur_pyr, win, options_.klt_pyramid_levels);
  const bool use_reference = options_.reference_mode > 0;
  const int half = options_.reference_patch_px / 2;
  cv::Mat cur_f;
  if (use_reference) cur.convertTo(cur_f, CV_32F);
  last_reanchored_ = 0;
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
    std::vector<Anchor> anchors;
    for (size_t i = 0; i < next.size(); ++i) {
      const cv::Point2f& p = next[i];
      const bool inside = p.x >= 1 && p.y >= 1 && p.x < cur.cols - 1 && p.y < cur.rows - 1;
      if (status[i] && inside) {
        prev_kept.push_back(s.pts[i]);
        next_kept.push_back(p);
        ids.push_back(s.ids[i]);
        age.push_back(s.age[i] + 1);
        if (use_reference) anchors.push_back(std::move(s.anchors[i]));
      }
    }
    // The frame-to-frame result is the prediction; the position is the reference patch's alignment.
    if (use_reference) {
      const bool affine = options_.reference_mode == 2;
      std::vector<uchar> drop(next_kept.size(), 0);
      for (size_t i = 0; i < next_kept.size(); ++i) {
        Anchor& a = anchors[i];
        ++a.age;
        cv::Point2f c = next_kept[i];
        Eigen::Matrix2d M;
        double zncc = 0;
        bool keep = a.valid && Refine(cur_f, a, half, affine, &c, &M, &zncc) && zncc >= options_.reference_min_zncc &&
                    cv::norm(c - next_kept[i]) <= options_.reference_max_correction_px;
        const bool refined = keep;
        if (keep) {
          next_kept[i] = c;
          a.M = M;
          const Eigen::Vector2d sv = Eigen::JacobiSVD<Eigen::Matrix2d>(M).singularValues();
          const bool stretched = sv(0) > options_.reference_max_scale || sv(1) * options_.reference_max_scale < 1.0;
          const bool old = options_.reference_max_age > 0 && a.age >= options_.reference_max_age;
          keep = !stretched && !old;
        }
        if (!refined && options_.reference_drop_failed) {
          drop[i] = 1;
          continue;
        }
        if (!keep) {  // a new reference patch here (where the alignment failed: at the KLT result)
          MakeAnchor(cur_f, next_kept[i], half, &a);
          ++last_reanchored_;
        }
      }
      size_t k = 0;
      for (size_t i = 0; i < next_kept.size(); ++i) {
        if (drop[i]) continue;
        if (k != i) {
          prev_kept[k] = prev_kept[i];
          next_kept[k] = next_kept[i];
          ids[k] = ids[i];
          age[k] = age[i];
          anchors[k] = std::move(anchors[i]);  // (a self-move would empty it)
        }
        ++k;
      }
      prev_kept.resize(k);
      next_kept.resize(k);
      ids.resize(k);
      age.resize(k);
      anchors.resize(k);
    }
    // Fundamental-matrix RANSAC on undistorted points re-projected with a virtual pinhole
    // of focal 460 px (VINS-Mono rejectWithF), so the pixel threshold is model independent.
    const double f = 460.0, cx = cur.cols / 2.0, cy = cur.rows / 2.0;
    auto undistort = [&](const cv::Point2f& p) {
      Eigen::Vector3d r;
      camera_->Lift(Eigen::Vector2d(p.x, p.y), &r);
      return cv::Point2f(static_cast<float>(f * r.x() / r.z() + cx), static_cast<float>(f * r.y() / r.z() + cy));
    };
    // Keeps the features whose keep[i] is set.
    auto compact = [&](const std::vector<uchar>& keep) {
      size_t k = 0;
      for (size_t i = 0; i < next_kept.size(); ++i) {
        if (!keep[i]) continue;
        next_kept[k] = next_kept[i];
        ids[k] = ids[i];
        age[k] = age[i];
        if (use_reference && k != i) anchors[k] = std::move(anchors[i]);  // (a self-move would empty it)
        ++k;
      }
      next_kept.resize(k);
      ids.resize(k);
      age.resize(k);
      if (use_reference) anchors.resize(k);
    };
    if (next_kept.size() >= 8) {
      std::vector<cv::Point2f> ua, ub;
      for (size_t i = 0; i < next_kept.size(); ++i) {
        ua.push_back(undistort(prev_kept[i]));
        ub.push_back(undistort(next_kept[i]));
      }
      std::vector<uchar> inl;
      cv::findFundamentalMat(ua, ub, cv::FM_RANSAC, options_.ransac_threshold_px, 0.99, inl);
      if (inl.size() == next_kept.size()) {
        for (uchar in : inl) last_rejected_ += in ? 0 : 1;
        compact(inl);
      }
    }
    // Long-baseline epipolar test (FrontEndOptions::epipolar_span_frames): a fundamental-matrix fit
    // between this frame and the oldest one kept, on the tracks alive in both. OpenCV's USAC with its
    // degeneracy check for F (DEGENSAC, Chum et al. 2005): on a road-dominated frame a plain RANSAC
    // stops at an F that fits the road plane only and rejects the points off it (on the synthetic
    // occlusion test, all the corners of the nearer plates).
    if (options_.epipolar_span_frames > 0 && static_cast<int>(s.history.size()) == options_.epipolar_span_frames) {
      const auto& old = s.history.front();
      std::vector<cv::Point2f> ua, ub;
      std::vector<size_t> which;
      for (size_t i = 0; i < next_kept.size(); ++i) {
        const auto it = old.find(ids[i]);
        if (it == old.end()) continue;
        ua.push_back(undistort(it->second));
        ub.push_back(undistort(next_kept[i]));
        which.push_back(i);
      }
      std::vector<uchar> inl;
      if (which.size() >= kEpipolarMinTracks)
        cv::findFundamentalMat(ua, ub, cv::USAC_DEFAULT, options_.epipolar_threshold_px, 0.99, inl);
      if (!inl.empty() && inl.size() == which.size()) {
        std::vector<uchar> keep(next_kept.size(), 1);
        for (size_t j = 0; j < which.size(); ++j)
          if (!inl[j]) {
            keep[which[j]] = 0;
            last_epipolar_rejected_.push_back(ids[which[j]]);
          }
        compact(keep);
      }
    }
    s.pts = std::move(next_kept);
    s.ids = std::move(ids);
    s.age = std::move(age);
    s.anchors = std::move(anchors);
    last_tracked_ = static_cast<int>(s.pts.size());
  } else {
    s.pts.clear();
    s.ids.clear();
    s.age.clear();
    s.anchors.clear();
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
  std::vector<Anchor> anchors;
  for (size_t i : order) {
    const cv::Point pi(cvRound(s.pts[i].x), cvRound(s.pts[i].y));
    if (mask.at<uchar>(pi) == 0) continue;
    pts.push_back(s.pts[i]);
    ids.push_back(s.ids[i]);
    age.push_back(s.age[i]);
    if (use_reference) anchors.push_back(std::move(s.anchors[i]));
    cv::circle(mask, pi, r, cv::Scalar(0), -1);
  }
  const int want = options_.max_features - static_cast<int>(pts.size());
  if (want > 0) {
    std::vector<cv::Point2f> corners;
    cv::goodFeaturesToTrack(cur, corners, want, options_.corner_quality, options_.min_distance_px, mask);
    // Sub-pixel corner positions (OpenCV's 5x5 search window, 40 iterations / 0.001 px as in its samples).
    if (options_.subpixel_corners && !corners.empty())
      cv::cornerSubPix(cur, corners, cv::Size(2, 2), cv::Size(-1, -1),
                       cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 40, 0.001));
    for (const auto& c : corners) {
      pts.push_back(c);
      ids.push_back(s.next_id++);
      age.push_back(1);
      if (use_reference) {
        anchors.emplace_back();
        MakeAnchor(cur_f, c, half, &anchors.back());
      }
    }
  }
  s.pts = std::move(pts);
  s.ids = std::move(ids);
  s.age = std::move(age);
  s.anchors = std::move(anchors);
  s.prev = cur;
  s.prev_pyr = std::move(cur_pyr);
  std::vector<FeatureObservation> out;
  out.reserve(s.pts.size());
  if (options_.epipolar_span_frames > 0) {
    std::unordered_map<uint64_t, cv::Point2f> now;
    for (size_t i = 0; i < s.pts.size(); ++i) now[s.ids[i]] = s.pts[i];
    s.history.push_back(std::move(now));
    while (static_cast<int>(s.history.size()) > options_.epipolar_span_frames) s.history.pop_front();
  }
  for (size_t i = 0; i < s.pts.size(); ++i) out.push_back({s.ids[i], s.pts[i].x, s.pts[i].y});
  return out;
}

}  // namespace skygvins::vio
