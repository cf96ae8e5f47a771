#include "innik/core/random_streams.hpp"

#include <algorithm>
#include <numeric>
#include <set>
#include <vector>

#include <gtest/gtest.h>

namespace innik {
namespace {

constexpr StreamDomain kAllDomains[] = {
    StreamDomain::kDatasetChunk,       StreamDomain::kInitialWeights,
    StreamDomain::kPermutations,       StreamDomain::kAdamShuffle,
    StreamDomain::kAdamNoise,          StreamDomain::kNloptShuffle,
    StreamDomain::kNloptNoise,         StreamDomain::kValidationNoise,
    StreamDomain::kValidationLatents,  StreamDomain::kMixtureInit,
    StreamDomain::kEvalLatents,        StreamDomain::kEvalStandardNormal,
    StreamDomain::kReferencePosterior, StreamDomain::kSolveLatents,
    StreamDomain::kNewtonStarts,       StreamDomain::kPlotLatents,
    StreamDomain::kLookupTable,        StreamDomain::kResample,
    StreamDomain::kWorkspaceTargets,   StreamDomain::kBenchTargets,
    StreamDomain::kRestartStarts,      StreamDomain::kRestartReference,
    StreamDomain::kFreshData,
    StreamDomain::kNearTargets,
};

// The collisions the hand-picked offsets had (Adam's shuffle at epoch 4000
// was validation's stream at epoch 0; dataset chunk c was the network's
// initial weights for c = 0) cannot happen: no two (domain, index) pairs
// over the indices a run uses share a stream.
TEST(RandomStreams, DomainsNeverShareAStream) {
  std::set<std::uint64_t> seen;
  std::size_t count = 0;
  for (std::uint64_t seed : {0ULL, 1ULL, 12345ULL}) {
    for (StreamDomain d : kAllDomains) {
      for (std::uint64_t index = 0; index < 5000; ++index) {
        seen.insert(stream_seed(seed, d, index));
        ++count;
      }
    }
  }
  EXPECT_EQ(seen.size(), count);
}

TEST(RandomStreams, SameArgumentsSameStream) {
  EXPECT_EQ(stream_seed(7, StreamDomain::kAdamShuffle, 3),
            stream_seed(7, StreamDomain::kAdamShuffle, 3));
  EXPECT_NE(stream_seed(7, StreamDomain::kAdamShuffle, 3),
            stream_seed(8, StreamDomain::kAdamShuffle, 3));
}

TEST(RandomStreams, PoseHashTreatsSignedZeroAlikeAndSeparatesPoses) {
  const double a[] = {0.0, 1.5}, b[] = {-0.0, 1.5}, c[] = {1.5, 0.0};
  EXPECT_EQ(pose_hash(a, 2), pose_hash(b, 2));
  EXPECT_NE(pose_hash(a, 2), pose_hash(c, 2));
  EXPECT_NE(pose_hash(a, 1), pose_hash(a, 2));
}

TEST(RandomStreams, ShuffleIsADeterministicPermutation) {
  std::vector<int> v(1000), w(1000);
  std::iota(v.begin(), v.end(), 0);
  w = v;
  Rng r1(3), r2(3);
  shuffle(r1, v.data(), static_cast<std::int64_t>(v.size()));
  shuffle(r2, w.data(), static_cast<std::int64_t>(w.size()));
  EXPECT_EQ(v, w);
  std::vector<int> sorted = v;
  std::sort(sorted.begin(), sorted.end());
  for (int i = 0; i < 1000; ++i) ASSERT_EQ(sorted[i], i);
  int fixed_points = 0;
  for (int i = 0; i < 1000; ++i) fixed_points += v[i] == i;
  EXPECT_LT(fixed_points, 10);  // a shuffle, not the identity (expected 1)
}

}  // namespace
}  // namespace innik
