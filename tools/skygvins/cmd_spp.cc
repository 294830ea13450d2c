// `skygvins spp`: single-point positioning of a RINEX observation file with broadcast ephemerides.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "estimator/common/constants.h"
#include "estimator/common/geodesy.h"
#include "estimator/gnss/rinex_nav.h"
#include "estimator/gnss/rinex_obs.h"
#include "estimator/gnss/spp.h"
#include "tools/skygvins/command.h"

namespace {

using namespace skygvins;
using namespace skygvins::gnss;

void Usage(FILE* f) {
  std::fprintf(f,
               "usage: skygvins spp --obs FILE --nav FILE [--nav FILE...] [--systems GREC] [--elevation-mask DEG]\n"
               "                    [--no-iono] [--no-tropo] [--tropo-mapping niell|cosz] [--weight rtklib|cn0|eq5]\n"
               "                    [--no-fde]"
               " [--ref X,Y,Z] [--out FILE.csv]\n"
               "One CSV row per epoch (stdout unless --out); summary on stderr. Errors are measured against\n"
               "--ref or the observation header's APPROX POSITION XYZ.\n");
}

struct Args {
  std::string obs, out;
  std::vector<std::string> navs;
  SppOptions opt;
  bool has_ref = false;
  Eigen::Vector3d ref = Eigen::Vector3d::Zero();
};

bool ParseDouble(const char* s, double* v) {
  char* end = nullptr;
  *v = std::strtod(s, &end);
  return end != s && *end == '\0' && std::isfinite(*v);
}

int ParseArgs(int argc, char** argv, Args* a) {
  for (int i = 1; i < argc; ++i) {
    const std::string k = argv[i];
    auto value = [&](const char* name) -> const char* {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "skygvins spp: %s needs a value\n", name);
        return nullptr;
      }
      return argv[++i];
    };
    if (k == "--help" || k == "-h") {
      Usage(stdout);
      return 0;
    } else if (k == "--obs") {
      const char* v = value("--obs");
      if (!v) return 2;
      a->obs = v;
    } else if (k == "--nav") {
      const char* v = value("--nav");
      if (!v) return 2;
      a->navs.push_back(v);
    } else if (k == "--out") {
      const char* v = value("--out");
      if (!v) return 2;
      a->out = v;
    } else if (k == "--systems") {
      const char* v = value("--systems");
      if (!v) return 2;
      a->opt.use_gps = a->opt.use_glonass = a->opt.use_galileo = a->opt.use_beidou = false;
      for (const char* c = v; *c; ++c) {
        switch (*c) {
          case 'G': a->opt.use_gps = true; break;
          case 'R': a->opt.use_glonass = true; break;
          case 'E': a->opt.use_galileo = true; break;
          case 'C': a->opt.use_beidou = true; break;
          default: std::fprintf(stderr, "skygvins spp: --systems: unknown system '%c' (use letters of GREC)\n", *c); return 2;
        }
      }
    } else if (k == "--elevation-mask") {
      const char* v = value("--elevation-mask");
      if (!v) return 2;
      if (!ParseDouble(v, &a->opt.elevation_mask_deg)) {
        std::fprintf(stderr, "skygvins spp: --elevation-mask: not a number: '%s'\n", v);
        return 2;
      }
    } else if (k == "--weight") {
      const char* v = value("--weight");
      if (!v) return 2;
      const std::string w = v;
      if (w == "rtklib") a->opt.weight = WeightModel::kRtklib;
      else if (w == "cn0") a->opt.weight = WeightModel::kElevationCn0;
      else if (w == "eq5") a->opt.weight = WeightModel::kPaperEq5;
      else {
        std::fprintf(stderr, "skygvins spp: --weight: unknown model '%s' (rtklib, cn0, eq5)\n", v);
        return 2;
      }
    } else if (k == "--tropo-mapping") {
      const char* v = value("--tropo-mapping");
      if (!v) return 2;
      const std::string m = v;
      if (m == "niell") a->opt.tropo_mapping = TropoMapping::kNiell;
      else if (m == "cosz") a->opt.tropo_mapping = TropoMapping::kCosZenith;
      else {
        std::fprintf(stderr, "skygvins spp: --tropo-mapping: unknown mapping '%s' (niell, cosz)\n", v);
        return 2;
      }
    } else if (k == "--ref") {
      const char* v = value("--ref");
      if (!v) return 2;
      if (std::sscanf(v, "%lf,%lf,%lf", &a->ref.x(), &a->ref.y(), &a->ref.z()) != 3 || !a->ref.allFinite()) {
        std::fprintf(stderr, "skygvins spp: --ref: expected X,Y,Z in metres, got '%s'\n", v);
        return 2;
      }
      a->has_ref = true;
    } else if (k == "--no-iono") {
      a->opt.iono = false;
    } else if (k == "--no-tropo") {
      a->opt.tropo = false;
    } else if (k == "--no-fde") {
      a->opt.fde = false;
    } else {
      std::fprintf(stderr, "skygvins spp: unknown option '%s'\n", k.c_str());
      Usage(stderr);
      return 2;
    }
  }
  if (a->obs.empty() || a->navs.empty()) {
    std::fprintf(stderr, "skygvins spp: --obs and at least one --nav are required\n");
    Usage(stderr);
    return 2;
  }
  std::string err;
  if (!a->opt.Validate(&err)) {
    std::fprintf(stderr, "skygvins spp: invalid option %s\n", err.c_str());
    return 2;
  }
  return -1;
}

int Run(int argc, char** argv) {
  Args a;
  if (const int rc = ParseArgs(argc, argv, &a); rc >= 0) return rc;

  EphemerisStore store;
  for (const std::string& n : a.navs) {
    std::ifstream f(n);
    if (!f) {
      std::fprintf(stderr, "skygvins spp: cannot open navigation file '%s'\n", n.c_str());
      return 1;
    }
    ReadError err;
    EphemerisStore one;
    if (!ReadRinexNav(f, n, &one, &err)) {
      std::fprintf(stderr, "skygvins spp: %s\n", err.ToString().c_str());
      return 1;
    }
    store.Merge(one);
  }
  std::ifstream obs(a.obs);
  if (!obs) {
    std::fprintf(stderr, "skygvins spp: cannot open observation file '%s'\n", a.obs.c_str());
    return 1;
  }
  RinexObsReader reader(obs, a.obs);
  ReadError err;
  if (!reader.ReadHeader(&err)) {
    std::fprintf(stderr, "skygvins spp: %s\n", err.ToString().c_str());
    return 1;
  }
  if (!a.has_ref && reader.header().has_approx_position) {
    a.ref = reader.header().approx_p_ecef;
    a.has_ref = true;
  }
  FILE* out = stdout;
  if (!a.out.empty()) {
    out = std::fopen(a.out.c_str(), "w");
    if (!out) {
      std::fprintf(stderr, "skygvins spp: cannot write '%s'\n", a.out.c_str());
      return 1;
    }
  }
  std::fprintf(out,
               "gps_week,gps_tow_s,status,ecef_x_m,ecef_y_m,ecef_z_m,lat_deg,lon_deg,height_m,vel_e_mps,vel_n_mps,"
               "vel_u_mps,clock_drift_mps,num_sats,gdop,residual_rms_m,err_e_m,err_n_m,err_u_m,excluded\n");
  const Lla ref_lla = EcefToLla(a.ref);
  const Eigen::Matrix3d R_enu_ecef = RotEnuFromEcef(ref_lla.lat_rad, ref_lla.lon_rad);
  int n_epochs = 0, n_valid = 0;
  long n_sats = 0;
  double sum2 = 0.0, max3d = 0.0;
  Eigen::Vector3d sum_enu = Eigen::Vector3d::Zero();
  std::map<std::string, long> reasons;
  IonoSource iono_source = IonoSource::kOff;
  Eigen::Vector3d prev = Eigen::Vector3d::Zero();
  bool have_prev = false;
  ObsEpoch e;
  std::string excluded;
  while (reader.Next(&e, &err)) {
    ++n_epochs;
    const SppSolution s = SolveSpp(e, store, a.opt, have_prev ? &prev : nullptr);
    iono_source = s.iono_source;
    excluded.clear();
    for (const SatSolution& ss : s.sats) {
      if (ss.reason == SatReason::kUsed) continue;
      ++reasons[SatReasonName(ss.reason)];
      if (!excluded.empty()) excluded += ';';
      excluded += ss.sat.ToString();
      excluded += ':';
      excluded += SatReasonName(ss.reason);
    }
    const WeekTow wt = e.time.ToWeekTow();
    if (!s.valid()) {
      ++reasons[std::string("epoch:") + SppStatusName(s.status)];
      std::fprintf(out, "%d,%.3f,%s,,,,,,,,,,,%d,,,,,,%s\n", wt.week, wt.tow_s, SppStatusName(s.status), s.num_used,
                   excluded.c_str());
      continue;
    }
    ++n_valid;
    n_sats += s.num_used;
    prev = s.p_ecef;
    have_prev = true;
    const Lla l = EcefToLla(s.p_ecef);
    const Eigen::Matrix3d R = RotEnuFromEcef(l.lat_rad, l.lon_rad);
    const Eigen::Vector3d v_enu = R * s.v_ecef;
    Eigen::Vector3d d = Eigen::Vector3d::Constant(kNaN);
    if (a.has_ref) {
      d = R_enu_ecef * (s.p_ecef - a.ref);
      sum2 += d.squaredNorm();
      sum_enu += d;
      max3d = std::max(max3d, d.norm());
    }
    std::fprintf(out, "%d,%.3f,OK,%.4f,%.4f,%.4f,%.9f,%.9f,%.4f,", wt.week, wt.tow_s, s.p_ecef.x(), s.p_ecef.y(),
                 s.p_ecef.z(), l.lat_rad * kRadToDeg, l.lon_rad * kRadToDeg, l.height_m);
    if (s.velocity_valid) std::fprintf(out, "%.4f,%.4f,%.4f,%.4f,", v_enu.x(), v_enu.y(), v_enu.z(), s.clock_drift_mps);
    else std::fprintf(out, ",,,,");
    std::fprintf(out, "%d,%.3f,%.4f,", s.num_used, s.gdop, s.residual_rms_m);
    if (a.has_ref) std::fprintf(out, "%.4f,%.4f,%.4f,", d.x(), d.y(), d.z());
    else std::fprintf(out, ",,,");
    std::fprintf(out, "%s\n", excluded.c_str());
  }
  if (out != stdout) std::fclose(out);
  if (!err.message.empty()) {
    std::fprintf(stderr, "skygvins spp: %s\n", err.ToString().c_str());
    return 1;
  }
  std::fprintf(stderr, "spp: %d epochs, %d solved, %.1f satellites/epoch, ionosphere %s\n", n_epochs, n_valid,
               n_valid ? static_cast<double>(n_sats) / n_valid : 0.0, IonoSourceName(iono_source));
  if (iono_source == IonoSource::kDefault)
    std::fprintf(stderr, "spp: WARNING no Klobuchar coefficients in the navigation files: RTKLIB's default set used\n");
  if (a.has_ref && n_valid > 0) {
    const Eigen::Vector3d m = sum_enu / n_valid;
    std::fprintf(stderr, "spp: error vs reference: mean E/N/U %.2f / %.2f / %.2f m, 3D RMS %.3f m, 3D max %.3f m\n",
                 m.x(), m.y(), m.z(), std::sqrt(sum2 / n_valid), max3d);
  }
  for (const auto& [r, n] : reasons) std::fprintf(stderr, "spp: %-28s %ld\n", r.c_str(), n);
  if (n_valid == 0) {
    std::fprintf(stderr, "skygvins spp: no epoch could be solved\n");
    return 1;
  }
  return 0;
}

}  // namespace

SKYGVINS_REGISTER_COMMAND(spp, "single-point positioning from RINEX observation + navigation files", Run);
