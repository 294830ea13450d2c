#include "estimator/camera/camera_yaml.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <iomanip>
#include <istream>
#include <limits>
#include <map>
#include <ostream>
#include <set>
#include <sstream>

#include <yaml-cpp/yaml.h>

namespace skygvins::camera {
namespace {

struct ParseError {
  std::string msg;
};

struct Scalar {
  double value = 0.0;
  int line = 0;
};

int LineOf(const YAML::Node& n) { return n.Mark().line + 1; }

[[noreturn]] void Fail(const YAML::Node& n, const std::string& msg) {
  throw ParseError{std::to_string(LineOf(n)) + ": " + msg};
}

double AsNumber(const YAML::Node& n, const std::string& key) {
  if (!n.IsScalar()) Fail(n, "key '" + key + "': expected a number");
  const std::string s = n.Scalar();
  size_t used = 0;
  double v = 0.0;
  try {
    v = std::stod(s, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != s.size()) Fail(n, "key '" + key + "': expected a number, got '" + s + "'");
  if (!std::isfinite(v)) Fail(n, "key '" + key + "': value is not finite");
  return v;
}

int AsInt(const YAML::Node& n, const std::string& key) {
  const double v = AsNumber(n, key);
  if (v != std::floor(v) || v < 1 || v > 65536) Fail(n, "key '" + key + "': expected a positive integer");
  return static_cast<int>(v);
}

std::vector<double> AsNumberList(const YAML::Node& n, const std::string& key, size_t min_n, size_t max_n) {
  if (!n.IsSequence()) Fail(n, "key '" + key + "': expected a list");
  if (n.size() < min_n || n.size() > max_n)
    Fail(n, "key '" + key + "': expected " + std::to_string(min_n) +
                (min_n == max_n ? "" : ".." + std::to_string(max_n)) + " numbers, got " + std::to_string(n.size()));
  std::vector<double> out;
  for (const auto& e : n) out.push_back(AsNumber(e, key));
  return out;
}

std::string Lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

void ParseKalibr(const YAML::Node& node, CameraParams* p) {
  static const std::set<std::string> kIgnored = {"T_cam_imu", "T_cn_cnm1", "rostopic", "cam_overlaps",
                                                 "timeshift_cam_imu", "camera_name"};
  static const std::set<std::string> kKnown = {"camera_model", "intrinsics", "distortion_model",
                                               "distortion_coeffs", "resolution", "fov_deg"};
  for (const auto& kv : node) {
    const std::string k = kv.first.as<std::string>();
    if (!kKnown.count(k) && !kIgnored.count(k)) Fail(kv.first, "unknown key '" + k + "'");
  }
  for (const char* req : {"camera_model", "intrinsics", "resolution"})
    if (!node[req]) Fail(node, std::string("missing key '") + req + "'");
  const std::string model = Lower(node["camera_model"].as<std::string>());
  if (model != "pinhole")
    Fail(node["camera_model"], "camera_model '" + model + "' is not supported (only pinhole with equidistant/radtan)");
  const std::string dm = node["distortion_model"] ? Lower(node["distortion_model"].as<std::string>()) : "none";
  const auto intr = AsNumberList(node["intrinsics"], "intrinsics", 4, 4);
  p->fx = intr[0];
  p->fy = intr[1];
  p->cx = intr[2];
  p->cy = intr[3];
  const YAML::Node res = node["resolution"];
  if (!res.IsSequence() || res.size() != 2) Fail(res, "key 'resolution': expected [width, height]");
  p->width = AsInt(res[0], "resolution");
  p->height = AsInt(res[1], "resolution");
  std::vector<double> d;
  if (dm == "equidistant" || dm == "fisheye") {
    p->model = CameraModelType::kKannalaBrandt;
    if (!node["distortion_coeffs"]) Fail(node, "missing key 'distortion_coeffs'");
    d = AsNumberList(node["distortion_coeffs"], "distortion_coeffs", 4, 4);
  } else if (dm == "radtan" || dm == "plumb_bob") {
    p->model = CameraModelType::kPinholeRadtan;
    if (!node["distortion_coeffs"]) Fail(node, "missing key 'distortion_coeffs'");
    d = AsNumberList(node["distortion_coeffs"], "distortion_coeffs", 4, 5);
  } else if (dm == "none") {
    p->model = CameraModelType::kPinholeRadtan;
  } else {
    Fail(node["distortion_model"], "distortion_model '" + dm + "' is not supported (equidistant, radtan, none)");
  }
  for (size_t i = 0; i < d.size(); ++i) p->dist[i] = d[i];
  if (node["fov_deg"]) p->fov_deg = AsNumber(node["fov_deg"], "fov_deg");
}

void CollectScalars(const YAML::Node& map, const std::set<std::string>& allowed, const std::string& where,
                    std::map<std::string, Scalar>* out) {
  for (const auto& kv : map) {
    const std::string k = kv.first.as<std::string>();
    if (!allowed.count(k)) Fail(kv.first, "unknown key '" + k + "'" + where);
    if (out->count(k)) Fail(kv.first, "key '" + k + "' given twice");
    (*out)[k] = Scalar{AsNumber(kv.second, k), LineOf(kv.first)};
  }
}

void ParseFlat(const YAML::Node& root, CameraParams* p) {
  static const std::set<std::string> kCoeffs = {"fx", "fy", "cx", "cy", "alpha", "k1", "k2", "k3", "k4",
                                                "k5", "p1", "p2", "mu", "mv", "u0", "v0"};
  std::map<std::string, Scalar> vals;
  bool have_model = false, have_w = false, have_h = false;
  for (const auto& kv : root) {
    const std::string k = kv.first.as<std::string>();
    if (k == "model_type") {
      const std::string m = Lower(kv.second.as<std::string>());
      if (m == "kannala_brandt" || m == "equidistant" || m == "fisheye") {
        p->model = CameraModelType::kKannalaBrandt;
      } else if (m == "pinhole" || m == "radtan" || m == "pinhole-radtan" || m == "pinhole_radtan") {
        p->model = CameraModelType::kPinholeRadtan;
      } else {
        Fail(kv.second, "model_type '" + kv.second.as<std::string>() + "' is not supported (KANNALA_BRANDT, PINHOLE)");
      }
      have_model = true;
    } else if (k == "camera_name") {
      continue;
    } else if (k == "image_width") {
      p->width = AsInt(kv.second, k);
      have_w = true;
    } else if (k == "image_height") {
      p->height = AsInt(kv.second, k);
      have_h = true;
    } else if (k == "fov_deg") {
      p->fov_deg = AsNumber(kv.second, k);
    } else if (k == "projection_parameters" || k == "distortion_parameters") {
      if (!kv.second.IsMap()) Fail(kv.second, "key '" + k + "': expected a map");
      CollectScalars(kv.second, kCoeffs, " in " + k, &vals);
    } else if (kCoeffs.count(k)) {
      if (vals.count(k)) Fail(kv.first, "key '" + k + "' given twice");
      vals[k] = Scalar{AsNumber(kv.second, k), LineOf(kv.first)};
    } else {
      Fail(kv.first, "unknown key '" + k + "'");
    }
  }
  if (!have_model) Fail(root, "missing key 'model_type'");
  if (!have_w) Fail(root, "missing key 'image_width'");
  if (!have_h) Fail(root, "missing key 'image_height'");
  auto take = [&](const char* name, bool required, double* dst) {
    auto it = vals.find(name);
    if (it == vals.end()) {
      if (required) Fail(root, std::string("missing key '") + name + "'");
      return;
    }
    *dst = it->second.value;
    vals.erase(it);
  };
  const bool camodocal_kb = p->model == CameraModelType::kKannalaBrandt && vals.count("mu");
  if (camodocal_kb) {
    take("mu", true, &p->fx);
    take("mv", true, &p->fy);
    take("u0", true, &p->cx);
    take("v0", true, &p->cy);
    const char* ks[] = {"k2", "k3", "k4", "k5"};  // camodocal k2..k5 == cv::fisheye k1..k4
    for (int i = 0; i < 4; ++i) take(ks[i], true, &p->dist[i]);
  } else {
    take("fx", true, &p->fx);
    take("fy", true, &p->fy);
    take("cx", true, &p->cx);
    take("cy", true, &p->cy);
    if (p->model == CameraModelType::kKannalaBrandt) {
      const char* ks[] = {"k1", "k2", "k3", "k4"};
      for (int i = 0; i < 4; ++i) take(ks[i], true, &p->dist[i]);
    } else {
      take("k1", true, &p->dist[0]);
      take("k2", true, &p->dist[1]);
      take("p1", true, &p->dist[2]);
      take("p2", true, &p->dist[3]);
      take("k3", false, &p->dist[4]);
    }
  }
  take("alpha", false, &p->alpha);
  if (!vals.empty()) {
    const auto& [k, s] = *vals.begin();
    throw ParseError{std::to_string(s.line) + ": key '" + k + "' does not belong to model " +
                     CameraModelTypeName(p->model)};
  }
}

}  // namespace

bool ParseCameraYaml(std::istream& in, CameraParams* out, std::string* error, const std::string& source) {
  auto fail = [&](const std::string& msg) {
    if (error) *error = source + ":" + msg;
    return false;
  };
  std::stringstream ss;
  ss << in.rdbuf();
  std::string text = ss.str();
  if (text.rfind("%YAML:", 0) == 0) text.erase(0, text.find('\n'));  // OpenCV header; keep line count
  CameraParams p;
  try {
    const YAML::Node root = YAML::Load(text);
    if (!root.IsMap()) return fail("1: expected a map of camera parameters");
    YAML::Node node = root;
    if (root["cam0"]) {
      for (const auto& kv : root) {
        const std::string k = kv.first.as<std::string>();
        if (k.size() < 4 || k.rfind("cam", 0) != 0 || !std::all_of(k.begin() + 3, k.end(), ::isdigit))
          Fail(kv.first, "unknown key '" + k + "' in a Kalibr camchain");
      }
      node = root["cam0"];
      if (!node.IsMap()) Fail(node, "key 'cam0': expected a map");
      ParseKalibr(node, &p);
    } else if (root["camera_model"] || root["intrinsics"]) {
      ParseKalibr(root, &p);
    } else {
      ParseFlat(root, &p);
    }
  } catch (const ParseError& e) {
    return fail(e.msg);
  } catch (const YAML::Exception& e) {
    return fail(std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  std::string why;
  if (!p.IsValid(&why)) return fail(" invalid camera: " + why);
  *out = p;
  return true;
}

void WriteCameraYaml(const CameraParams& p, std::ostream& out) {
  const auto old_prec = out.precision(std::numeric_limits<double>::max_digits10);
  out << "model_type: " << CameraModelTypeName(p.model) << "\n";
  out << "image_width: " << p.width << "\n";
  out << "image_height: " << p.height << "\n";
  if (p.fov_deg > 0.0) out << "fov_deg: " << p.fov_deg << "\n";
  out << "distortion_parameters:\n";
  if (p.model == CameraModelType::kKannalaBrandt) {
    for (int i = 0; i < 4; ++i) out << "  k" << (i + 1) << ": " << p.dist[i] << "\n";
  } else {
    out << "  k1: " << p.dist[0] << "\n  k2: " << p.dist[1] << "\n  p1: " << p.dist[2] << "\n  p2: " << p.dist[3]
        << "\n  k3: " << p.dist[4] << "\n";
  }
  out << "projection_parameters:\n";
  out << "  fx: " << p.fx << "\n  fy: " << p.fy << "\n  cx: " << p.cx << "\n  cy: " << p.cy << "\n  alpha: " << p.alpha
      << "\n";
  out.precision(old_prec);
}

}  // namespace skygvins::camera
