/* Compiled as C11: the ABI headers must be plain C, and C must see the same layout as C++. */
#include <stddef.h>

#include "rave/plugin.h"

size_t rave_c_sizeof_detections(void) { return sizeof(rave_detections); }
size_t rave_c_sizeof_rejector_input(void) { return sizeof(rave_rejector_input); }
size_t rave_c_offsetof_rejector_input_seed(void) { return offsetof(rave_rejector_input, seed); }
size_t rave_c_sizeof_solver_output(void) { return sizeof(rave_solver_output); }
size_t rave_c_sizeof_descriptor(void) { return sizeof(rave_plugin_descriptor); }
size_t rave_c_offsetof_descriptor_create(void) { return offsetof(rave_plugin_descriptor, create); }
size_t rave_c_sizeof_instance(void) { return sizeof(rave_plugin_instance); }
size_t rave_c_sizeof_library(void) { return sizeof(rave_library); }
size_t rave_c_sizeof_config_entry(void) { return sizeof(rave_config_entry); }
