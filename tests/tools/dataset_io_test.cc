// Readers/writers of tools/dataset: round trips and errors that name file, line and field.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "tools/dataset/csv_util.h"
#include "tools/dataset/dataset_info.h"
#include "tools/dataset/forward_images.h"
#include "tools/dataset/gnss_truth.h"
#include "tools/dataset/imu_csv.h"
#include "tools/dataset/tracks_csv.h"
#include "tools/dataset/tum.h"

namespace skygvins::dataset {
namespace {

DatasetInfo Example() {
  DatasetInfo d;
  d.scenario = "street01";
  d.seed = 7;
  d.duration_s = 12.5;
  d.t_start_ns = 1401415200000000000;
  d.t_end_ns = d.t_start_ns + 12'500'000'000;
  d.forward.enabled = true;
  d.forward.rate_hz = 10;
  d.forward.intrinsics = {"pinhole", 752, 480, 420, 421, 375.5, 239.5, 0, {0, 0, 0, 0}, 0};
  d.forward.T_b_c.translation() = Eigen::Vector3d(0.25, 0, 0.3);
  d.sky.enabled = true;
  d.sky.rate_hz = 1;
  d.sky.intrinsics = {"kannala_brandt", 1280, 1024, 542.993, 541.388, 629.003, 503.718, 0,
                      {-0.057964, -0.026466, 0.011980, -0.003041}, 190};
  d.gnss.enabled = true;
  d.gnss.p_b_ant = Eigen::Vector3d(-0.2, 0, 0.7);
  return d;
}

TEST(DatasetInfo, RoundTripsExactly) {
  const DatasetInfo d = Example();
  const std::string text = FormatDatasetInfo(d);
  DatasetInfo r;
  std::string err;
  ASSERT_TRUE(ParseDatasetInfo(text, "mem.yaml", &r, &err)) << err;
  EXPECT_EQ(r.seed, 7u);
  EXPECT_EQ(r.t_start_ns, d.t_start_ns);
  EXPECT_EQ(r.sky.intrinsics.k[1], d.sky.intrinsics.k[1]);
  EXPECT_EQ(r.forward.intrinsics.fy, 421);
  EXPECT_EQ(r.gnss.p_b_ant, d.gnss.p_b_ant);
  EXPECT_TRUE(r.forward.T_b_c.isApprox(d.forward.T_b_c, 0));
  EXPECT_EQ(FormatDatasetInfo(r), text);
}

TEST(DatasetInfo, ForwardImagesFlagRoundTripsAndIsOnlyWrittenWhenSet) {
  DatasetInfo d = Example();
  const std::string without = FormatDatasetInfo(d);
  EXPECT_EQ(without.find("images:"), std::string::npos);  // datasets without images keep their bytes
  d.forward.images = true;
  const std::string with = FormatDatasetInfo(d);
  DatasetInfo r;
  std::string err;
  ASSERT_TRUE(ParseDatasetInfo(with, "mem.yaml", &r, &err)) << err;
  EXPECT_TRUE(r.forward.images);
  EXPECT_FALSE(r.sky.images);
  EXPECT_EQ(FormatDatasetInfo(r), with);
  ASSERT_TRUE(ParseDatasetInfo(without, "mem.yaml", &r, &err)) << err;
  EXPECT_FALSE(r.forward.images);
  // Only the forward camera may say it has images.
  d.forward.images = false;
  d.sky.images = true;
  EXPECT_FALSE(ParseDatasetInfo(FormatDatasetInfo(d), "s.yaml", &r, &err));
  EXPECT_NE(err.find("s.yaml: cameras.sky.images"), std::string::npos) << err;
}

TEST(ImageList, RoundTripAndErrorsNameLineAndColumn) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(SKYGVINS_BINARY_DIR) / "tests/tools/image_list_test";
  fs::remove_all(dir);
  fs::create_directories(dir);
  for (long long t : {100LL, 200LL}) std::ofstream(dir / (std::to_string(t) + ".png")) << "x";
  std::ostringstream o;
  WriteImageListHeader(o);
  WriteImageListRow(o, 100);
  WriteImageListRow(o, 200);
  EXPECT_EQ(o.str(), "#timestamp [ns],filename\n100,100.png\n200,200.png\n");
  std::vector<StampedFile> files;
  std::string err;
  {
    std::istringstream in(o.str());
    ASSERT_TRUE(ParseImageList(in, "data.csv", dir.string(), &files, &err)) << err;
  }
  ASSERT_EQ(files.size(), 2u);
  EXPECT_EQ(files[1].t_ns, 200);
  EXPECT_EQ(files[1].path, (dir / "200.png").string());
  const std::pair<const char*, const char*> bad[] = {
      {"100,100.png\n100,100.png\n", "data.csv:2: column timestamp: not strictly increasing"},
      {"100,101.png\n", "data.csv:1: column filename: '101.png' is not <timestamp>.png"},
      {"100,100.png\n300,300.png\n", "data.csv:2: column filename: "},
      {"x,100.png\n", "data.csv:1: column timestamp"},
      {"100\n", "data.csv:1: expected 2 columns"},
  };
  for (const auto& [text, want] : bad) {
    std::istringstream in(text);
    EXPECT_FALSE(ParseImageList(in, "data.csv", dir.string(), &files, &err)) << text;
    EXPECT_NE(err.find(want), std::string::npos) << "got: " << err;
  }
  EXPECT_FALSE(ReadImageList((dir / "missing.csv").string(), dir.string(), &files, &err));
  EXPECT_NE(err.find("missing.csv"), std::string::npos) << err;
  fs::remove_all(dir);
}

TEST(DatasetInfo, UnknownKeyIsNamed) {
  std::string text = FormatDatasetInfo(Example());
  text.replace(text.find("  rate_hz: 200"), 13, "  rate_hz: 200\n  colour: red");
  DatasetInfo r;
  std::string err;
  EXPECT_FALSE(ParseDatasetInfo(text, "x.yaml", &r, &err));
  EXPECT_NE(err.find("x.yaml: imu.colour: unknown key"), std::string::npos) << err;
}

TEST(DatasetInfo, BadValueIsNamed) {
  std::string text = FormatDatasetInfo(Example());
  text.replace(text.find("      fx: 420"), 13, "      fx: -3");
  DatasetInfo r;
  std::string err;
  EXPECT_FALSE(ParseDatasetInfo(text, "x.yaml", &r, &err));
  EXPECT_NE(err.find("cameras.forward.intrinsics.fx"), std::string::npos) << err;
  text = FormatDatasetInfo(Example());
  text.replace(text.find("seed: 7"), 7, "seed: seven");
  EXPECT_FALSE(ParseDatasetInfo(text, "x.yaml", &r, &err));
  EXPECT_NE(err.find("seed: wrong type"), std::string::npos) << err;
}

TEST(ImuCsv, RoundTripAndErrors) {
  std::stringstream ss;
  WriteImuCsvHeader(ss);
  WriteImuCsvRow(ss, {100, {0.1, -0.2, 0.3}, {0.0, 0.5, 9.8}});
  WriteImuCsvRow(ss, {105, {0.1, -0.2, 0.3}, {0.0, 0.5, 9.8}});
  std::vector<ImuSample> v;
  std::string err;
  ASSERT_TRUE(ParseImuCsv(ss, "imu.csv", &v, &err)) << err;
  ASSERT_EQ(v.size(), 2u);
  EXPECT_EQ(v[1].t_ns, 105);
  EXPECT_DOUBLE_EQ(v[0].accel_mps2.z(), 9.8);
  std::stringstream bad("#h\n100,1,2,3,4,5,6\n200,1,2,x,4,5,6\n");
  EXPECT_FALSE(ParseImuCsv(bad, "imu.csv", &v, &err));
  EXPECT_EQ(err, "imu.csv:3: column w_z: not a finite number");
  std::stringstream back("100,1,2,3,4,5,6\n100,1,2,3,4,5,6\n");
  EXPECT_FALSE(ParseImuCsv(back, "imu.csv", &v, &err));
  EXPECT_NE(err.find("imu.csv:2"), std::string::npos);
  std::stringstream nan("100,1,2,nan,4,5,6\n");
  EXPECT_FALSE(ParseImuCsv(nan, "imu.csv", &v, &err));
}

TEST(Tum, ParsesTimestampsExactlyAndRejectsBadQuaternions) {
  std::stringstream ss("# c\n1401415200.000000005 1 2 3 0 0 0 1\n1401415200.25 1 2 3 0 0 0.7071068 0.7071068\n");
  std::vector<StampedPose> v;
  std::string err;
  ASSERT_TRUE(ParseTum(ss, "gt.tum", &v, &err)) << err;
  EXPECT_EQ(v[0].t_ns, 1401415200000000005);
  EXPECT_EQ(v[1].t_ns, 1401415200250000000);
  std::stringstream out;
  WriteTumRow(out, v[0]);
  EXPECT_EQ(out.str().substr(0, 21), "1401415200.000000005 ");
  std::stringstream bad("1 0 0 0 0 0 0 2\n");
  EXPECT_FALSE(ParseTum(bad, "gt.tum", &v, &err));
  EXPECT_NE(err.find("gt.tum:1: quaternion norm"), std::string::npos) << err;
}

TEST(TracksCsv, RoundTripAndErrors) {
  std::stringstream ss;
  WriteTracksCsvHeader(ss);
  WriteTracksCsvRow(ss, {10, 3, 100.25, 200.5});
  std::vector<FeatureObs> v;
  std::string err;
  ASSERT_TRUE(ParseTracksCsv(ss, "t.csv", &v, &err)) << err;
  EXPECT_EQ(v[0].track_id, 3);
  EXPECT_DOUBLE_EQ(v[0].v, 200.5);
  std::stringstream bad("10,3,1.0\n");
  EXPECT_FALSE(ParseTracksCsv(bad, "t.csv", &v, &err));
  EXPECT_NE(err.find("t.csv:1: expected 4 columns"), std::string::npos);
}

TEST(GnssTruthCsv, RoundTripAndErrors) {
  std::stringstream ss;
  WriteGnssTruthHeader(ss);
  GnssTruthRow r;
  r.t_ns = 5;
  r.sat = *SatId::Parse("C60");
  r.label = SignalLabel::kNlos;
  r.extra_delay_m = 12.5;
  WriteGnssTruthRow(ss, r);
  std::vector<GnssTruthRow> v;
  std::string err;
  ASSERT_TRUE(ParseGnssTruthCsv(ss, "g.csv", &v, &err)) << err;
  EXPECT_EQ(v[0].sat, r.sat);
  EXPECT_EQ(v[0].label, SignalLabel::kNlos);
  EXPECT_DOUBLE_EQ(v[0].extra_delay_m, 12.5);
  std::stringstream bad("5,G01,MAYBE,0,0,0,0,0,0,0\n");
  EXPECT_FALSE(ParseGnssTruthCsv(bad, "g.csv", &v, &err));
  EXPECT_NE(err.find("column label"), std::string::npos);
}

TEST(CsvUtil, SecondsToNs) {
  int64_t ns = 0;
  EXPECT_TRUE(ParseSecondsToNs("12.5", &ns));
  EXPECT_EQ(ns, 12'500'000'000);
  EXPECT_TRUE(ParseSecondsToNs("-0.000000001", &ns));
  EXPECT_EQ(ns, -1);
  EXPECT_FALSE(ParseSecondsToNs("1e3", &ns));
  EXPECT_FALSE(ParseSecondsToNs("", &ns));
  EXPECT_EQ(NsToSecondsText(-1), "-0.000000001");
}

}  // namespace
}  // namespace skygvins::dataset
