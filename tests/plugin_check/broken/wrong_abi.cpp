// Broken on purpose: claims plugin ABI major RAVE_ABI_VERSION_MAJOR + 1. The loader must refuse
// it naming both versions; plugin-check must fail `abi-version` and stop.
#include "rave/plugin.h"

namespace {
const rave_library kLibrary = {
    {RAVE_ABI_VERSION_MAJOR + 1, 0, 0}, sizeof(rave_library), 0, nullptr};
}

extern "C" RAVE_PLUGIN_EXPORT const rave_library* rave_plugin_entry(void) { return &kLibrary; }
