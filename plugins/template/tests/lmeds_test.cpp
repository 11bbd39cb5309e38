// The plugin's tests. RAVE_CONFORMANCE_TESTS runs rave's conformance suite (the checks of
// `rave plugin-check`) over the built library, one gtest per check: LmedsConformance.load, ...,
// LmedsConformance.lmeds_accuracy. Add your estimator's own tests beside it.
#include "rave/conformance/gtest.hpp"

RAVE_CONFORMANCE_TESTS(LmedsConformance, LMEDS_LIBRARY);
