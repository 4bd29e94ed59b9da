#include <gtest/gtest.h>
#include "forces/resistances.hpp"
TEST(Resistances, Placeholder) { EXPECT_TRUE(true); }
