// The library's one exported symbol, rave_plugin_entry, listing its plugins (here one).
// The id ("lmeds") is what a config's [rejector] plugin = "..." names; it must be unique among
// every plugin the host loads, so rename it when you copy this folder.
#include "lmeds.hpp"

RAVE_PLUGIN_LIBRARY(rave::sdk::describe_rejector<rave_template::Lmeds>(
    "lmeds", "1.0.0", "Least median of squares (Rousseeuw 1984) with the 2.5 s inlier rule",
    rave_template::kLmedsOptions))
