// The none plugin library: the logic is in none.cpp so that tests can compile it directly.
#include "plugins/none/none.hpp"

RAVE_PLUGIN_LIBRARY(rave::sdk::describe_rejector<rave::plugins::none::NoRejection>(
    "none", "1.0.0", "Keeps every detection; least squares on all"))
