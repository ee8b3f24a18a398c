#include "sampling.h"

#include <gtest/gtest.h>

TEST(Sampling, CosineHemisphereIsUnit) {
  const pv::vec3 w = pv::sample_cosine_hemisphere({0.3f, 0.7f});
  EXPECT_NEAR(glm::length(w), 1.0f, 1e-6f);
}
