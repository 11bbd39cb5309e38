// The mlesac plugin library: the logic is in mlesac.cpp so that tests can compile it directly.
#include "plugins/mlesac/mlesac.hpp"

RAVE_PLUGIN_LIBRARY(rave::sdk::describe_rejector<rave::plugins::mlesac::Mlesac>(
    "mlesac", "1.0.0", "MLESAC: mixture-likelihood scoring with EM inlier fraction",
    rave::plugins::mlesac::kMlesacOptions))
