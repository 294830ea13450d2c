// `skygvins eval`: ATE / RPE of an estimated TUM trajectory against ground truth (evo's definitions).
#include <cstdio>
#include <cstdlib>
#include <string>

#include "tools/dataset/tum.h"
#include "tools/eval/eval.h"
#include "tools/skygvins/command.h"

namespace {

void Usage(FILE* out) {
  std::fprintf(out,
               "usage: skygvins eval --gt FILE --est FILE [--align none|se3|sim3] [--plot DIR]\n"
               "                     [--max-dt S] [--rpe-delta N]\n"
               "  TUM files (t tx ty tz qx qy qz qw). --align none for global (ENU/ECEF) estimates,\n"
               "  se3 / sim3 Umeyama alignment otherwise (evo -a / -as). Default none.\n");
}

int Run(int argc, char** argv) {
  std::string gt_path, est_path, plot_dir;
  skygvins::eval::EvalOptions opt;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const bool has_value = i + 1 < argc;
    if (a == "--help" || a == "-h") {
      Usage(stdout);
      return 0;
    } else if (a == "--gt" && has_value) {
      gt_path = argv[++i];
    } else if (a == "--est" && has_value) {
      est_path = argv[++i];
    } else if (a == "--plot" && has_value) {
      plot_dir = argv[++i];
    } else if (a == "--align" && has_value) {
      if (!skygvins::eval::ParseAlign(argv[++i], &opt.align)) {
        std::fprintf(stderr, "skygvins eval: --align: '%s' is not none, se3 or sim3\n", argv[i]);
        return 2;
      }
    } else if (a == "--max-dt" && has_value) {
      char* end = nullptr;
      opt.max_dt_s = std::strtod(argv[++i], &end);
      if (*end || !(opt.max_dt_s > 0 && opt.max_dt_s < 10)) {
        std::fprintf(stderr, "skygvins eval: --max-dt: '%s' is not a number in (0, 10) s\n", argv[i]);
        return 2;
      }
    } else if (a == "--rpe-delta" && has_value) {
      char* end = nullptr;
      const long d = std::strtol(argv[++i], &end, 10);
      if (*end || d < 1 || d > 1000000) {
        std::fprintf(stderr, "skygvins eval: --rpe-delta: '%s' is not a positive integer\n", argv[i]);
        return 2;
      }
      opt.rpe_delta = static_cast<int>(d);
    } else {
      std::fprintf(stderr, "skygvins eval: unknown option or missing value '%s'\n", a.c_str());
      Usage(stderr);
      return 2;
    }
  }
  if (gt_path.empty() || est_path.empty()) {
    std::fprintf(stderr, "skygvins eval: --gt and --est are required\n");
    Usage(stderr);
    return 2;
  }
  std::vector<skygvins::dataset::StampedPose> gt, est;
  std::string error;
  if (!skygvins::dataset::ReadTum(gt_path, &gt, &error) || !skygvins::dataset::ReadTum(est_path, &est, &error)) {
    std::fprintf(stderr, "skygvins eval: %s\n", error.c_str());
    return 1;
  }
  skygvins::eval::EvalResult r;
  if (!skygvins::eval::Evaluate(gt, est, opt, &r, &error)) {
    std::fprintf(stderr, "skygvins eval: %s\n", error.c_str());
    return 1;
  }
  std::fputs(skygvins::eval::FormatReport(r, opt).c_str(), stdout);
  if (!plot_dir.empty()) {
    if (!skygvins::eval::WritePlots(r, plot_dir, &error)) {
      std::fprintf(stderr, "skygvins eval: %s\n", error.c_str());
      return 1;
    }
    std::printf("plots: %s/{trajectory_xy,height_time,error_time}.png\n", plot_dir.c_str());
  }
  return 0;
}

}  // namespace

SKYGVINS_REGISTER_COMMAND(eval, "ATE/RPE of a TUM trajectory against ground truth (evo definitions), PNG plots", Run);
