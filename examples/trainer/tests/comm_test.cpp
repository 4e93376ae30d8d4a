// comm_test.cpp — the data-parallel communicator: rank seeds, the config comparison, the pooled
// normalizer merge against one process seeing every sample, and (under mpirun -np 2) the MPI
// collectives against values every rank can compute alone. Without mpirun the MPI build's
// make_comm gives the serial communicator, which the same tests check.
#include <gtest/gtest.h>

#include <memory>
#include <numeric>
#include <set>

#include "trainer/comm.hpp"
#include "trainer/config.hpp"
#include "trainer/rl_core.hpp"

namespace {

using namespace trainer;

Comm* g_comm = nullptr;

TEST(RankSeed, RankZeroKeepsTheRunSeedOthersDiffer) {
  EXPECT_EQ(rank_seed(42, 0), 42u);
  std::set<std::uint64_t> seen{42};
  for (int r = 1; r < 64; ++r) EXPECT_TRUE(seen.insert(rank_seed(42, r)).second) << r;
  EXPECT_NE(rank_seed(42, 1), rank_seed(43, 1));
  // Rank r > 0 gets the (r + 1)-th SplitMix64(seed) output; pinned values from an independent
  // big-integer model (unchanged since the mixer moved to unirelo/random.hpp).
  EXPECT_EQ(rank_seed(42, 1), 0x28EFE333B266F103ull);
  EXPECT_EQ(rank_seed(42, 2), 0x47526757130F9F52ull);
  EXPECT_EQ(rank_seed(42, 3), 0x581CE1FF0E4AE394ull);
}

TEST(ConfigDifference, NamesTheFirstDifferingKey) {
  TrainConfig a, b;
  EXPECT_EQ(config_difference(to_yaml(a), to_yaml(b)), "");
  b.ppo.lr = 0.5;
  const std::string d = config_difference(to_yaml(b), to_yaml(a));
  EXPECT_NE(d.find("key 'ppo.lr'"), std::string::npos) << d;
  EXPECT_NE(d.find("0.5"), std::string::npos) << d;
  EXPECT_NE(config_difference("x: 1\n", "x: 1\ny: 2\n").find("key 'y'"), std::string::npos);
}

TEST(NormMerge, PooledMomentsEqualOneProcessSeeingEverySample) {
  // Two "ranks" with 3 and 5 samples of dim 2, merged as the trainer merges them (sums of n, n·mean,
  // M2 + n·mean²), against RunningNorm::update on all 8.
  const std::vector<float> a = {1, 10, 2, 11, 4, 9}, b = {0, 12, 3, 10, 5, 10, 6, 8, 2, 9};
  RunningNorm ref(2), merged(2);
  ref.update(a.data(), 3);
  ref.update(b.data(), 5);
  auto sums = [](const std::vector<float>& x, int n) {
    RunningNorm probe(2);
    std::vector<double> m(2), m2(2), s(5, 0.0);
    probe.batch_moments(x.data(), n, m.data(), m2.data());
    s[0] = n;
    for (int i = 0; i < 2; ++i) {
      s[1 + i] = n * m[i];
      s[3 + i] = m2[i] + n * m[i] * m[i];
    }
    return s;
  };
  // first batch pooled from one rank, second from two
  const auto s1 = sums(a, 3);
  std::vector<double> m(2), m2(2);
  for (int i = 0; i < 2; ++i) {
    m[i] = s1[1 + i] / s1[0];
    m2[i] = s1[3 + i] - s1[0] * m[i] * m[i];
  }
  merged.merge(s1[0], m.data(), m2.data());
  const std::vector<float> b1(b.begin(), b.begin() + 4), b2(b.begin() + 4, b.end());
  auto t1 = sums(b1, 2), t2 = sums(b2, 3);
  for (std::size_t k = 0; k < t1.size(); ++k) t1[k] += t2[k];
  for (int i = 0; i < 2; ++i) {
    m[i] = t1[1 + i] / t1[0];
    m2[i] = t1[3 + i] - t1[0] * m[i] * m[i];
  }
  merged.merge(t1[0], m.data(), m2.data());
  EXPECT_EQ(merged.count(), ref.count());
  for (int i = 0; i < 2; ++i) {
    EXPECT_NEAR(merged.mean(i), ref.mean(i), 1e-12);
    EXPECT_NEAR(merged.var(i), ref.var(i), 1e-12);
  }
}

TEST(Comm, SumIsTheSameOnEveryRankAndEqualsTheClosedForm) {
  Comm& c = *g_comm;
  const int K = c.size();
  std::vector<double> d = {1.0 + c.rank(), 0.1 * (c.rank() + 1)};
  std::vector<float> f = {static_cast<float>(c.rank()), 2.0f};
  c.sum(d.data(), d.size(), 0);
  c.sum(f.data(), f.size(), 1);
  EXPECT_DOUBLE_EQ(d[0], K + K * (K - 1) / 2.0);
  EXPECT_NEAR(d[1], 0.1 * K * (K + 1) / 2.0, 1e-12);
  EXPECT_FLOAT_EQ(f[0], static_cast<float>(K * (K - 1) / 2));
  EXPECT_FLOAT_EQ(f[1], 2.0f * K);
  // identical bits everywhere: gather rank 0's result and compare
  std::string mine(reinterpret_cast<const char*>(d.data()), d.size() * sizeof(double));
  for (const auto& s : c.gather_all(mine, 0)) EXPECT_EQ(s, mine);
  EXPECT_GE(c.stats(0).calls, K > 1 ? 2u : 0u);
}

TEST(Comm, GatherAllKeepsRankOrderAndSizesBroadcastSendsRankZeros) {
  Comm& c = *g_comm;
  const std::string mine(static_cast<std::size_t>(c.rank() * 3), static_cast<char>('a' + c.rank()));
  const auto all = c.gather_all(mine, 0);
  ASSERT_EQ(static_cast<int>(all.size()), c.size());
  for (int r = 0; r < c.size(); ++r) EXPECT_EQ(all[static_cast<std::size_t>(r)], std::string(static_cast<std::size_t>(r * 3), static_cast<char>('a' + r)));
  EXPECT_EQ(c.broadcast(c.rank() == 0 ? "root text" : "other", 1), "root text");
}

}  // namespace

int main(int argc, char** argv) {
  auto comm = make_comm(&argc, &argv);
  g_comm = comm.get();
  ::testing::InitGoogleTest(&argc, argv);
  if (comm->rank() != 0) ::testing::GTEST_FLAG(print_time) = false;
  std::printf("[comm_test] %s communicator, rank %d of %d\n", comm->name(), comm->rank(), comm->size());
  return RUN_ALL_TESTS();
}
