#include "tools/dataset/dataset_info.h"

#include <yaml-cpp/yaml.h>

#include <charconv>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

namespace skygvins::dataset {
namespace {

// Shortest text that reads back to the same double (std::to_chars round-trip guarantee).
std::string Num(double v) {
  char buf[64];
  auto r = std::to_chars(buf, buf + sizeof(buf), v);
  return std::string(buf, r.ptr);
}

struct Ctx {
  std::string source;
  std::string* error;
  bool ok = true;
  void Fail(const std::string& key, const std::string& what) {
    if (ok && error) *error = source + ": " + key + ": " + what;
    ok = false;
  }
};

// Every mapping is checked for unknown keys.
void CheckKeys(Ctx& c, const YAML::Node& n, const std::string& path, const std::set<std::string>& allowed) {
  if (!n.IsMap()) {
    c.Fail(path, "expected a mapping");
    return;
  }
  for (const auto& kv : n) {
    const std::string k = kv.first.as<std::string>();
    if (!allowed.count(k)) c.Fail(path.empty() ? k : path + "." + k, "unknown key");
  }
}

template <typename T>
void Get(Ctx& c, const YAML::Node& n, const std::string& path, const char* key, T* out, bool required = true) {
  const std::string full = path.empty() ? key : path + "." + key;
  if (!n[key]) {
    if (required) c.Fail(full, "missing");
    return;
  }
  try {
    *out = n[key].as<T>();
  } catch (const YAML::Exception&) {
    c.Fail(full, "wrong type (line " + std::to_string(n[key].Mark().line + 1) + ")");
    return;
  }
  if constexpr (std::is_floating_point_v<T>) {
    if (!std::isfinite(*out)) c.Fail(full, "not finite");
  }
}

void GetPose(Ctx& c, const YAML::Node& n, const std::string& path, const char* key, Eigen::Isometry3d* T) {
  const std::string full = path + "." + key;
  std::vector<double> v;
  Get(c, n, path, key, &v);
  if (!c.ok) return;
  if (v.size() != 16) return c.Fail(full, "expected 16 numbers (4x4 row-major)");
  Eigen::Matrix4d M;
  for (int i = 0; i < 16; ++i) M(i / 4, i % 4) = v[i];
  const Eigen::Matrix3d R = M.topLeftCorner<3, 3>();
  if ((R * R.transpose() - Eigen::Matrix3d::Identity()).norm() > 1e-6 || R.determinant() < 0)
    return c.Fail(full, "rotation part is not a rotation matrix");
  if ((M.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).norm() > 1e-12) return c.Fail(full, "last row must be 0 0 0 1");
  T->matrix() = M;
}

void GetVec3(Ctx& c, const YAML::Node& n, const std::string& path, const char* key, Eigen::Vector3d* p) {
  std::vector<double> v;
  Get(c, n, path, key, &v);
  if (!c.ok) return;
  if (v.size() != 3) return c.Fail(path + "." + key, "expected 3 numbers");
  *p = Eigen::Vector3d(v[0], v[1], v[2]);
}

void ParseCamera(Ctx& c, const YAML::Node& root, const char* name, CameraInfo* cam) {
  const YAML::Node n = root[name];
  if (!n) {
    cam->enabled = false;
    return;
  }
  const std::string p = std::string("cameras.") + name;
  CheckKeys(c, n, p, {"enabled", "rate_hz", "T_b_c", "pixel_noise_px", "images", "intrinsics"});
  Get(c, n, p, "enabled", &cam->enabled);
  Get(c, n, p, "rate_hz", &cam->rate_hz);
  Get(c, n, p, "pixel_noise_px", &cam->pixel_noise_px, false);
  Get(c, n, p, "images", &cam->images, false);
  GetPose(c, n, p, "T_b_c", &cam->T_b_c);
  const YAML::Node in = n["intrinsics"];
  const std::string pi = p + ".intrinsics";
  if (!in) return c.Fail(pi, "missing");
  CheckKeys(c, in, pi, {"model", "width", "height", "fx", "fy", "cx", "cy", "alpha", "k", "fov_deg"});
  auto& I = cam->intrinsics;
  Get(c, in, pi, "model", &I.model);
  Get(c, in, pi, "width", &I.width);
  Get(c, in, pi, "height", &I.height);
  Get(c, in, pi, "fx", &I.fx);
  Get(c, in, pi, "fy", &I.fy);
  Get(c, in, pi, "cx", &I.cx);
  Get(c, in, pi, "cy", &I.cy);
  Get(c, in, pi, "alpha", &I.alpha, false);
  Get(c, in, pi, "fov_deg", &I.fov_deg, false);
  std::vector<double> k;
  Get(c, in, pi, "k", &k, false);
  if (c.ok && !k.empty()) {
    if (k.size() != 4) return c.Fail(pi + ".k", "expected 4 numbers");
    for (int i = 0; i < 4; ++i) I.k[i] = k[i];
  }
  if (c.ok && I.model != "pinhole" && I.model != "kannala_brandt")
    c.Fail(pi + ".model", "must be pinhole or kannala_brandt, got '" + I.model + "'");
}

std::string PoseText(const Eigen::Isometry3d& T) {
  std::string s = "[";
  for (int i = 0; i < 16; ++i) s += (i ? ", " : "") + Num(T.matrix()(i / 4, i % 4));
  return s + "]";
}

void EmitCamera(std::ostringstream& o, const char* name, const CameraInfo& c) {
  const auto& I = c.intrinsics;
  o << "  " << name << ":\n"
    << "    enabled: " << (c.enabled ? "true" : "false") << "\n"
    << "    rate_hz: " << Num(c.rate_hz) << "\n"
    << "    pixel_noise_px: " << Num(c.pixel_noise_px) << "\n"
    << "    T_b_c: " << PoseText(c.T_b_c) << "\n";
  // Only written when true, so datasets without images keep their exact bytes.
  if (c.images) o << "    images: true  # cam0/data/<t_ns>.png, listed in cam0/data.csv\n";
  o
    << "    intrinsics:\n"
    << "      model: " << I.model << "\n"
    << "      width: " << I.width << "\n"
    << "      height: " << I.height << "\n"
    << "      fx: " << Num(I.fx) << "\n      fy: " << Num(I.fy) << "\n"
    << "      cx: " << Num(I.cx) << "\n      cy: " << Num(I.cy) << "\n"
    << "      alpha: " << Num(I.alpha) << "\n"
    << "      k: [" << Num(I.k[0]) << ", " << Num(I.k[1]) << ", " << Num(I.k[2]) << ", " << Num(I.k[3]) << "]\n"
    << "      fov_deg: " << Num(I.fov_deg) << "\n";
}

}  // namespace

bool ParseDatasetInfo(const std::string& yaml_text, const std::string& source, DatasetInfo* out,
                      std::string* error) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    if (error) *error = source + ":" + std::to_string(e.mark.line + 1) + ": YAML syntax error: " + e.msg;
    return false;
  }
  Ctx c{source, error};
  DatasetInfo d;
  CheckKeys(c, root, "",
            {"format_version", "scenario", "seed", "duration_s", "t_start_ns", "t_end_ns", "anchor", "imu",
             "cameras", "gnss", "generator", "files"});
  if (!c.ok) return false;
  Get(c, root, "", "format_version", &d.format_version);
  if (c.ok && d.format_version != kFormatVersion)
    c.Fail("format_version", "unsupported " + std::to_string(d.format_version));
  Get(c, root, "", "scenario", &d.scenario);
  Get(c, root, "", "seed", &d.seed);
  Get(c, root, "", "duration_s", &d.duration_s);
  Get(c, root, "", "t_start_ns", &d.t_start_ns);
  Get(c, root, "", "t_end_ns", &d.t_end_ns);
  Get(c, root, "", "generator", &d.generator, false);
  if (!c.ok) return false;
  if (const YAML::Node a = root["anchor"]) {
    CheckKeys(c, a, "anchor", {"lat_deg", "lon_deg", "height_m"});
    Get(c, a, "anchor", "lat_deg", &d.anchor_lat_deg);
    Get(c, a, "anchor", "lon_deg", &d.anchor_lon_deg);
    Get(c, a, "anchor", "height_m", &d.anchor_height_m);
  } else {
    c.Fail("anchor", "missing");
  }
  if (const YAML::Node n = root["imu"]) {
    CheckKeys(c, n, "imu",
              {"rate_hz", "accelerometer_noise_density", "accelerometer_random_walk", "gyroscope_noise_density",
               "gyroscope_random_walk", "gravity_mps2", "T_b_i", "file"});
    Get(c, n, "imu", "rate_hz", &d.imu.rate_hz);
    Get(c, n, "imu", "accelerometer_noise_density", &d.imu.accelerometer_noise_density);
    Get(c, n, "imu", "accelerometer_random_walk", &d.imu.accelerometer_random_walk);
    Get(c, n, "imu", "gyroscope_noise_density", &d.imu.gyroscope_noise_density);
    Get(c, n, "imu", "gyroscope_random_walk", &d.imu.gyroscope_random_walk);
    Get(c, n, "imu", "gravity_mps2", &d.imu.gravity_mps2);
    GetPose(c, n, "imu", "T_b_i", &d.imu.T_b_i);
  } else {
    c.Fail("imu", "missing");
  }
  if (const YAML::Node n = root["cameras"]) {
    CheckKeys(c, n, "cameras", {"forward", "sky"});
    ParseCamera(c, n, "forward", &d.forward);
    ParseCamera(c, n, "sky", &d.sky);
  }
  if (const YAML::Node n = root["gnss"]) {
    CheckKeys(c, n, "gnss",
              {"enabled", "rate_hz", "systems", "p_b_ant", "obs_file", "nav_file", "orbit_source", "code_noise_m",
               "doppler_noise_hz"});
    Get(c, n, "gnss", "enabled", &d.gnss.enabled);
    Get(c, n, "gnss", "rate_hz", &d.gnss.rate_hz);
    Get(c, n, "gnss", "systems", &d.gnss.systems);
    GetVec3(c, n, "gnss", "p_b_ant", &d.gnss.p_b_ant);
    Get(c, n, "gnss", "obs_file", &d.gnss.obs_file);
    Get(c, n, "gnss", "nav_file", &d.gnss.nav_file);
    Get(c, n, "gnss", "orbit_source", &d.gnss.orbit_source, false);
    Get(c, n, "gnss", "code_noise_m", &d.gnss.code_noise_m, false);
    Get(c, n, "gnss", "doppler_noise_hz", &d.gnss.doppler_noise_hz, false);
  }
  if (!c.ok) return false;
  if (!ValidateDatasetInfo(d, error)) {
    if (error) *error = source + ": " + *error;
    return false;
  }
  *out = d;
  return true;
}

bool ValidateDatasetInfo(const DatasetInfo& d, std::string* error) {
  auto fail = [&](const std::string& k, const std::string& w) {
    if (error) *error = k + ": " + w;
    return false;
  };
  if (d.duration_s <= 0) return fail("duration_s", "must be > 0");
  if (d.t_end_ns < d.t_start_ns) return fail("t_end_ns", "before t_start_ns");
  if (std::abs(d.anchor_lat_deg) > 90) return fail("anchor.lat_deg", "outside [-90, 90]");
  if (std::abs(d.anchor_lon_deg) > 180) return fail("anchor.lon_deg", "outside [-180, 180]");
  if (!(d.imu.rate_hz > 0)) return fail("imu.rate_hz", "must be > 0");
  if (d.imu.accelerometer_noise_density < 0 || d.imu.accelerometer_random_walk < 0 ||
      d.imu.gyroscope_noise_density < 0 || d.imu.gyroscope_random_walk < 0)
    return fail("imu", "noise parameters must be >= 0");
  if (!(d.imu.gravity_mps2 > 9 && d.imu.gravity_mps2 < 10.5)) return fail("imu.gravity_mps2", "outside (9, 10.5)");
  for (const auto* pc : {&d.forward, &d.sky}) {
    const std::string name = pc == &d.forward ? "cameras.forward" : "cameras.sky";
    if (!pc->enabled) continue;
    if (!(pc->rate_hz > 0)) return fail(name + ".rate_hz", "must be > 0");
    const auto& I = pc->intrinsics;
    if (I.width <= 0 || I.height <= 0) return fail(name + ".intrinsics.width", "image size must be > 0");
    if (!(I.fx > 0) || !(I.fy > 0)) return fail(name + ".intrinsics.fx", "focal lengths must be > 0");
    if (pc->pixel_noise_px < 0) return fail(name + ".pixel_noise_px", "must be >= 0");
    if (pc->images && pc != &d.forward) return fail(name + ".images", "only the forward camera has rendered images");
  }
  if (d.gnss.enabled) {
    if (!(d.gnss.rate_hz > 0 && d.gnss.rate_hz <= 20)) return fail("gnss.rate_hz", "must be in (0, 20]");
    if (d.gnss.systems.empty() || d.gnss.systems.find_first_not_of("GREC") != std::string::npos)
      return fail("gnss.systems", "letters from GREC expected");
    if (d.gnss.code_noise_m < 0 || d.gnss.doppler_noise_hz < 0) return fail("gnss", "noise must be >= 0");
  }
  return true;
}

bool ReadDatasetInfo(const std::string& path, DatasetInfo* out, std::string* error) {
  std::ifstream f(path);
  if (!f) {
    if (error) *error = path + ": cannot open";
    return false;
  }
  std::stringstream ss;
  ss << f.rdbuf();
  return ParseDatasetInfo(ss.str(), path, out, error);
}

std::string FormatDatasetInfo(const DatasetInfo& d) {
  std::ostringstream o;
  o << "# Sky-GVINS dataset description; format: proto/dataset.md\n"
    << "format_version: " << d.format_version << "\n"
    << "generator: \"" << d.generator << "\"\n"
    << "scenario: " << d.scenario << "\n"
    << "seed: " << d.seed << "\n"
    << "duration_s: " << Num(d.duration_s) << "\n"
    << "# all t_ns: GPS time, ns since 1980-01-06 00:00:00 GPST\n"
    << "t_start_ns: " << d.t_start_ns << "\n"
    << "t_end_ns: " << d.t_end_ns << "\n"
    << "anchor:  # origin of the ENU world frame (WGS-84, ellipsoidal height)\n"
    << "  lat_deg: " << Num(d.anchor_lat_deg) << "\n"
    << "  lon_deg: " << Num(d.anchor_lon_deg) << "\n"
    << "  height_m: " << Num(d.anchor_height_m) << "\n"
    << "files:\n  imu: imu.csv\n  groundtruth: groundtruth.tum\n  tracks: cam0/tracks.csv\n"
    << "  sky: sky/\n  sky_gt: sky_gt/\n  gnss_truth: gnss_truth.csv\n"
    << "imu:\n"
    << "  rate_hz: " << Num(d.imu.rate_hz) << "\n"
    << "  accelerometer_noise_density: " << Num(d.imu.accelerometer_noise_density) << "  # m/s^2/sqrt(Hz)\n"
    << "  accelerometer_random_walk: " << Num(d.imu.accelerometer_random_walk) << "  # m/s^3/sqrt(Hz)\n"
    << "  gyroscope_noise_density: " << Num(d.imu.gyroscope_noise_density) << "  # rad/s/sqrt(Hz)\n"
    << "  gyroscope_random_walk: " << Num(d.imu.gyroscope_random_walk) << "  # rad/s^2/sqrt(Hz)\n"
    << "  gravity_mps2: " << Num(d.imu.gravity_mps2) << "\n"
    << "  T_b_i: " << PoseText(d.imu.T_b_i) << "\n"
    << "cameras:\n";
  EmitCamera(o, "forward", d.forward);
  EmitCamera(o, "sky", d.sky);
  o << "gnss:\n"
    << "  enabled: " << (d.gnss.enabled ? "true" : "false") << "\n"
    << "  rate_hz: " << Num(d.gnss.rate_hz) << "\n"
    << "  systems: " << d.gnss.systems << "\n"
    << "  p_b_ant: [" << Num(d.gnss.p_b_ant.x()) << ", " << Num(d.gnss.p_b_ant.y()) << ", "
    << Num(d.gnss.p_b_ant.z()) << "]\n"
    << "  obs_file: " << d.gnss.obs_file << "\n"
    << "  nav_file: " << d.gnss.nav_file << "\n"
    << "  orbit_source: \"" << d.gnss.orbit_source << "\"\n"
    << "  code_noise_m: " << Num(d.gnss.code_noise_m) << "\n"
    << "  doppler_noise_hz: " << Num(d.gnss.doppler_noise_hz) << "\n";
  return o.str();
}

bool WriteDatasetInfo(const std::string& path, const DatasetInfo& info, std::string* error) {
  std::ofstream f(path, std::ios::binary);
  f << FormatDatasetInfo(info);
  if (!f) {
    if (error) *error = path + ": write failed";
    return false;
  }
  return true;
}

}  // namespace skygvins::dataset
