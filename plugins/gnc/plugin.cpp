// The gnc plugin library: the logic is in gnc.cpp so that tests can compile it directly.
#include "plugins/gnc/gnc.hpp"

RAVE_PLUGIN_LIBRARY(rave::sdk::describe_rejector<rave::plugins::gnc::Gnc>(
    "gnc", "1.0.0", "Graduated non-convexity (TLS or Geman-McClure), deterministic",
    rave::plugins::gnc::kGncOptions))
