/*
 * rave/version.h - the version of the plugin ABI.
 *
 * This header is part of the stable C ABI between the rave host and plugin libraries. It is plain
 * C11 and compiles as C and as C++.
 *
 * When the numbers change
 * -----------------------
 *  - MAJOR is bumped when a change breaks an existing plugin or host: a field removed, reordered
 *    or retyped, a function's meaning changed, an enum value reused. The host refuses a library
 *    built against another major, with a message naming the library and both versions.
 *  - MINOR is bumped when something is added that old plugins and hosts can ignore: a field
 *    appended to a size-prefixed struct, a new enum value, a new plugin kind. The host accepts a
 *    library of any minor: it reads `struct_size` before reading an appended field, and so must
 *    a plugin.
 *  - PATCH is bumped for clarifications of the contract that change no layout or meaning.
 */
#ifndef RAVE_VERSION_H
#define RAVE_VERSION_H

#include <stdint.h>

#define RAVE_ABI_VERSION_MAJOR 1
#define RAVE_ABI_VERSION_MINOR 1
#define RAVE_ABI_VERSION_PATCH 0

#ifdef __cplusplus
extern "C" {
#endif

/* A semantic version. Never grows: it is the first thing the host reads from a library. */
typedef struct rave_version {
  uint32_t major;
  uint32_t minor;
  uint32_t patch;
} rave_version;

#ifdef __cplusplus
}
#endif

#endif /* RAVE_VERSION_H */
