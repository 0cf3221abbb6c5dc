#include <gtest/gtest.h>

#include "math/transform.h"

using namespace lucerna;

TEST(Math, InverseTimesMatrixIsIdentity) {
    Mat4f m = translate({1, 2, 3}) * rotate(37, {1, 2, 0.5f}) * scale({2, 3, 0.5f});
    bool ok = false;
    Mat4f p = m * inverse(m, &ok);
    ASSERT_TRUE(ok);
    for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j) EXPECT_NEAR(p(i, j), i == j ? 1.0f : 0.0f, 1e-5f);
}

TEST(Math, SingularInverseReportsFailure) {
    bool ok = true;
    inverse(scale({1, 0, 1}), &ok);
    EXPECT_FALSE(ok);
}

TEST(Math, LookAtMapsTargetOntoNegativeZ) {
    Mat4f v = lookAt({1, 2, 3}, {1, 2, -7}, {0, 1, 0});
    Vec3f t = v.point({1, 2, -7});
    EXPECT_NEAR(t.x, 0, 1e-6f);
    EXPECT_NEAR(t.y, 0, 1e-6f);
    EXPECT_NEAR(t.z, -10, 1e-5f);
}

TEST(Math, PerspectiveMapsNearAndFarToMinusOneAndOne) {
    Mat4f p = perspective(60, 1.5f, 0.5f, 50.0f);
    Vec4f n = p * Vec4f(0, 0, -0.5f, 1), f = p * Vec4f(0, 0, -50.0f, 1);
    EXPECT_NEAR(n.z / n.w, -1.0f, 1e-6f);
    EXPECT_NEAR(f.z / f.w, 1.0f, 1e-5f);
}

TEST(Math, NormalMatrixKeepsNormalsPerpendicularUnderNonUniformScale) {
    Mat4f m = scale({4, 1, 1}) * rotate(30, {0, 0, 1});
    Vec3f tangent = normalize(Vec3f{1, -1, 0}), normal = normalize(Vec3f{1, 1, 0});
    Vec3f t2 = m.vector(tangent), n2 = normalMatrix(m).vector(normal);
    EXPECT_NEAR(dot(t2, n2), 0.0f, 1e-5f);
}

TEST(Math, NormalizeOfZeroIsZeroNotNaN) {
    Vec3f n = normalize(Vec3f{0, 0, 0});
    EXPECT_EQ(n, Vec3f(0, 0, 0));
}
