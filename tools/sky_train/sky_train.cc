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
#include <opencv2/imgproc.hpp>

#include "estimator/sky/segmentation.h"
#include "estimator/sky/sky_classifier.h"

namespace {

namespace fs = std::filesystem;
using namespace skygvins::sky;
constexpr int F1 = kSkyFeatureCount, F2 = kSkyStage2FeatureCount;

struct Sample {
  float x[F2];  // stage 1 reads the first F1
  float y;      // 1 sky, 0 not
};

struct Labelled {
  std::string name;
  cv::Mat bgr;
  Mask truth;
  ValidRegion region;  // full resolution
  SkyWorkImage work;   // work-scale image, region and stage-1 features
  std::vector<std::pair<int, int>> pos;  // sampled work pixels
  std::vector<Sample> samples;           // stage-1 features (x[0..F1)) and labels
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
  int work_radius = 0;
  bool stage2 = false;
  int fine_hidden = 0;       // 0: no full-resolution refinement stage
  float fine_band = 4.0f;    // refine where |coarse logit| < band
  int fine_samples = 20000;  // per training image, drawn from its band pixels
};

SkyMlp TrainMlp(const std::vector<const Sample*>& all, int F, const TrainConfig& cfg) {
  SkyMlp m;
  m.inputs = F;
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
  // Parameters in one block: w1 (H x F, row-major), b1 (H), w2 (H), b2 (1). Float arithmetic,
  // laid out so the inner loops vectorise without reassociation (deterministic for one binary).
  const size_t nw1 = static_cast<size_t>(H) * F, np = nw1 + 2 * static_cast<size_t>(H) + 1;
  std::vector<float> par(np, 0.0f), grad(np), mo(np, 0.0f), ve(np, 0.0f), w1t(nw1);
  float *w1 = par.data(), *b1 = w1 + nw1, *w2 = b1 + H, *b2 = w2 + H;
  for (size_t i = 0; i < nw1; ++i) w1[i] = static_cast<float>(nd(rng) * std::sqrt(2.0 / F));  // He init (ReLU)
  for (int j = 0; j < H; ++j) w2[j] = static_cast<float>(nd(rng) * std::sqrt(1.0 / H));
  float *g1 = grad.data(), *gb1 = g1 + nw1, *g2 = gb1 + H, *gb2 = g2 + H;
  const double b1a = 0.9, b2a = 0.999, eps = 1e-8;  // Adam (Kingma & Ba 2015) defaults
  long step = 0;
  std::vector<size_t> order(all.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::vector<float> z(F), a(H), hh(H);
  for (int ep = 0; ep < cfg.epochs; ++ep) {
    std::shuffle(order.begin(), order.end(), rng);
    const double lr = cfg.lr * (ep < cfg.epochs - 2 ? 1.0 : 0.3);  // anneal for the last epochs
    for (size_t start = 0; start < order.size(); start += cfg.batch) {
      const size_t end = std::min(order.size(), start + cfg.batch);
      std::fill(grad.begin(), grad.end(), 0.0f);
      for (int j = 0; j < H; ++j)
        for (int k = 0; k < F; ++k) w1t[static_cast<size_t>(k) * H + j] = w1[static_cast<size_t>(j) * F + k];
      for (size_t bi = start; bi < end; ++bi) {
        const Sample& s = *all[order[bi]];
        for (int k = 0; k < F; ++k) z[k] = (s.x[k] - m.mean[k]) * m.inv_std[k];
        for (int j = 0; j < H; ++j) a[j] = b1[j];
        for (int k = 0; k < F; ++k) {
          const float zk = z[k];
          const float* wk = w1t.data() + static_cast<size_t>(k) * H;
          for (int j = 0; j < H; ++j) a[j] += wk[j] * zk;
        }
        float out = *b2;
        for (int j = 0; j < H; ++j) {
          hh[j] = a[j] > 0.0f ? a[j] : 0.0f;
          out += w2[j] * hh[j];
        }
        const float d = 1.0f / (1.0f + std::exp(-out)) - s.y;  // d(cross-entropy)/d(out)
        *gb2 += d;
        for (int j = 0; j < H; ++j) {
          g2[j] += d * hh[j];
          if (a[j] > 0.0f) {
            const float dj = d * w2[j];
            gb1[j] += dj;
            float* gj = g1 + static_cast<size_t>(j) * F;
            for (int k = 0; k < F; ++k) gj[k] += dj * z[k];
          }
        }
      }
      ++step;
      const double nb = static_cast<double>(end - start);
      const double c1 = 1.0 / (1.0 - std::pow(b1a, static_cast<double>(step)));
      const double c2 = 1.0 / (1.0 - std::pow(b2a, static_cast<double>(step)));
      for (size_t k = 0; k < np; ++k) {
        double gr = grad[k] / nb;
        const bool is_weight = k < nw1 || (k >= nw1 + H && k < nw1 + 2 * static_cast<size_t>(H));
        if (is_weight) gr += cfg.weight_decay * par[k];
        mo[k] = static_cast<float>(b1a * mo[k] + (1 - b1a) * gr);
        ve[k] = static_cast<float>(b2a * ve[k] + (1 - b2a) * gr * gr);
        par[k] -= static_cast<float>(lr * (mo[k] * c1) / (std::sqrt(ve[k] * c2) + eps));
      }
    }
  }
  m.w1.assign(w1, w1 + nw1);
  m.b1.assign(b1, b1 + H);
  m.w2.assign(w2, w2 + H);
  m.b2 = *b2;
  return m;
}

std::vector<const Sample*> Stage1Samples(const std::vector<const Labelled*>& data) {
  std::vector<const Sample*> v;
  for (const Labelled* d : data)
    for (const Sample& s : d->samples) v.push_back(&s);
  return v;
}

// Stage-2 samples of one image: its stage-1 features plus the context of `s1`'s map on it.
void AddStage2Samples(const Labelled& d, const SkyMlp& s1, std::vector<Sample>* out) {
  std::vector<float> p1;
  PredictMlp(d.work.features, d.work.region, s1, &p1);
  SkyFeatureImage f2;
  AppendContextFeatures(d.work.features, d.work.region, p1, &f2);
  for (size_t i = 0; i < d.pos.size(); ++i) {
    Sample s = d.samples[i];
    const size_t idx = static_cast<size_t>(d.pos[i].second) * f2.width + d.pos[i].first;
    for (int k = 0; k < F2; ++k) s.x[k] = f2.plane(k)[idx];
    out->push_back(s);
  }
}

SkyClassifierModel Train(const std::vector<const Labelled*>& data, const TrainConfig& cfg);

// Fine-stage samples of one image: up to cfg.fine_samples of its full-resolution band pixels
// (|coarse logit| < band under the coarse model mc), drawn uniformly with a per-image seed.
void AddFineSamples(const Labelled& d, const SkyClassifierModel& mc, const TrainConfig& cfg, uint32_t seed,
                    std::vector<Sample>* out) {
  const ImageView v{d.bgr.cols, d.bgr.rows, PixelFormat::kBgr8, d.bgr.step[0], d.bgr.data};
  SkyCoarse c;
  std::string err;
  if (!SkyCoarseLogit(v, d.region, mc, &c, &err)) {
    std::fprintf(stderr, "sky_train: %s: %s\n", d.name.c_str(), err.c_str());
    std::exit(1);
  }
  struct Ctx {
    const Labelled* d;
    std::vector<Sample> all;
  } ctx{&d, {}};
  VisitFineRows(v, d.region, c, cfg.fine_band,
                [](const SkyFineRow& r, void* p) {
                  Ctx& x = *static_cast<Ctx*>(p);
                  for (int i = 0; i < r.n; ++i) {
                    Sample s{};
                    for (int k = 0; k < kSkyFineFeatureCount; ++k) s.x[k] = r.feats[k * r.n + i];
                    s.y = x.d->truth.at(r.cols[i], r.y) >= 128 ? 1.0f : 0.0f;
                    x.all.push_back(s);
                  }
                },
                &ctx);
  std::mt19937 rng(seed);
  std::shuffle(ctx.all.begin(), ctx.all.end(), rng);
  if (ctx.all.size() > static_cast<size_t>(cfg.fine_samples)) ctx.all.resize(static_cast<size_t>(cfg.fine_samples));
  out->insert(out->end(), ctx.all.begin(), ctx.all.end());
}

// The fine stage learns on out-of-fold coarse maps: each half of the training images is seen
// through a coarse model trained on the other half, so its inputs are as uncertain as on new images.
void AddFineStage(const std::vector<const Labelled*>& data, const TrainConfig& cfg, SkyClassifierModel* m) {
  TrainConfig coarse_cfg = cfg;
  coarse_cfg.fine_hidden = 0;
  std::vector<const Labelled*> half[2];
  for (size_t i = 0; i < data.size(); ++i) half[i % 2].push_back(data[i]);
  std::vector<Sample> fs;
  for (int hf = 0; hf < 2; ++hf) {
    const SkyClassifierModel other = half[1 - hf].empty() ? *m : Train(half[1 - hf], coarse_cfg);
    for (size_t i = 0; i < half[hf].size(); ++i)
      AddFineSamples(*half[hf][i], other, cfg, cfg.seed * 7919u + static_cast<uint32_t>(2 * i + hf), &fs);
  }
  std::vector<const Sample*> pf;
  for (const Sample& s : fs) pf.push_back(&s);
  TrainConfig fcfg = cfg;
  fcfg.hidden = cfg.fine_hidden;
  m->fine = TrainMlp(pf, kSkyFineFeatureCount, fcfg);
  m->fine_band = cfg.fine_band;
}

// Stage 1 on all training images; stage 2 (optional) on out-of-fold stage-1 maps: the training
// images are split in two halves, each half's maps come from a stage 1 trained on the other half.
SkyClassifierModel Train(const std::vector<const Labelled*>& data, const TrainConfig& cfg) {
  SkyClassifierModel m;
  m.stage1 = TrainMlp(Stage1Samples(data), F1, cfg);
  m.threshold = cfg.threshold;
  m.smooth_kernel = cfg.smooth;
  m.work_radius = cfg.work_radius;
  if (!cfg.stage2) {
    if (cfg.fine_hidden > 0) AddFineStage(data, cfg, &m);
    return m;
  }
  std::vector<const Labelled*> half[2];
  for (size_t i = 0; i < data.size(); ++i) half[i % 2].push_back(data[i]);
  std::vector<Sample> s2;
  for (int hf = 0; hf < 2; ++hf) {
    const SkyMlp other = TrainMlp(Stage1Samples(half[1 - hf]), F1, cfg);
    for (const Labelled* d : half[hf]) AddStage2Samples(*d, other, &s2);
  }
  std::vector<const Sample*> p2;
  for (const Sample& s : s2) p2.push_back(&s);
  m.stage2 = TrainMlp(p2, F2, cfg);
  if (cfg.fine_hidden > 0) AddFineStage(data, cfg, &m);
  return m;
}

constexpr float kThresholds[] = {0.35f, 0.40f, 0.45f, 0.50f, 0.55f, 0.60f, 0.65f};
constexpr int kNumThresholds = 7;

// IoU of the held-out image at every candidate threshold (one probability map).
std::vector<double> Evaluate(const Labelled& d, const SkyClassifierModel& m, const std::string& dump_dir = "") {
  const ImageView v{d.bgr.cols, d.bgr.rows, PixelFormat::kBgr8, d.bgr.step[0], d.bgr.data};
  std::vector<float> prob;
  std::string err;
  std::vector<double> ious(kNumThresholds, 0.0);
  if (!SkyScore(v, d.region, m, &prob, &err)) {
    std::fprintf(stderr, "sky_train: %s: %s\n", d.name.c_str(), err.c_str());
    return ious;
  }
  for (int t = 0; t < kNumThresholds; ++t) {
    Mask pred;
    pred.Reset(d.bgr.cols, d.bgr.rows);
    const float tl = std::log(kThresholds[t] / (1.0f - kThresholds[t]));  // SkyScore is a logit
    for (size_t i = 0; i < prob.size(); ++i) pred.data[i] = prob[i] >= tl ? 255 : 0;
    for (size_t i = 0; i < prob.size(); ++i)
      if (!d.region.Contains(static_cast<int>(i % pred.width), static_cast<int>(i / pred.width))) pred.data[i] = 0;
    RemoveSmallSkyComponents(&pred, d.region, m.min_component);
    ious[t] = SkyIou(pred, d.truth, d.region);
    if (!dump_dir.empty() && kThresholds[t] == m.threshold) {
      // 160 hit, 255 false sky, 60 missed sky, 0 true non-sky.
      cv::Mat vis(pred.height, pred.width, CV_8UC1);
      for (int y = 0; y < pred.height; ++y)
        for (int x = 0; x < pred.width; ++x) {
          const bool p = d.region.Contains(x, y) && pred.at(x, y), tr = d.truth.at(x, y);
          vis.at<uint8_t>(y, x) = p && tr ? 160 : (p ? 255 : (tr ? 60 : 0));
        }
      cv::imwrite((fs::path(dump_dir) / (d.name + "_loio.png")).string(), vis);
    }
  }
  return ious;
}

int ThresholdIndex(float t) {
  for (int i = 0; i < kNumThresholds; ++i)
    if (std::abs(kThresholds[i] - t) < 1e-6f) return i;
  return -1;
}

std::string FormatFloat(float v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

constexpr int kNoDataExit = 77;  // the CTest SKIP_RETURN_CODE of the leave-one-image-out test

void Usage(FILE* f) {
  std::fprintf(f, "usage: sky_train --images DIR --masks DIR [--out FILE] [--hidden N] [--epochs N] [--samples N]\n"
                  "                 [--seed N] [--threshold P] [--smooth K] [--work-radius PX] [--stage2]\n"
                  "                 [--fine-hidden N] [--fine-band L] [--fine-samples N] [--no-cv] [--dump DIR]\n"
                  "                 [--min-loo IOU] [--compare FILE]\n"
                  "  --min-loo IOU  exit 1 if the leave-one-image-out mean IoU is below IOU\n"
                  "  --compare FILE exit 1 unless the model written to --out equals FILE byte for byte\n"
                  "  --dump DIR  write each held-out image's error map (160 hit, 255 false sky, 60 missed sky)\n");
}

}  // namespace

int main(int argc, char** argv) {
  std::string images, masks, out;
  TrainConfig cfg;
  int samples = 30000;
  bool cv_on = true;
  double min_loo = -1.0;  // --min-loo: exit 1 if the leave-one-image-out mean IoU is lower
  std::string compare;    // --compare: exit 1 unless the written model equals this file byte for byte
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
    else if (a == "--work-radius") cfg.work_radius = std::atoi(next());
    else if (a == "--no-cv") cv_on = false;
    else if (a == "--min-loo") min_loo = std::atof(next());
    else if (a == "--compare") compare = next();
    else if (a == "--stage2") cfg.stage2 = true;
    else if (a == "--fine-hidden") cfg.fine_hidden = std::atoi(next());
    else if (a == "--fine-band") cfg.fine_band = static_cast<float>(std::atof(next()));
    else if (a == "--fine-samples") cfg.fine_samples = std::atoi(next());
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
  if (!fs::is_directory(images) || !fs::is_directory(masks)) {
    std::fprintf(stderr, "sky_train: no labelled data: %s or %s is not a directory\n", images.c_str(), masks.c_str());
    return kNoDataExit;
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
    SkyWorkImage& work = d.work;
    std::string err;
    const ImageView v{d.bgr.cols, d.bgr.rows, PixelFormat::kBgr8, d.bgr.step[0], d.bgr.data};
    if (!ComputeWorkFeatures(v, d.region, cfg.work_radius, &work, &err)) {
      std::fprintf(stderr, "sky_train: %s: %s\n", f.c_str(), err.c_str());
      return 1;
    }
    // Labels at the work scale: the share of sky in each work pixel's footprint, >= 0.5.
    std::vector<uint8_t> small_bytes;
    BoxDownsample(mk.data, mk.cols, mk.rows, mk.step[0], 1, work.factor, &small_bytes);
    const cv::Mat small_mask(work.height, work.width, CV_8UC1, small_bytes.data());
    const SkyFeatureImage& fi = work.features;
    std::uniform_int_distribution<int> ux(0, work.width - 1), uy(0, work.height - 1);
    const int want = std::min<long>(samples, static_cast<long>(work.region.Area()));
    while (static_cast<int>(d.samples.size()) < want) {
      const int x = ux(rng), y = uy(rng);
      if (!work.region.Contains(x, y)) continue;
      Sample s{};
      const size_t idx = static_cast<size_t>(y) * fi.width + x;
      for (int k = 0; k < F1; ++k) s.x[k] = fi.plane(k)[idx];
      s.y = small_mask.at<uint8_t>(y, x) >= 128 ? 1.0f : 0.0f;
      d.samples.push_back(s);
      d.pos.emplace_back(x, y);
    }
    data.push_back(std::move(d));
  }
  std::ostringstream report;
  report << "skyclf: " << F1 << " features -> " << cfg.hidden << " ReLU -> logistic"
         << (cfg.stage2 ? "; stage 2 (auto-context, stacked on out-of-fold stage-1 maps): " : "")
         << (cfg.stage2 ? std::to_string(F2) + " inputs -> " + std::to_string(cfg.hidden) + " ReLU -> logistic" : "")
         << (cfg.fine_hidden > 0 ? "; fine stage at full resolution where |coarse logit| < " + FormatFloat(cfg.fine_band) +
                                       " (stacked on out-of-fold coarse maps): " + std::to_string(kSkyFineFeatureCount) +
                                       " inputs -> " + std::to_string(cfg.fine_hidden) + " ReLU -> logistic"
                                 : std::string())
         << "; trained by tools/sky_train\n";
  report << "command: sky_train --images " << images << " --masks " << masks << " --hidden " << cfg.hidden
         << " --epochs " << cfg.epochs << " --samples " << samples << " --seed " << cfg.seed << " --threshold "
         << cfg.threshold << " --smooth " << cfg.smooth << " --work-radius " << cfg.work_radius << (cfg.stage2 ? " --stage2" : "");
  if (cfg.fine_hidden > 0)
    report << " --fine-hidden " << cfg.fine_hidden << " --fine-band " << cfg.fine_band << " --fine-samples "
           << cfg.fine_samples;
  report << "\n";
  const int ti = ThresholdIndex(cfg.threshold);
  if (ti < 0) {
    std::fprintf(stderr, "sky_train: --threshold must be one of 0.35 0.40 ... 0.65\n");
    return 2;
  }
  double loo_mean = -1.0;
  if (cv_on) {
    std::vector<double> sum(kNumThresholds, 0.0);
    report << "leave-one-image-out IoU (inside the inscribed circle, threshold " << cfg.threshold << "):";
    for (size_t i = 0; i < data.size(); ++i) {
      std::vector<const Labelled*> train;
      for (size_t j = 0; j < data.size(); ++j)
        if (j != i) train.push_back(&data[j]);
      const SkyClassifierModel m = Train(train, cfg);
      const std::vector<double> iou = Evaluate(data[i], m, dump);
      for (int t = 0; t < kNumThresholds; ++t) sum[t] += iou[t];
      std::printf("held out %-18s IoU %.4f\n", data[i].name.c_str(), iou[ti]);
      std::fflush(stdout);
      char buf[64];
      std::snprintf(buf, sizeof(buf), " %s=%.4f", data[i].name.substr(0, 6).c_str(), iou[ti]);
      report << buf;
    }
    char buf[96];
    std::snprintf(buf, sizeof(buf), "\nleave-one-image-out mean IoU %.4f over %zu images", sum[ti] / data.size(),
                  data.size());
    report << buf << "\nLOIO mean IoU by threshold:";
    loo_mean = sum[ti] / data.size();
    std::printf("LOIO mean IoU %.4f\nLOIO mean IoU by threshold:", sum[ti] / data.size());
    for (int t = 0; t < kNumThresholds; ++t) {
      std::snprintf(buf, sizeof(buf), " %.2f:%.4f", kThresholds[t], sum[t] / data.size());
      report << buf;
      std::printf("%s", buf);
    }
    report << "\n";
    std::printf("\n");
  }
  std::vector<const Labelled*> all;
  for (const auto& d : data) all.push_back(&d);
  const SkyClassifierModel m = Train(all, cfg);
  double train_sum = 0;
  std::string train_each = "training-set IoU (the shipped model's own predictions; tests/estimator/sky checks the C++ inference reproduces them):";
  for (const auto& d : data) {
    const double iou = Evaluate(d, m)[ti];
    train_sum += iou;
    char b[64];
    std::snprintf(b, sizeof(b), " %s=%.6f", d.name.substr(0, 6).c_str(), iou);
    train_each += b;
  }
  report << train_each << "\n";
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
    os.close();
    std::printf("wrote %s\n", out.c_str());
  }
  int rc = 0;
  if (!compare.empty()) {
    auto slurp = [](const std::string& p, std::vector<std::string>* lines) {
      std::ifstream in(p);
      std::string l;
      while (std::getline(in, l)) lines->push_back(l);
      return static_cast<bool>(in.eof());
    };
    std::vector<std::string> a, b;
    if (out.empty() || !slurp(out, &a) || !slurp(compare, &b)) {
      std::fprintf(stderr, "sky_train: --compare needs --out and two readable files (%s, %s)\n", out.c_str(),
                   compare.c_str());
      return 1;
    }
    for (size_t i = 0; i < std::max(a.size(), b.size()); ++i)
      if (i >= a.size() || i >= b.size() || a[i] != b[i]) {
        std::fprintf(stderr, "sky_train: regenerated model %s differs from %s at line %zu: retrain and commit it\n",
                     out.c_str(), compare.c_str(), i + 1);
        rc = 1;
        break;
      }
    if (rc == 0) std::printf("regenerated model equals %s\n", compare.c_str());
  }
  if (min_loo >= 0.0) {
    if (!cv_on || loo_mean < min_loo) {
      std::fprintf(stderr, "sky_train: leave-one-image-out mean IoU %.4f is below the required %.4f\n", loo_mean,
                   min_loo);
      rc = 1;
    } else {
      std::printf("leave-one-image-out mean IoU %.4f >= %.4f\n", loo_mean, min_loo);
    }
  }
  return rc;
}
