// Live Link Face CSV, then what `transfer --livelink` does with an accepted
// take: match its channels to ICT's pose names and sample the sequence.
#include "facetransfer/livelink.h"
#include "fuzz_support.h"

#include <cmath>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  ftfuzz::expectInputErrorOnly([&] {
    const ft::LiveLinkTake take = ft::parseLiveLinkCsv(ftfuzz::text(data, size), "fuzz.csv");
    for (const auto& row : take.values)
      if (row.size() != take.channels.size()) __builtin_trap();
    for (size_t i = 1; i < take.times.size(); ++i)
      if (!(take.times[i] > take.times[i - 1])) __builtin_trap();
    static const std::vector<std::string> poses{"eyeBlink_L", "eyeBlink_R", "jawOpen", "browInnerUp_L",
                                                "browInnerUp_R", "mouthLeft", "cheekPuff_L"};
    const ft::ChannelMapping m = ft::mapChannels(take.channels, poses);
    if (m.poses.size() != take.channels.size()) __builtin_trap();
    const ft::Sequence s = ft::liveLinkSequence(take, m, poses.size());
    (void)s;
  });
  return 0;
}
