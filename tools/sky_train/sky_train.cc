// sky_train: trains the skyclf classifier (a one-hidden-layer ReLU perceptron on the per-pixel
// features of estimator/sky/sky_classifier.h) on labelled up-looking fisheye images.
//
//   sky_train --images DIR --masks DIR [--out FILE] [--hidden 16] [--epochs 8] [--samples 30000]
//             [--seed 1] [--no-cv]
//
// 1. Leave-one-image-out cross-validation: for each image, train on the others, then segment the
//    held-out image with the full skyclf path (features, MLP, smoothing, threshold) and report its
//    IoU inside the inscribed fisheye circle. The mean of these is the honest estimate of accuracy
//    on unseen images.
// 2. Train on all images and write the model file (with the CV figures in its header comment).
// Deterministic for a given seed. Uses only the images given (the repo's are the 8 labelled
// images of ../shared/data/sky_fisheye_masks; images are never copied into the repo).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "estimator/sky/segmentation.h"
#include "estimator/sky/sky_classifier.h"

namespace {

namespace fs = std::filesystem;
using namespace skygvins::sky;
constexpr int F = kSkyFeatureCount;

struct Sample {
  float x[F];
  float y;       // 1 sky, 0 not
  float weight;  // equalises images
};

struct Labelled {
  std::string name;
  cv::Mat bgr;
  Mask truth;
  ValidRegion region;
  std::vector<Sample> samples;
};

struct TrainConfig {
  int hidden = 16;
  int epochs = 8;
  double lr = 3e-3;
  double weight_decay = 1e-4;
  int batch = 256;
  uint32_t seed = 1;
  float threshold = 0.5f;
  int smooth = 5;
};

SkyClassifierModel Train(const std::vector<const Labelled*>& data, const TrainConfig& cfg) {
  std::vector<const Sample*> all;
  for (const Labelled* d : data)
    for (const Sample& s : d->samples) all.push_back(&s);
  // Standardisation from the training pixels.
  SkyClassifierModel m;
  m.hidden = cfg.hidden;
  m.mean.assign(F, 0.0f);
  m.inv_std.assign(F, 1.0f);
  for (int k = 0; k < F; ++k) {
    double s = 0, s2 = 0;
    for (const Sample* p : all) {
      s += p->x[k];
      s2 += static_cast<double>(p->x[k]) * p->x[k];
    }
    const double mu = s / all.size(), var = std::max(1e-12, s2 / all.size() - mu * mu);
    m.mean[k] = static_cast<float>(mu);
    m.inv_std[k] = static_cast<float>(1.0 / std::sqrt(var));
  }
  const int H = cfg.hidden;
  std::mt19937 rng(cfg.seed);
  std::normal_distribution<double> nd(0.0, 1.0);
  std::vector<double> w1(static_cast<size_t>(H) * F), b1(H, 0.0), w2(H), b2(1, 0.0);
  for (double& w : w1) w = nd(rng) * std::sqrt(2.0 / F);  // He initialisation for ReLU
  for (double& w : w2) w = nd(rng) * std::sqrt(1.0 / H);
  // Adam state.
  std::vector<double*> params;
  std::vector<size_t> sizes;
  auto reg = [&](std::vector<double>& v) {
    params.push_back(v.data());
    sizes.push_back(v.size());
  };
  reg(w1);
  reg(b1);
  reg(w2);
  reg(b2);
  std::vector<std::vector<double>> g(params.size()), mo(params.size()), ve(params.size());
  for (size_t i = 0; i < params.size(); ++i) {
    g[i].assign(sizes[i], 0.0);
    mo[i].assign(sizes[i], 0.0);
    ve[i].assign(sizes[i], 0.0);
  }
  const double b1a = 0.9, b2a = 0.999, eps = 1e-8;
  long step = 0;
  std::vector<size_t> order(all.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::vector<double> z(F), a(H), h(H);
  for (int ep = 0; ep < cfg.epochs; ++ep) {
    std::shuffle(order.begin(), order.end(), rng);
    const double lr = cfg.lr * (ep < cfg.epochs - 2 ? 1.0 : 0.3);  // anneal for the last epochs
    for (size_t start = 0; start < order.size(); start += cfg.batch) {
      const size_t end = std::min(order.size(), start + cfg.batch);
      for (auto& gi : g) std::fill(gi.begin(), gi.end(), 0.0);
      double wsum = 0;
      for (size_t bi = start; bi < end; ++bi) {
        const Sample& s = *all[order[bi]];
        for (int k = 0; k < F; ++k) z[k] = (s.x[k] - m.mean[k]) * m.inv_std[k];
        double out = b2[0];
        for (int j = 0; j < H; ++j) {
          double acc = b1[j];
          for (int k = 0; k < F; ++k) acc += w1[j * F + k] * z[k];
          a[j] = acc;
          h[j] = acc > 0 ? acc : 0;
          out += w2[j] * h[j];
        }
        const double p = 1.0 / (1.0 + std::exp(-out));
        const double d = (p - s.y) * s.weight;  // d(weighted cross-entropy)/d(out)
        wsum += s.weight;
        g[3][0] += d;
        for (int j = 0; j < H; ++j) {
          g[2][j] += d * h[j];
          if (a[j] > 0) {
            const double dj = d * w2[j];
            g[1][j] += dj;
            for (int k = 0; k < F; ++k) g[0][j * F + k] += dj * z[k];
          }
        }
      }
      ++step;
      for (size_t i = 0; i < params.size(); ++i)
        for (size_t k = 0; k < sizes[i]; ++k) {
          double gr = g[i][k] / wsum;
          if (i == 0 || i == 2) gr += cfg.weight_decay * params[i][k];
          mo[i][k] = b1a * mo[i][k] + (1 - b1a) * gr;
          ve[i][k] = b2a * ve[i][k] + (1 - b2a) * gr * gr;
          const double mh = mo[i][k] / (1 - std::pow(b1a, step)), vh = ve[i][k] / (1 - std::pow(b2a, step));
          params[i][k] -= lr * mh / (std::sqrt(vh) + eps);
        }
    }
  }
  m.w1.assign(w1.begin(), w1.end());
  m.b1.assign(b1.begin(), b1.end());
  m.w2.assign(w2.begin(), w2.end());
  m.b2 = static_cast<float>(b2[0]);
  m.threshold = cfg.threshold;
  m.smooth_kernel = cfg.smooth;
  return m;
}

double Evaluate(const Labelled& d, const SkyClassifierModel& m, const std::string& dump_dir = "") {
  const ImageView v{d.bgr.cols, d.bgr.rows, PixelFormat::kBgr8, d.bgr.step[0], d.bgr.data};
  Mask pred;
  std::string err;
  if (!ClassifySky(v, d.region, m, &pred, &err)) {
    std::fprintf(stderr, "sky_train: %s: %s\n", d.name.c_str(), err.c_str());
    return 0.0;
  }
  if (!dump_dir.empty()) {
    // Grey = true positive, white = false sky, dark grey = missed sky, black = true non-sky.
    cv::Mat vis(pred.height, pred.width, CV_8UC1);
    for (int y = 0; y < pred.height; ++y)
      for (int x = 0; x < pred.width; ++x) {
        const bool p = pred.at(x, y), t = d.truth.at(x, y);
        vis.at<uint8_t>(y, x) = p && t ? 160 : (p ? 255 : (t ? 60 : 0));
      }
    cv::imwrite((fs::path(dump_dir) / (d.name + "_loio.png")).string(), vis);
  }
  return SkyIou(pred, d.truth, d.region);
}

void Usage(FILE* f) {
  std::fprintf(f, "usage: sky_train --images DIR --masks DIR [--out FILE] [--hidden N] [--epochs N] [--samples N]\n"
                  "                 [--seed N] [--threshold P] [--smooth K] [--no-cv] [--dump DIR]\n"
                  "  --dump DIR  write each held-out image's error map (160 hit, 255 false sky, 60 missed sky)\n");
}

}  // namespace

int main(int argc, char** argv) {
  std::string images, masks, out;
  TrainConfig cfg;
  int samples = 30000;
  bool cv_on = true;
  std::string dump;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> const char* {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "sky_train: %s needs a value\n", a.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--images") images = next();
    else if (a == "--masks") masks = next();
    else if (a == "--out") out = next();
    else if (a == "--hidden") cfg.hidden = std::atoi(next());
    else if (a == "--epochs") cfg.epochs = std::atoi(next());
    else if (a == "--samples") samples = std::atoi(next());
    else if (a == "--seed") cfg.seed = static_cast<uint32_t>(std::atoi(next()));
    else if (a == "--threshold") cfg.threshold = static_cast<float>(std::atof(next()));
    else if (a == "--smooth") cfg.smooth = std::atoi(next());
    else if (a == "--no-cv") cv_on = false;
    else if (a == "--dump") dump = next();
    else if (a == "--help") {
      Usage(stdout);
      return 0;
    } else {
      std::fprintf(stderr, "sky_train: unknown option %s\n", a.c_str());
      Usage(stderr);
      return 2;
    }
  }
  if (images.empty() || masks.empty()) {
    Usage(stderr);
    return 2;
  }
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(images)) {
    std::string ext = e.path().extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
    if (e.is_regular_file() && (ext == ".jpg" || ext == ".jpeg" || ext == ".png")) files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  std::vector<Labelled> data;
  std::mt19937 rng(cfg.seed);
  for (const fs::path& f : files) {
    Labelled d;
    d.name = f.stem().string();
    d.bgr = cv::imread(f.string(), cv::IMREAD_COLOR);
    const fs::path mp = fs::path(masks) / (d.name + ".png");
    cv::Mat mk = cv::imread(mp.string(), cv::IMREAD_GRAYSCALE);
    if (d.bgr.empty() || mk.empty() || mk.size() != d.bgr.size()) {
      std::fprintf(stderr, "sky_train: cannot read %s with mask %s (or sizes differ)\n", f.c_str(), mp.c_str());
      return 1;
    }
    d.truth.Reset(mk.cols, mk.rows);
    for (int y = 0; y < mk.rows; ++y) std::memcpy(d.truth.row(y), mk.ptr(y), static_cast<size_t>(mk.cols));
    d.region = ValidRegion::Inscribed(d.bgr.cols, d.bgr.rows);
    SkyFeatureImage fi;
    std::string err;
    const ImageView v{d.bgr.cols, d.bgr.rows, PixelFormat::kBgr8, d.bgr.step[0], d.bgr.data};
    if (!ComputeSkyFeatures(v, d.region, &fi, &err)) {
      std::fprintf(stderr, "sky_train: %s: %s\n", f.c_str(), err.c_str());
      return 1;
    }
    std::uniform_int_distribution<int> ux(0, d.bgr.cols - 1), uy(0, d.bgr.rows - 1);
    while (static_cast<int>(d.samples.size()) < samples) {
      const int x = ux(rng), y = uy(rng);
      if (!d.region.Contains(x, y)) continue;
      Sample s;
      const size_t idx = static_cast<size_t>(y) * fi.width + x;
      for (int k = 0; k < F; ++k) s.x[k] = fi.plane(k)[idx];
      s.y = d.truth.at(x, y) ? 1.0f : 0.0f;
      s.weight = 1.0f;
      d.samples.push_back(s);
    }
    data.push_back(std::move(d));
  }
  std::ostringstream report;
  report << "skyclf: " << F << " features -> " << cfg.hidden << " ReLU -> logistic; trained by tools/sky_train\n";
  report << "command: sky_train --images " << images << " --masks " << masks << " --hidden " << cfg.hidden
         << " --epochs " << cfg.epochs << " --samples " << samples << " --seed " << cfg.seed << " --threshold "
         << cfg.threshold << " --smooth " << cfg.smooth << "\n";
  if (cv_on) {
    double sum = 0;
    report << "leave-one-image-out IoU (inside the inscribed circle):";
    for (size_t i = 0; i < data.size(); ++i) {
      std::vector<const Labelled*> train;
      for (size_t j = 0; j < data.size(); ++j)
        if (j != i) train.push_back(&data[j]);
      const SkyClassifierModel m = Train(train, cfg);
      const double iou = Evaluate(data[i], m, dump);
      sum += iou;
      std::printf("held out %-18s IoU %.4f\n", data[i].name.c_str(), iou);
      std::fflush(stdout);
      char buf[64];
      std::snprintf(buf, sizeof(buf), " %s=%.4f", data[i].name.substr(0, 6).c_str(), iou);
      report << buf;
    }
    char buf[64];
    std::snprintf(buf, sizeof(buf), "\nleave-one-image-out mean IoU %.4f over %zu images", sum / data.size(), data.size());
    report << buf << "\n";
    std::printf("LOIO mean IoU %.4f\n", sum / data.size());
  }
  std::vector<const Labelled*> all;
  for (const auto& d : data) all.push_back(&d);
  const SkyClassifierModel m = Train(all, cfg);
  double train_sum = 0;
  for (const auto& d : data) train_sum += Evaluate(d, m);
  std::printf("training-set mean IoU %.4f (optimistic; see LOIO above)\n", train_sum / data.size());
  if (!out.empty()) {
    std::ofstream os(out);
    if (!os) {
      std::fprintf(stderr, "sky_train: cannot write %s\n", out.c_str());
      return 1;
    }
    char buf[96];
    std::snprintf(buf, sizeof(buf), "training-set mean IoU %.4f (optimistic)", train_sum / data.size());
    WriteSkyClassifier(m, os, report.str() + buf);
    std::printf("wrote %s\n", out.c_str());
  }
  return 0;
}
