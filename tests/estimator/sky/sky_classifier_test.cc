#include "estimator/sky/sky_classifier.h"

#include <sstream>

#include <gtest/gtest.h>

namespace skygvins::sky {
namespace {

TEST(SkyClassifier, ShippedModelIsValid) {
  std::string why;
  const SkyClassifierModel& m = DefaultSkyClassifier();
  EXPECT_TRUE(m.IsValid(&why)) << why;
  EXPECT_GE(m.stage1.hidden, 4);
  EXPECT_EQ(m.stage1.inputs, kSkyFeatureCount);
}

TEST(SkyClassifier, WriteThenParseIsExact) {
  const SkyClassifierModel& m = DefaultSkyClassifier();
  std::stringstream ss;
  WriteSkyClassifier(m, ss, "two\nline comment");
  SkyClassifierModel q;
  std::string err;
  ASSERT_TRUE(ParseSkyClassifier(ss, &q, &err)) << err;
  for (auto [a, b] : {std::pair{&q.stage1, &m.stage1}, std::pair{&q.stage2, &m.stage2}}) {
    EXPECT_EQ(a->hidden, b->hidden);
    EXPECT_EQ(a->w1, b->w1);
    EXPECT_EQ(a->b1, b->b1);
    EXPECT_EQ(a->w2, b->w2);
    EXPECT_EQ(a->b2, b->b2);
    EXPECT_EQ(a->mean, b->mean);
    EXPECT_EQ(a->inv_std, b->inv_std);
  }
  EXPECT_EQ(q.threshold, m.threshold);
  EXPECT_EQ(q.smooth_kernel, m.smooth_kernel);
  EXPECT_EQ(q.work_radius, m.work_radius);
}

TEST(SkyClassifier, ParseErrorsNameTheLine) {
  std::stringstream good;
  WriteSkyClassifier(DefaultSkyClassifier(), good);
  const std::string text = good.str();
  auto parse = [](const std::string& t, std::string* err) {
    std::istringstream in(t);
    SkyClassifierModel m;
    return ParseSkyClassifier(in, &m, err, "m.txt");
  };
  std::string err;
  EXPECT_FALSE(parse("", &err));
  EXPECT_FALSE(parse("skyclf 2\n", &err));
  EXPECT_NE(err.find("m.txt:1:"), std::string::npos) << err;
  EXPECT_FALSE(parse(text + "bogus 1\n", &err));
  EXPECT_NE(err.find("unknown key 'bogus'"), std::string::npos) << err;
  std::string t2 = text;
  t2.replace(t2.find("features blue"), 13, "features BLUE");
  EXPECT_FALSE(parse(t2, &err));
  EXPECT_NE(err.find("m.txt:2: feature 0 is 'BLUE'"), std::string::npos) << err;
  std::string t3 = text;
  t3.replace(t3.find("\nb2 "), 4, "\nb2 nan ");
  EXPECT_FALSE(parse(t3, &err));
  std::string t4 = text;
  const size_t hpos = t4.find("\nhidden ");
  t4.replace(hpos, t4.find('\n', hpos + 1) - hpos, "\nhidden 0");
  EXPECT_FALSE(parse(t4, &err));
  EXPECT_NE(err.find("hidden must be an integer in [1, 256]"), std::string::npos) << err;
}

}  // namespace
}  // namespace skygvins::sky
