#include "luxfield/util/units.h"

#include <gtest/gtest.h>

#include "luxfield/util/error.h"

namespace luxfield {

TEST(Units, LengthsInEveryUnit) {
  EXPECT_DOUBLE_EQ(parseLength("30mm"), 0.03);
  EXPECT_DOUBLE_EQ(parseLength("0.75m"), 0.75);
  EXPECT_DOUBLE_EQ(parseLength("2in"), 0.0508);
  EXPECT_DOUBLE_EQ(parseLength("5.068 mm"), 0.005068);
  EXPECT_DOUBLE_EQ(parseLength("1.5cm"), 0.015);
  EXPECT_DOUBLE_EQ(parseLength("25um"), 25e-6);
  EXPECT_DOUBLE_EQ(parseLength("25\xc2\xb5m"), 25e-6);
  EXPECT_DOUBLE_EQ(parseLength("1ft"), 0.3048);
  EXPECT_DOUBLE_EQ(parseLength("-20mm"), -0.02);
  EXPECT_DOUBLE_EQ(parseLength("+1e-3m"), 1e-3);
}

TEST(Units, RejectsBadLengthsWithTheOptionName) {
  for (const char* bad : {"30", "", "mm", "30 parsecs", "30mmx", "nanmm", "infm", "1..2mm"}) {
    try {
      parseLength(bad, "--dual-width");
      ADD_FAILURE() << "accepted '" << bad << "'";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("--dual-width"), std::string::npos) << e.what();
    }
  }
  EXPECT_THROW(parsePositiveLength("0mm"), Error);
  EXPECT_THROW(parsePositiveLength("-1mm"), Error);
}

TEST(Units, PairsCountsRatios) {
  const auto [w, h] = parseLengthPair("27.15mmx18.1mm");
  EXPECT_DOUBLE_EQ(w, 0.02715);
  EXPECT_DOUBLE_EQ(h, 0.0181);
  EXPECT_THROW(parseLengthPair("27.15mm"), Error);
  EXPECT_THROW(parseLengthPair("27.15x18.1mm"), Error);
  EXPECT_EQ(parseCountPair("41x41"), (std::pair<int, int>{41, 41}));
  EXPECT_EQ(parseCountPair("9x7"), (std::pair<int, int>{9, 7}));
  EXPECT_EQ(parseCountPair("5"), (std::pair<int, int>{5, 5}));
  EXPECT_THROW(parseCountPair("0x5"), Error);
  EXPECT_THROW(parseCountPair("4.5x5"), Error);
  EXPECT_DOUBLE_EQ(parseRatio("1:50000"), 50000);
  EXPECT_THROW(parseRatio("50000"), Error);
  EXPECT_THROW(parseRatio("2:1"), Error);
  EXPECT_EQ(formatLength(0.03), "30 mm");
  EXPECT_EQ(formatLength(1.2), "1.2 m");
}

}  // namespace luxfield
