// Broken on purpose: exports its table under another name, so the library has no
// rave_plugin_entry. The loader must refuse it; plugin-check must fail `entry-symbol`.
#include "rave/plugin.h"

namespace {
const rave_library kLibrary = {
    {RAVE_ABI_VERSION_MAJOR, RAVE_ABI_VERSION_MINOR, RAVE_ABI_VERSION_PATCH},
    sizeof(rave_library),
    0,
    nullptr};
}

extern "C" RAVE_PLUGIN_EXPORT const rave_library* rave_plugin_entry_v2(void) { return &kLibrary; }
