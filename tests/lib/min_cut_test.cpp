// The minimum cut closed_openings.cpp cuts closings out with (min_cut.cpp).
#include "min_cut.h"

#include <gtest/gtest.h>

using namespace ft;

// A path of four nodes, the source holding the first and the sink the
// last: the cut falls on the cheapest link, whichever it is.
TEST(MinCut, APathIsCutAtItsCheapestLink) {
  for (size_t cheap = 0; cheap < 3; ++cheap) {
    CutGraph g;
    g.source = {5, 0, 0, 0};
    g.sink = {0, 0, 0, 5};
    for (size_t i = 0; i < 3; ++i) g.links.push_back({i, i + 1, i == cheap ? 0.5 : 2.0});
    const std::vector<char> side = sourceSide(g);
    for (size_t i = 0; i < 4; ++i) EXPECT_EQ(side[i] != 0, i <= cheap) << "cheap link " << cheap << ", node " << i;
  }
}

// A node pulled both ways goes with the stronger pull when its links are
// cheaper than the difference, and with its neighbours when they are not.
TEST(MinCut, ANodeFollowsItsPullOrItsLinks) {
  CutGraph g;
  g.source = {10, 0, 0};
  g.sink = {0, 3, 10};
  g.links = {{0, 1, 1.0}, {1, 2, 1.0}};
  EXPECT_EQ(sourceSide(g), (std::vector<char>{1, 0, 0})) << "pulled out by 3, held in by 1";
  g.links = {{0, 1, 5.0}, {1, 2, 1.0}};
  EXPECT_EQ(sourceSide(g), (std::vector<char>{1, 1, 0})) << "pulled out by 3, held in by 5";
}
