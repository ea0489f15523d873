// The BBA algebra of bba.hpp: hand-computed cases and properties over seeded random BBAs.
#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "evigrid/bba.hpp"
#include "tests/core/random_bba.hpp"

namespace evigrid {
namespace {

constexpr int kTrials = 5000;
constexpr float kTol = 1e-6F;

void expect_near(const Bba& got, const Bba& want, float tol = kTol) {
  EXPECT_NEAR(got.empty, want.empty, tol);
  EXPECT_NEAR(got.free, want.free, tol);
  EXPECT_NEAR(got.occ, want.occ, tol);
  EXPECT_NEAR(got.omega, want.omega, tol);
}

float sum(const Bba& m) { return m.empty + m.free + m.occ + m.omega; }

// --- hand-computed cases -------------------------------------------------------------------

TEST(ConjunctiveRule, LaserHitWithStereoHit) {
  // λ = 0.7 laser hit, stereo m(O) = 0.5: O = .35 + .7·.5 + .3·.5 = .85, Ω = .15, no conflict.
  const Combination c = conjunctive(Bba{0, 0, 0.7F, 0.3F}, Bba{0, 0, 0.5F, 0.5F});
  expect_near(c.m, Bba{0, 0, 0.85F, 0.15F});
  EXPECT_EQ(c.conflict, 0.0F);
}

TEST(ConjunctiveRule, HandComputedConflict) {
  // F = .6·.2 + .6·.3 + .3·.2 = .36; O = .1·.5 + .1·.3 + .3·.5 = .23; Ω = .09; K = .6·.5 + .1·.2 = .32.
  const Combination c = conjunctive(Bba{0, 0.6F, 0.1F, 0.3F}, Bba{0, 0.2F, 0.5F, 0.3F});
  expect_near(c.m, Bba{0.32F, 0.36F, 0.23F, 0.09F});
  EXPECT_NEAR(c.conflict, 0.32F, kTol);
}

TEST(ConjunctiveRule, InputsCarryingEmptyMass) {
  // a = (.2, .3, .1, .4), b = (.1, .2, .3, .4): F = .06 + .12 + .08, O = .03 + .04 + .12, Ω = .16,
  // K = (.09 + .02) + (.2 + .1 − .02) = .39 (inherited m(∅) counted in K).
  const Combination c = conjunctive(Bba{0.2F, 0.3F, 0.1F, 0.4F}, Bba{0.1F, 0.2F, 0.3F, 0.4F});
  expect_near(c.m, Bba{0.39F, 0.26F, 0.19F, 0.16F});
  EXPECT_NEAR(c.conflict, 0.39F, kTol);
  EXPECT_NEAR(sum(c.m), 1.0F, kTol);
}

TEST(ConjunctiveRule, MovingObjectConflictSplit) {
  const Bba map{0, 0.8F, 0.0F, 0.2F};
  const Bba scan{0, 0.1F, 0.7F, 0.2F};
  EXPECT_NEAR(conflict_free_occ(map, scan), 0.56F, kTol);
  EXPECT_NEAR(conflict_occ_free(map, scan), 0.0F, kTol);
  EXPECT_NEAR(conjunctive(map, scan).conflict, 0.56F, kTol);
}

TEST(DempsterRule, HandComputedNormalisation) {
  const Combination c = dempster(Bba{0, 0.6F, 0.1F, 0.3F}, Bba{0, 0.2F, 0.5F, 0.3F});
  expect_near(c.m, Bba{0.0F, 0.36F / 0.68F, 0.23F / 0.68F, 0.09F / 0.68F});
  EXPECT_NEAR(c.conflict, 0.32F, kTol);
}

TEST(DempsterRule, LaserFreeAgainstStereoHit) {
  // Laser says free (λ = .7), stereo says occupied (.4): K = .28, F = .7·.6/.72, O = .3·.4/.72.
  const Combination c = dempster(Bba{0, 0.7F, 0, 0.3F}, Bba{0, 0, 0.4F, 0.6F});
  EXPECT_NEAR(c.conflict, 0.28F, kTol);
  expect_near(c.m, Bba{0, 0.42F / 0.72F, 0.12F / 0.72F, 0.18F / 0.72F});
}

TEST(DempsterRule, TotalConflictGivesVacuousWithConflictOne) {
  const Combination c = dempster(Bba{0, 1, 0, 0}, Bba{0, 0, 1, 0});
  EXPECT_EQ(c.m, kVacuous);
  EXPECT_EQ(c.conflict, 1.0F);
  // Also when the conflict comes from the inputs' own m(∅).
  const Combination e = dempster(Bba{1, 0, 0, 0}, Bba{0, 0.3F, 0.2F, 0.5F});
  EXPECT_EQ(e.m, kVacuous);
  EXPECT_EQ(e.conflict, 1.0F);
  // The unnormalised rule keeps it as m(∅) = 1.
  const Combination u = conjunctive(Bba{0, 1, 0, 0}, Bba{0, 0, 1, 0});
  EXPECT_EQ(u.m, (Bba{1, 0, 0, 0}));
  EXPECT_EQ(u.conflict, 1.0F);
}

TEST(DempsterRule, NearTotalConflictStaysAccurate) {
  // K = 1 − 1e-6: 1 − K would lose most digits in float; the non-conflicting mass does not.
  const float eps = 1e-6F;
  const Combination c = dempster(Bba{0, 1.0F - eps, 0, eps}, Bba{0, 0, 1.0F - eps, eps});
  // F ∝ (1−ε)ε, O ∝ ε(1−ε), Ω ∝ ε²: F = O = (1−ε)/(2−ε), Ω = ε/(2−ε).
  EXPECT_NEAR(c.m.free, (1 - eps) / (2 - eps), kTol);
  EXPECT_NEAR(c.m.occ, (1 - eps) / (2 - eps), kTol);
  EXPECT_NEAR(c.m.omega, eps / (2 - eps), 1e-9F);
  EXPECT_NEAR(c.conflict, (1 - eps) * (1 - eps), 1e-7F);  // K = m1(F)·m2(O)
  EXPECT_TRUE(is_valid(c.m));
}

TEST(Discount, HandComputed) {
  expect_near(discount(Bba{0, 0.6F, 0.2F, 0.2F}, 0.5F), Bba{0, 0.3F, 0.1F, 0.6F});
  expect_near(discount(Bba{0.2F, 0.4F, 0.2F, 0.2F}, 0.5F), Bba{0.1F, 0.2F, 0.1F, 0.6F});
  // α outside [0, 1] is clamped.
  EXPECT_EQ(discount(Bba{0, 0.6F, 0.2F, 0.2F}, -3.0F), kVacuous);
  expect_near(discount(Bba{0, 0.6F, 0.2F, 0.2F}, 7.0F), Bba{0, 0.6F, 0.2F, 0.2F});
}

TEST(BeliefPlausibility, HandComputed) {
  const Bba m{0.1F, 0.5F, 0.1F, 0.3F};
  EXPECT_FLOAT_EQ(belief_free(m), 0.5F);
  EXPECT_FLOAT_EQ(belief_occ(m), 0.1F);
  EXPECT_FLOAT_EQ(belief_omega(m), 0.9F);
  EXPECT_FLOAT_EQ(plausibility_free(m), 0.8F);
  EXPECT_FLOAT_EQ(plausibility_occ(m), 0.4F);
  EXPECT_FLOAT_EQ(plausibility_omega(m), 0.9F);
}

TEST(Pignistic, HandComputed) {
  EXPECT_FLOAT_EQ(pignistic_free(Bba{0, 0.6F, 0.2F, 0.2F}), 0.7F);
  EXPECT_FLOAT_EQ(pignistic_occ(Bba{0, 0.6F, 0.2F, 0.2F}), 0.3F);
  // With m(∅) = .2: BetP(F) = (.3 + .4/2)/.8.
  EXPECT_FLOAT_EQ(pignistic_free(Bba{0.2F, 0.3F, 0.1F, 0.4F}), 0.625F);
  EXPECT_FLOAT_EQ(pignistic_occ(Bba{0.2F, 0.3F, 0.1F, 0.4F}), 0.375F);
  EXPECT_FLOAT_EQ(pignistic_occ(kVacuous), 0.5F);
  EXPECT_FLOAT_EQ(pignistic_occ(Bba{1, 0, 0, 0}), 0.5F);
}

TEST(YagerEntropy, KnownBbas) {
  EXPECT_EQ(entropy(kVacuous), 0.0F);
  EXPECT_EQ(entropy(Bba{0, 1, 0, 0}), 0.0F);
  EXPECT_EQ(entropy(Bba{0, 0, 1, 0}), 0.0F);
  EXPECT_NEAR(entropy(Bba{0, 0.5F, 0.5F, 0}), std::numbers::ln2_v<float>, kTol);
  // −.6·ln .8 − .2·ln .4 − .2·ln 1.
  EXPECT_NEAR(entropy(Bba{0, 0.6F, 0.2F, 0.2F}), -0.6 * std::log(0.8) - 0.2 * std::log(0.4), kTol);
  // m(∅) has no term; pl(Ω) = 1 − m(∅) = .5: −.5·ln .5. No NaN, no infinity.
  EXPECT_NEAR(entropy(Bba{0.5F, 0, 0, 0.5F}), 0.5 * std::log(2.0), kTol);
  EXPECT_EQ(entropy(Bba{1, 0, 0, 0}), 0.0F);
}

TEST(YagerSpecificity, KnownBbas) {
  EXPECT_EQ(specificity(kVacuous), 0.5F);
  EXPECT_EQ(specificity(Bba{0, 1, 0, 0}), 1.0F);
  EXPECT_EQ(specificity(Bba{0, 0, 1, 0}), 1.0F);
  EXPECT_FLOAT_EQ(specificity(Bba{0, 0.6F, 0.2F, 0.2F}), 0.9F);
  EXPECT_EQ(specificity(Bba{1, 0, 0, 0}), 0.0F);
}

TEST(IsValid, RejectsBadBbas) {
  EXPECT_TRUE(is_valid(kVacuous));
  EXPECT_TRUE(is_valid(Bba{0.1F, 0.2F, 0.3F, 0.4F}));
  EXPECT_FALSE(is_valid(Bba{0, 0.6F, 0.6F, 0}));                // sums to 1.2
  EXPECT_FALSE(is_valid(Bba{0, -0.1F, 0.6F, 0.5F}));            // negative mass
  EXPECT_FALSE(is_valid(Bba{0, std::nanf(""), 0.5F, 0.5F}));    // NaN
  EXPECT_FALSE(is_valid(Bba{0, 0.5F, 0.5F, 1e-5F}));            // off by 1e-5 > default tol
  EXPECT_TRUE(is_valid(Bba{0, 0.5F, 0.5F, 1e-5F}, 1e-4F));
}

// --- properties over seeded random BBAs -----------------------------------------------------

TEST(DempsterRule, IsCommutative) {
  testing::RandomBba gen(1);
  for (int t = 0; t < kTrials; ++t) {
    const Bba a = gen(), b = gen();
    const Combination ab = dempster(a, b), ba = dempster(b, a);
    // IEEE multiplication and addition commute, and the rule is written symmetrically: exact.
    ASSERT_EQ(ab.m, ba.m) << t;
    ASSERT_EQ(ab.conflict, ba.conflict) << t;
    ASSERT_EQ(conjunctive(a, b).m, conjunctive(b, a).m) << t;
  }
}

TEST(DempsterRule, IsAssociative) {
  testing::RandomBba gen(2, /*with_empty=*/true, /*special=*/0.0);
  for (int t = 0; t < kTrials; ++t) {
    const Bba a = gen(), b = gen(), c = gen();
    const Bba left = dempster(dempster(a, b).m, c).m;
    const Bba right = dempster(a, dempster(b, c).m).m;
    SCOPED_TRACE(t);
    expect_near(left, right, 2e-6F);
  }
}

TEST(ConjunctiveRule, IsAssociative) {
  testing::RandomBba gen(3);
  for (int t = 0; t < kTrials; ++t) {
    const Bba a = gen(), b = gen(), c = gen();
    SCOPED_TRACE(t);
    expect_near(conjunctive(conjunctive(a, b).m, c).m, conjunctive(a, conjunctive(b, c).m).m, 2e-6F);
  }
}

TEST(DempsterRule, VacuousIsNeutral) {
  testing::RandomBba gen(4, /*with_empty=*/false);
  for (int t = 0; t < kTrials; ++t) {
    const Bba a = gen();
    const Combination c = dempster(a, kVacuous);
    SCOPED_TRACE(t);
    expect_near(c.m, a);
    EXPECT_EQ(c.conflict, 0.0F);
    EXPECT_EQ(conjunctive(kVacuous, a).m, a);  // exact: every product is by 0 or 1
  }
}

TEST(DempsterRule, ResultIsValidAndNormal) {
  testing::RandomBba gen(5);
  for (int t = 0; t < kTrials; ++t) {
    const Bba a = gen(), b = gen();
    const Combination c = dempster(a, b);
    ASSERT_TRUE(is_valid(c.m, kTol)) << t;
    ASSERT_EQ(c.m.empty, 0.0F) << t;
    ASSERT_GE(c.conflict, 0.0F) << t;
    ASSERT_LE(c.conflict, 1.0F) << t;
    for (float v : {c.m.free, c.m.occ, c.m.omega}) {
      ASSERT_GE(v, 0.0F) << t;
      ASSERT_LE(v, 1.0F) << t;
    }
  }
}

TEST(ConjunctiveRule, ResultIsValidAndConflictIsEmptyMass) {
  testing::RandomBba gen(6);
  for (int t = 0; t < kTrials; ++t) {
    const Bba a = gen(), b = gen();
    const Combination c = conjunctive(a, b);
    ASSERT_TRUE(is_valid(c.m, kTol)) << t;
    ASSERT_EQ(c.conflict, c.m.empty) << t;
    ASSERT_NEAR(c.conflict, 1.0F - (c.m.free + c.m.occ + c.m.omega), kTol) << t;
    // Dempster is this, normalised.
    const Combination d = dempster(a, b);
    if (c.conflict < 0.999F) {
      ASSERT_NEAR(d.m.free * (1.0F - c.conflict), c.m.free, kTol) << t;
      ASSERT_NEAR(d.m.occ * (1.0F - c.conflict), c.m.occ, kTol) << t;
    }
  }
}

TEST(Discount, AlphaOneIsIdentityAlphaZeroIsVacuous) {
  testing::RandomBba gen(7);
  for (int t = 0; t < kTrials; ++t) {
    const Bba a = gen();
    SCOPED_TRACE(t);
    expect_near(discount(a, 1.0F), a);
    EXPECT_EQ(discount(a, 0.0F), kVacuous);
  }
}

TEST(Discount, MovesMassToIgnoranceOnly) {
  testing::RandomBba gen(8);
  std::mt19937 rng(8);
  std::uniform_real_distribution<float> alpha(0.0F, 1.0F);
  for (int t = 0; t < kTrials; ++t) {
    const Bba a = gen();
    const float al = alpha(rng);
    const Bba d = discount(a, al);
    ASSERT_TRUE(is_valid(d, kTol)) << t;
    ASSERT_GE(d.omega, a.omega - kTol) << t;
    ASSERT_NEAR(d.free, al * a.free, kTol) << t;
    ASSERT_NEAR(d.occ, al * a.occ, kTol) << t;
  }
}

TEST(Pignistic, IsAProbability) {
  testing::RandomBba gen(9);
  for (int t = 0; t < kTrials; ++t) {
    const Bba a = gen();
    const float pf = pignistic_free(a), po = pignistic_occ(a);
    ASSERT_NEAR(pf + po, 1.0F, kTol) << t;
    // bel ≤ BetP ≤ pl, on the normalised BBA.
    const float normal = 1.0F - a.empty;
    ASSERT_GE(pf, belief_free(a) / normal - kTol) << t;
    ASSERT_LE(pf, plausibility_free(a) / normal + kTol) << t;
    ASSERT_GE(po, belief_occ(a) / normal - kTol) << t;
    ASSERT_LE(po, plausibility_occ(a) / normal + kTol) << t;
  }
}

TEST(YagerEntropy, BoundedByLn2AndSpecificityByHalfAndOne) {
  testing::RandomBba gen(10, /*with_empty=*/false);
  for (int t = 0; t < kTrials; ++t) {
    const Bba a = gen();
    const float e = entropy(a), s = specificity(a);
    ASSERT_GE(e, 0.0F) << t;
    ASSERT_LE(e, std::numbers::ln2_v<float> + kTol) << t;
    ASSERT_GE(s, 0.5F - kTol) << t;
    ASSERT_LE(s, 1.0F + kTol) << t;
    ASSERT_NEAR(s, 1.0F - 0.5F * a.omega, kTol) << t;
  }
}

}  // namespace
}  // namespace evigrid
