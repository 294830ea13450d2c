#include "tools/eval/eval.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <Eigen/SVD>

namespace skygvins::eval {

bool ParseAlign(const std::string& s, Align* a) {
  if (s == "none") *a = Align::kNone;
  else if (s == "se3") *a = Align::kSe3;
  else if (s == "sim3") *a = Align::kSim3;
  else return false;
  return true;
}

const char* AlignName(Align a) {
  switch (a) {
    case Align::kNone: return "none";
    case Align::kSe3: return "se3";
    case Align::kSim3: return "sim3";
  }
  return "?";
}

Stats ComputeStats(std::vector<double> v) {
  Stats s;
  s.n = static_cast<int>(v.size());
  if (v.empty()) return s;
  double sum = 0, sq = 0;
  for (double x : v) {
    sum += x;
    sq += x * x;
  }
  s.mean = sum / s.n;
  s.rmse = std::sqrt(sq / s.n);
  s.std = std::sqrt(std::max(0.0, sq / s.n - s.mean * s.mean));  // population std, as numpy/evo
  std::sort(v.begin(), v.end());
  s.min = v.front();
  s.max = v.back();
  s.median = s.n % 2 ? v[s.n / 2] : 0.5 * (v[s.n / 2 - 1] + v[s.n / 2]);
  return s;
}

bool Umeyama(const std::vector<Eigen::Vector3d>& src, const std::vector<Eigen::Vector3d>& dst, bool with_scale,
             Eigen::Matrix3d* R, Eigen::Vector3d* t, double* s) {
  const size_t n = src.size();
  if (n < 3 || dst.size() != n) return false;
  Eigen::Vector3d mu_s = Eigen::Vector3d::Zero(), mu_d = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < n; ++i) {
    mu_s += src[i];
    mu_d += dst[i];
  }
  mu_s /= n;
  mu_d /= n;
  Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
  double var_s = 0;
  for (size_t i = 0; i < n; ++i) {
    C += (dst[i] - mu_d) * (src[i] - mu_s).transpose();
    var_s += (src[i] - mu_s).squaredNorm();
  }
  C /= n;
  var_s /= n;
  if (var_s < 1e-18) return false;
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(C, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d S = Eigen::Matrix3d::Identity();
  if (svd.matrixU().determinant() * svd.matrixV().determinant() < 0) S(2, 2) = -1;
  *R = svd.matrixU() * S * svd.matrixV().transpose();
  *s = with_scale ? (svd.singularValues().asDiagonal() * S).trace() / var_s : 1.0;
  *t = mu_d - *s * *R * mu_s;
  return true;
}

bool Evaluate(const std::vector<dataset::StampedPose>& gt, const std::vector<dataset::StampedPose>& est,
              const EvalOptions& opt, EvalResult* out, std::string* error) {
  EvalResult r;
  const TimeNs max_dt = SecToNs(opt.max_dt_s);
  std::vector<dataset::StampedPose> e_m;
  for (const auto& e : est) {
    auto it = std::lower_bound(gt.begin(), gt.end(), e.t_ns,
                               [](const dataset::StampedPose& g, TimeNs t) { return g.t_ns < t; });
    const dataset::StampedPose* best = nullptr;
    TimeNs best_dt = max_dt + 1;
    for (auto c : {it, it == gt.begin() ? gt.end() : it - 1}) {
      if (c == gt.end()) continue;
      const TimeNs d = std::llabs(c->t_ns - e.t_ns);
      if (d < best_dt) {
        best_dt = d;
        best = &*c;
      }
    }
    if (best && best_dt <= max_dt) {
      r.gt_matched.push_back(*best);
      e_m.push_back(e);
    }
  }
  r.matched = static_cast<int>(e_m.size());
  if (r.matched == 0) {
    if (error) *error = "no estimate pose has a ground-truth pose within " + std::to_string(opt.max_dt_s) + " s";
    return false;
  }
  if (opt.align != Align::kNone) {
    std::vector<Eigen::Vector3d> src, dst;
    for (int i = 0; i < r.matched; ++i) {
      src.push_back(e_m[i].p);
      dst.push_back(r.gt_matched[i].p);
    }
    if (!Umeyama(src, dst, opt.align == Align::kSim3, &r.R, &r.t, &r.scale)) {
      if (error) *error = "alignment degenerate (needs >= 3 distinct matched positions)";
      return false;
    }
  }
  const Eigen::Quaterniond q_align(r.R);
  std::vector<double> e_all, e_h, e_v;
  for (int i = 0; i < r.matched; ++i) {
    dataset::StampedPose a = e_m[i];
    a.p = r.scale * (r.R * e_m[i].p) + r.t;
    a.q = (q_align * e_m[i].q).normalized();
    r.est_aligned.push_back(a);
    const Eigen::Vector3d d = a.p - r.gt_matched[i].p;
    e_all.push_back(d.norm());
    e_h.push_back(d.head<2>().norm());
    e_v.push_back(std::abs(d.z()));
  }
  r.ate_errors = e_all;
  r.ate = ComputeStats(e_all);
  r.ate_horizontal = ComputeStats(e_h);
  r.ate_vertical = ComputeStats(e_v);
  std::vector<double> rt, rr;
  const int delta = std::max(1, opt.rpe_delta);
  for (int i = 0; i + delta < r.matched; ++i) {
    const int j = i + delta;
    auto iso = [](const dataset::StampedPose& p) {
      Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
      T.linear() = p.q.toRotationMatrix();
      T.translation() = p.p;
      return T;
    };
    const Eigen::Isometry3d dg = iso(r.gt_matched[i]).inverse() * iso(r.gt_matched[j]);
    const Eigen::Isometry3d de = iso(r.est_aligned[i]).inverse() * iso(r.est_aligned[j]);
    const Eigen::Isometry3d E = dg.inverse() * de;
    rt.push_back(E.translation().norm());
    rr.push_back(Eigen::AngleAxisd(E.linear()).angle() * 180.0 / 3.14159265358979323846);
  }
  r.rpe_trans = ComputeStats(rt);
  r.rpe_rot_deg = ComputeStats(rr);
  *out = std::move(r);
  return true;
}

std::string FormatReport(const EvalResult& r, const EvalOptions& opt) {
  char buf[1024];
  auto line = [&](const char* name, const Stats& s, const char* unit) {
    char l[256];
    std::snprintf(l, sizeof(l), "%-16s rmse %.4f  mean %.4f  median %.4f  std %.4f  min %.4f  max %.4f  %s (n=%d)\n",
                  name, s.rmse, s.mean, s.median, s.std, s.min, s.max, unit, s.n);
    return std::string(l);
  };
  std::snprintf(buf, sizeof(buf), "matched poses: %d   alignment: %s   scale: %.6f\n", r.matched, AlignName(opt.align),
                r.scale);
  std::string s = buf;
  s += line("ATE", r.ate, "m");
  s += line("ATE horizontal", r.ate_horizontal, "m");
  s += line("ATE vertical", r.ate_vertical, "m");
  std::snprintf(buf, sizeof(buf), "RPE (delta %d frames):\n", opt.rpe_delta);
  s += buf;
  s += line("RPE translation", r.rpe_trans, "m");
  s += line("RPE rotation", r.rpe_rot_deg, "deg");
  return s;
}

}  // namespace skygvins::eval
