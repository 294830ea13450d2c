// `skygvins sim`: write a simulated urban-canyon dataset folder (proto/dataset.md).
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "tools/sim/scenario.h"
#include "tools/sim/simulator.h"
#include "tools/skygvins/command.h"

namespace {

void Usage(FILE* out) {
  std::fprintf(out,
               "usage: skygvins sim --scenario NAME --seed N [--duration S] [--nav FILE] --out DIR\n"
               "                    [--sky-rate HZ] [--gnss-rate HZ] [--camera-rate HZ] [--no-sky] [--no-gnss]\n"
               "                    [--noiseless] [--forward-images] [--quiet]\n"
               "  scenarios: street01 (dense urban, trees), street02 (deep canyon, heavy NLOS),\n"
               "             street03 (wide open road), bridge01 (elevated bridge, back and forth)\n"
               "  --duration S   seconds to simulate (default 120)\n"
               "  --nav FILE     real broadcast orbits (RINEX 3 nav), shifted by whole weeks to the\n"
               "                 simulated time; default: nominal GPS/GLONASS/Galileo/BeiDou constellations\n"
               "  --sky-rate     sky camera rate, 1..10 Hz (default 1); --gnss-rate 1..10 Hz (default 10);\n"
               "  --camera-rate  forward camera rate 10..20 Hz (default 10)\n"
               "  --forward-images  also render forward-camera images: cam0/data/<t_ns>.png + cam0/data.csv\n"
               "                 (752x480 grey, ~150 kB each; off by default)\n");
}

bool ParseNum(const char* s, double* v) {
  char* end = nullptr;
  *v = std::strtod(s, &end);
  return end != s && *end == '\0';
}

int Run(int argc, char** argv) {
  skygvins::sim::SimOptions opt;
  bool quiet = false;
  bool have_scenario = false, have_seed = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&](const char* name) -> const char* {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "skygvins sim: %s needs a value\n", name);
        return nullptr;
      }
      return argv[++i];
    };
    auto number = [&](const char* name, double lo, double hi, double* out) {
      const char* v = value(name);
      if (!v) return false;
      if (!ParseNum(v, out) || *out < lo || *out > hi) {
        std::fprintf(stderr, "skygvins sim: %s: '%s' is not a number in [%g, %g]\n", name, v, lo, hi);
        return false;
      }
      return true;
    };
    double x = 0;
    if (a == "--help" || a == "-h") {
      Usage(stdout);
      return 0;
    } else if (a == "--scenario") {
      const char* v = value("--scenario");
      if (!v) return 2;
      opt.scenario = v;
      have_scenario = true;
    } else if (a == "--seed") {
      if (!number("--seed", 0, 4294967295.0, &x) || x != static_cast<double>(static_cast<uint64_t>(x))) {
        std::fprintf(stderr, "skygvins sim: --seed must be a non-negative integer\n");
        return 2;
      }
      opt.seed = static_cast<uint64_t>(x);
      have_seed = true;
    } else if (a == "--duration") {
      if (!number("--duration", 1, 21600, &opt.duration_s)) return 2;
    } else if (a == "--nav") {
      const char* v = value("--nav");
      if (!v) return 2;
      opt.nav_file = v;
    } else if (a == "--out") {
      const char* v = value("--out");
      if (!v) return 2;
      opt.out_dir = v;
    } else if (a == "--sky-rate") {
      if (!number("--sky-rate", 1, 10, &opt.sky_rate_hz)) return 2;
    } else if (a == "--gnss-rate") {
      if (!number("--gnss-rate", 1, 10, &opt.gnss_rate_hz)) return 2;
    } else if (a == "--camera-rate") {
      if (!number("--camera-rate", 10, 20, &opt.camera_rate_hz)) return 2;
    } else if (a == "--no-sky") {
      opt.write_sky = false;
    } else if (a == "--no-gnss") {
      opt.write_gnss = false;
    } else if (a == "--noiseless") {
      opt.noiseless = true;
    } else if (a == "--forward-images") {
      opt.forward_images = true;
    } else if (a == "--quiet") {
      quiet = true;
    } else {
      std::fprintf(stderr, "skygvins sim: unknown option '%s'\n", a.c_str());
      Usage(stderr);
      return 2;
    }
  }
  if (!have_scenario || !have_seed || opt.out_dir.empty()) {
    std::fprintf(stderr, "skygvins sim: --scenario, --seed and --out are required\n");
    Usage(stderr);
    return 2;
  }
  if (!quiet) {
    opt.progress = [](double f, const std::string& what) {
      std::fprintf(stderr, "sim: %3d%%  %s\n", static_cast<int>(f * 100 + 0.5), what.c_str());
    };
  }
  std::string error;
  if (!skygvins::sim::RunSimulation(opt, &error)) {
    std::fprintf(stderr, "skygvins sim: %s\n", error.c_str());
    return 1;
  }
  if (!quiet) std::fprintf(stderr, "sim: wrote %s\n", opt.out_dir.c_str());
  return 0;
}

}  // namespace

SKYGVINS_REGISTER_COMMAND(sim, "simulate an urban-canyon dataset (IMU, camera tracks, GNSS RINEX, sky images)", Run);
