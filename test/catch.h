#pragma once

// glog and Catch2 both define CHECK. Every test includes this header before
// any project header: glog and the Ceres headers (whose templates use glog's
// CHECK) come first, their include guards keep them from coming back, glog's
// CHECK is removed, and CHECK in a test is Catch's.
// GCC 12 at -O1 with the sanitizers (scripts/sanitize.sh) finds a
// "may be used uninitialized" in libstdc++'s <regex>, which Catch2 uses: a
// known false positive, silenced for these third-party headers only.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <ceres/ceres.h>
#include <glog/logging.h>
#undef CHECK
#include <catch2/catch.hpp>
#pragma GCC diagnostic pop
