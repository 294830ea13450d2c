#include "estimator/sky/sky_classifier.h"

#include <sstream>

#include <gtest/gtest.h>

namespace skygvins::sky {
namespace {

TEST(SkyClassifier, ShippedModelIsValid) {
  std::string why;
  const SkyClassifierModel& m = DefaultSkyClassifier();
  EXPECT_TRUE(m.IsValid(&why)) << why;
  EXPECT_GE(m.hidden, 4);
}

TEST(SkyClassifier, WriteThenParseIsExact) {
  const SkyClassifierModel& m = DefaultSkyClassifier();
  std::stringstream ss;
  WriteSkyClassifier(m, ss, "two\nline comment");
  SkyClassifierModel q;
  std::string err;
  ASSERT_TRUE(ParseSkyClassifier(ss, &q, &err)) << err;
  EXPECT_EQ(q.hidden, m.hidden);
  EXPECT_EQ(q.w1, m.w1);
  EXPECT_EQ(q.b1, m.b1);
  EXPECT_EQ(q.w2, m.w2);
  EXPECT_EQ(q.b2, m.b2);
  EXPECT_EQ(q.mean, m.mean);
  EXPECT_EQ(q.inv_std, m.inv_std);
  EXPECT_EQ(q.threshold, m.threshold);
  EXPECT_EQ(q.smooth_kernel, m.smooth_kernel);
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
  t3.replace(t3.find("b2 "), 3, "b2 nan ");
  EXPECT_FALSE(parse(t3, &err));
}

}  // namespace
}  // namespace skygvins::sky
