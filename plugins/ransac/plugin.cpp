// The ransac plugin library: the logic is in ransac.cpp so that tests can compile it directly.
#include "plugins/ransac/ransac.hpp"

RAVE_PLUGIN_LIBRARY(rave::sdk::describe_rejector<rave::plugins::ransac::Ransac>(
    "ransac", "1.0.0", "RANSAC / MSAC with adaptive stopping, LO and a prior rescue",
    rave::plugins::ransac::kRansacOptions))
