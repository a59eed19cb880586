// Timeline JSON, then what the CLI and the app do with an accepted timeline:
// sample it at every frame and write it back.
#include "facetransfer/sequence.h"
#include "facetransfer/timeline.h"
#include "fuzz_support.h"

#include <cmath>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  ftfuzz::expectInputErrorOnly([&] {
    const ft::Timeline t = ft::parseTimeline(ftfuzz::text(data, size), "fuzz.json");
    if (!(t.duration() * t.fps <= ft::kMaxTimelineFrames)) __builtin_trap();
    const std::vector<std::string> poses{"jawOpen", "eyeBlink_L", "a"};
    (void)t.keyTimes();
    // Sampling a long timeline is legitimately slow; a short one must be exact.
    if (t.duration() * t.fps <= 2000) {
      const ft::WeightTrack w = ft::sampleTimeline(t, poses);
      for (const auto& k : w.weights)
        for (double x : k)
          if (!std::isfinite(x)) __builtin_trap();
    }
    (void)ft::parseTimeline(ft::timelineToJson(t), "fuzz-again.json");
  });
  return 0;
}
