// Registered in place of test_ga_pagmo when pagmo was not found at configure
// time, so the missing comparison shows up as a skip instead of vanishing.
#include <gtest/gtest.h>

// Reports that the GA-versus-pagmo comparison did not run.
TEST(GaVersusPagmoSga, SkippedPagmoNotFound) {
  GTEST_SKIP() << "pagmo (libpagmo-dev) not found at configure time; the GA-versus-pagmo sga comparison "
                  "did not run. Install it (deploy/install-deps.sh) and re-run cmake.";
}
