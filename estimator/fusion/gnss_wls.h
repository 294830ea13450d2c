#pragma once
// Weighted least-squares GNSS fixes on the fusion measurement model (the same model the factors
// use): position + one clock per constellation from corrected pseudoranges, chi-square fault
// detection with leave-one-out exclusion (RTKLIB pntpos idea, our own implementation), and
// velocity + clock drift from range rates.
#include <string>
#include <vector>

#include <Eigen/Core>

#include "estimator/fusion/gnss_frontend.h"
#include "estimator/fusion/options.h"

namespace skygvins::fusion {

struct WlsObs {
  Eigen::Vector3d sat_p_ecef;
  double pseudorange_m;  // corrected: |sat - rcv| + clock[clock_index]
  double sigma_m;
  int clock_index;       // 0..3
};

struct WlsFix {
  bool ok = false;
  Eigen::Vector3d p_ecef = Eigen::Vector3d::Zero();
  double clock_m[4] = {0, 0, 0, 0};
  bool clock_present[4] = {false, false, false, false};
  Eigen::Matrix3d cov_p = Eigen::Matrix3d::Identity();
  double gdop = 0.0;
  double chi2 = 0.0;   // sum of whitened squared residuals
  int dof = 0;
  std::vector<double> residuals_m;
  std::string why;     // set when !ok
};

// Gauss-Newton from init (the Earth centre works). Needs n >= 3 + number of clocks.
bool SolvePositionWls(const std::vector<WlsObs>& obs, const Eigen::Vector3d& init, WlsFix* fix, double max_gdop = 1e9);

// Upper quantile of the chi-square distribution: x with P(X > x) = alpha (Wilson-Hilferty).
double ChiSquareUpper(double alpha, int dof);

struct FdeResult {
  WlsFix fix;
  std::vector<size_t> excluded;   // indices into the measurement list
  bool fault_unresolved = false;  // test failed but too few satellites to exclude (WARN)
  std::string why;
};

// Fix on `meas` (GEOMETRY when too few / GDOP too large), then while the chi-square test fails and
// at least 6 remain, drop the satellite whose removal gives the smallest chi2/dof (keep >= 5).
FdeResult SolveWithFde(const std::vector<GnssMeasurement>& meas, const Eigen::Vector3d& init, const GnssOptions& g,
                       int max_exclusions = 3);

struct WlsVelocity {
  Eigen::Vector3d v_ecef = Eigen::Vector3d::Zero();
  double drift_mps = 0.0;
  Eigen::Matrix3d cov_v = Eigen::Matrix3d::Identity();
};
bool SolveVelocityWls(const std::vector<GnssMeasurement>& meas, const Eigen::Vector3d& p_ecef, WlsVelocity* out);

}  // namespace skygvins::fusion
