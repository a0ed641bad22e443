#pragma once

// glog and Catch2 both define CHECK. Every test includes this header before
// any project header: glog and the Ceres headers (whose templates use glog's
// CHECK) come first, their include guards keep them from coming back, glog's
// CHECK is removed, and CHECK in a test is Catch's.
#include <ceres/ceres.h>
#include <glog/logging.h>
#undef CHECK
#include <catch2/catch.hpp>
