// FramePairer: pairs within the tolerance, a single frame once its partner cannot come (the other
// camera sent a later frame, or has been silent for the timeout), everything at the end.
#include <gtest/gtest.h>

#include "frame_pairer.hpp"

namespace thermomap::host {
namespace {

constexpr Nanoseconds kMs = 1'000'000;

Image frameAt(Nanoseconds stamp) {
  Image i;
  i.stamp = stamp;
  return i;
}

TEST(FramePairer, PairsWithinTheToleranceAndWaitsForAPartnerThatMayStillCome) {
  FramePairer p(10 * kMs, 500 * kMs);
  p.setStart(0);
  p.push(frameAt(100 * kMs), true);
  EXPECT_FALSE(p.next(false));  // the thermal frame of that time may still come
  p.push(frameAt(105 * kMs), false);
  const std::optional<FramePair> pair = p.next(false);
  ASSERT_TRUE(pair);
  ASSERT_TRUE(pair->rgb && pair->thermal);
  EXPECT_EQ(pair->stamp(), 100 * kMs);
  EXPECT_TRUE(p.empty());
}

TEST(FramePairer, AFrameGoesAloneOnceItsPartnerCannotCome) {
  FramePairer p(10 * kMs, 500 * kMs);
  p.setStart(0);
  p.push(frameAt(100 * kMs), true);
  p.push(frameAt(150 * kMs), false);  // the thermal camera has moved past 100 ms
  std::optional<FramePair> f = p.next(false);
  ASSERT_TRUE(f);
  EXPECT_TRUE(f->rgb && !f->thermal);
  EXPECT_FALSE(p.next(false));  // 150 ms: the RGB frame of that time may still come
  // The RGB camera falls silent: 500 ms after its last frame (100 ms), its partner goes alone.
  p.noteStamp(590 * kMs);
  EXPECT_FALSE(p.next(false));
  p.noteStamp(610 * kMs);
  f = p.next(false);
  ASSERT_TRUE(f);
  EXPECT_TRUE(!f->rgb && f->thermal);
  EXPECT_EQ(f->stamp(), 150 * kMs);
}

TEST(FramePairer, EveryFrameLeavesAtTheEndInStampOrder) {
  FramePairer p(10 * kMs, 500 * kMs);
  p.setStart(0);
  p.push(frameAt(100 * kMs), false);
  p.push(frameAt(200 * kMs), false);
  p.push(frameAt(205 * kMs), true);
  std::vector<Nanoseconds> stamps;
  std::vector<bool> paired;
  while (std::optional<FramePair> f = p.next(true)) {
    stamps.push_back(f->stamp());
    paired.push_back(f->rgb && f->thermal);
  }
  EXPECT_EQ(stamps, (std::vector<Nanoseconds>{100 * kMs, 205 * kMs}));
  EXPECT_EQ(paired, (std::vector<bool>{false, true}));
}

}  // namespace
}  // namespace thermomap::host
