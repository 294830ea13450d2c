#pragma once
// dataset.yaml: the description of one dataset folder (proto/dataset.md documents every key).
// Reader and writer; unknown keys are errors, every error names file and key.
#include <array>
#include <cstdint>
#include <string>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "estimator/common/time.h"

namespace skygvins::dataset {

inline constexpr int kFormatVersion = 1;

// Intrinsics in the Kalibr / OpenCV convention. model "pinhole" (no distortion: k = 0) or
// "kannala_brandt" (cv::fisheye: k1..k4). Pixel (0,0) is the centre of the top-left pixel.
struct CameraIntrinsics {
  std::string model = "pinhole";
  int width = 0, height = 0;
  double fx = 0, fy = 0, cx = 0, cy = 0, alpha = 0;
  std::array<double, 4> k{};  // KB k1..k4 (pinhole: radtan k1 k2 p1 p2, all zero here)
  double fov_deg = 0;         // full field of view, 0 = not stated
};

struct CameraInfo {
  bool enabled = false;
  double rate_hz = 0;
  CameraIntrinsics intrinsics;
  Eigen::Isometry3d T_b_c = Eigen::Isometry3d::Identity();  // camera pose in the body frame
  double pixel_noise_px = 0;                               // forward camera: track noise sigma
  bool images = false;  // forward camera: rendered images in cam0/data/<t_ns>.png listed in cam0/data.csv
};

struct ImuInfo {
  double rate_hz = 200;
  // Continuous-time noise (Kalibr imu.yaml names and units).
  double accelerometer_noise_density = 2.0e-3;  // m/s^2/sqrt(Hz)
  double accelerometer_random_walk = 3.0e-4;    // m/s^3/sqrt(Hz)
  double gyroscope_noise_density = 1.7e-4;      // rad/s/sqrt(Hz)
  double gyroscope_random_walk = 2.0e-5;        // rad/s^2/sqrt(Hz)
  double gravity_mps2 = 9.7946;                 // magnitude used to make imu.csv
  Eigen::Isometry3d T_b_i = Eigen::Isometry3d::Identity();
};

struct GnssInfo {
  bool enabled = false;
  double rate_hz = 10;
  std::string systems = "GREC";
  Eigen::Vector3d p_b_ant = Eigen::Vector3d::Zero();  // antenna phase centre in the body frame
  std::string obs_file = "gnss/obs.rnx";
  std::string nav_file = "gnss/nav.rnx";
  std::string orbit_source = "nominal";  // "nominal" or the --nav file name it came from
  double code_noise_m = 0.5;     // LOS pseudorange sigma at zenith (1 sigma)
  double doppler_noise_hz = 0.1;
};

struct DatasetInfo {
  int format_version = kFormatVersion;
  std::string scenario;
  uint64_t seed = 0;
  double duration_s = 0;
  // Every t_ns in the folder is GPS time in ns since 1980-01-06 00:00:00 GPST.
  TimeNs t_start_ns = 0;
  TimeNs t_end_ns = 0;
  double anchor_lat_deg = 31.03, anchor_lon_deg = 121.44, anchor_height_m = 10.0;
  ImuInfo imu;
  CameraInfo forward;  // cam0: feature tracks
  CameraInfo sky;      // up-looking fisheye
  GnssInfo gnss;
  std::string generator;  // free text, e.g. "skygvins sim 0.1"
};

// Returns false with *error "<path>: <key>: what" on missing/invalid/unknown keys.
bool ReadDatasetInfo(const std::string& path, DatasetInfo* out, std::string* error);
bool ParseDatasetInfo(const std::string& yaml_text, const std::string& source, DatasetInfo* out,
                      std::string* error);
std::string FormatDatasetInfo(const DatasetInfo& info);
bool WriteDatasetInfo(const std::string& path, const DatasetInfo& info, std::string* error);

// Checks ranges (rates > 0, image sizes, focal lengths, noise >= 0); *error names the key.
bool ValidateDatasetInfo(const DatasetInfo& info, std::string* error);

}  // namespace skygvins::dataset
