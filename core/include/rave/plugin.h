/*
 * rave/plugin.h - the C ABI between the rave host and its plugin libraries.
 *
 * Read this first if you write a plugin. It is the whole contract: a library that follows it
 * works with any rave host of the same ABI major, whatever compiler or standard library either
 * was built with. (C++ authors normally use the header-only SDK in rave/sdk/, which implements
 * this contract for them; the SDK is a convenience, this header is the law.)
 *
 * The shape of it
 * ---------------
 * A plugin library is a shared object that exports exactly one symbol, `rave_plugin_entry`
 * (RAVE_PLUGIN_ENTRY_SYMBOL). The host dlopen()s the library, calls the entry once and reads the
 * `rave_library` table it returns: the ABI version the library was built against, then a list of
 * plugin descriptors. One library may provide several plugins (e.g. a family of solvers).
 *
 * Each descriptor names a plugin (`id`, unique across everything the host loads), its kind and a
 * factory. The factory makes an instance: a table of function pointers plus an opaque `self`
 * pointer owned by the plugin, freed by the instance's own `destroy`.
 *
 * There are two kinds of plugin, matching two stages of the estimation pipeline
 * (scan -> gate -> zero-velocity -> REJECT -> SOLVE -> filter):
 *  - an outlier rejector (RAVE_PLUGIN_KIND_OUTLIER_REJECTOR) gets the gated detections and
 *    returns an inlier mask, a first velocity estimate and statistics;
 *  - a solver (RAVE_PLUGIN_KIND_SOLVER) gets the detections with an inlier mask or weights and an
 *    initial velocity, and returns the velocity, its covariance and statistics.
 *
 * The measurement model
 * ---------------------
 * A static detection at position p (radar frame, metres) seen by a radar moving with velocity v
 * (radar frame, m/s) has Doppler velocity (range rate, positive when the target recedes)
 *
 *     doppler = -(p / |p|) . v
 *
 * so the residual of a detection under a hypothesis v is `doppler + (p/|p|) . v`. For a 2-D
 * problem (`dimensions == 2`) only (vx, vy) is observable: z is ignored, the plugin reports
 * vz = 0 and NaN in every covariance entry that involves z.
 *
 * Rules that hold everywhere
 * --------------------------
 *  - Status: every function that can fail returns rave_status, 0 (RAVE_STATUS_OK) on success.
 *    No C++ exception, longjmp or signal may cross this boundary. After a failure the instance's
 *    `last_error` gives a human-readable message.
 *  - Enums cross as fixed-width integers (the typedefs below), never as C enum types, whose size
 *    is implementation-defined.
 *  - Size-prefixed structs: a struct that may grow starts with `uint32_t struct_size`, set by
 *    whoever allocates it to sizeof() as *they* compiled it. Fields are only ever appended. The
 *    reader of a struct must check that `struct_size` covers a field before touching it
 *    (RAVE_STRUCT_HAS_FIELD); the writer of an output struct must not write past `struct_size`.
 *  - Ownership: the host owns every input (borrowed for the duration of one call; copy what you
 *    need to keep) and every output buffer (given with its capacity). The plugin owns its
 *    descriptors and strings (static, valid until the library is unloaded) and its instances
 *    (valid until `destroy`).
 *  - Threading: `rave_plugin_entry` and every `create` may be called from several threads at
 *    once. The functions of one instance must not be called concurrently (the host uses one
 *    instance per thread), but distinct instances must be fully independent: no mutable global
 *    state, no unsynchronised static caches.
 *  - Determinism: a plugin that draws random numbers takes them only from the `seed` it is given
 *    per call, so that the same input and seed give the same bits on every run and thread.
 *
 * ABI 1.1: linear models, per-row noise scales, several hypotheses
 * -----------------------------------------------------------------
 * Three additions, all appended to size-prefixed structs, so every 1.0 plugin keeps working for
 * the problems it serves today. A descriptor announces which of them it understands in
 * `capabilities` (a 1.0 descriptor's struct_size does not cover the field: it reads as 0).
 *  - RAVE_CAPABILITY_LINEAR_MODEL: the plugin reads `rave_linear_model` rows instead of the
 *    Doppler model of the detections. The model has n unknowns x (1..6) and one row per
 *    detection, residual r_i = b_i + a_i . x. A single radar is the special case n = dimensions,
 *    a_i = p_i / |p_i|, b_i = doppler_i; a rig of radars on one vehicle solving for the body's
 *    motion (vx, vy, wz) or (v, w) gives each row the lever-arm terms of its radar's mounting.
 *    The detections are still passed (same count) so that SNR weighting keeps working. The host
 *    never hands a model to a plugin without this capability (it refuses with a message naming
 *    the plugin, its ABI version and the capability). Results are then in `solution` (n values)
 *    and `solution_covariance` (n x n); the 1.0 velocity fields are unspecified.
 *  - RAVE_CAPABILITY_ROW_SCALE: the plugin uses `row_scale`, one noise scale s_i > 0 per row
 *    [m/s], e.g. s_i^2 = sigma_d^2 + v^T J_i Sigma_theta J_i^T v (Doppler noise plus the effect
 *    of angular noise at the current speed): thresholds and weights in units of s_i. A plugin
 *    without it ignores the field; the host refuses a config that needs it for such a plugin.
 *  - RAVE_CAPABILITY_HYPOTHESES: a rejector may return up to `hypothesis_capacity` distinct
 *    modes of the consensus (e.g. the static scene and a coherent mover), best first, each with
 *    its solution, covariance, inlier count, score and log-likelihood, and optionally its own
 *    inlier mask, so that a later stage can choose among them with a motion model. The 1.0
 *    fields (velocity, inlier_mask, stats) always describe the best mode.
 *
 * What the host checks of an answer
 * ---------------------------------
 * The host does not trust a plugin. An answer with RAVE_STATUS_OK must satisfy the following,
 * or the host's pipeline makes the scan `failed` (naming the plugin) and `rave plugin-check`
 * fails the check; both apply this one rule (rave/plugins/validate.hpp):
 *  - velocity: the observable components (vx, vy, and vz in 3-D) finite; vz exactly 0 in 2-D;
 *  - rejector: every one of the `count` mask flags written, each 0 or 1, nothing written past
 *    mask_capacity, and stats.inliers equal to the number of 1 flags;
 *  - hypotheses (1.1): hypothesis_count <= hypothesis_capacity; each written hypothesis finite
 *    in its observable solution, inliers <= count, covariance as for a solver (or all NaN), and
 *    hypothesis 0 equal to the 1.0 fields (velocity or solution, stats.inliers); a written mask
 *    as the inlier mask;
 *  - solver covariance: the observable block (3x3 in 3-D, the top-left 2x2 in 2-D) is either
 *    entirely NaN, meaning unknown (no redundancy to estimate the noise from, e.g. as many
 *    inliers as unknowns), or finite, symmetric and positive semi-definite, both to 1e-9 of its
 *    largest entry; in 2-D every entry of the z row and column is NaN.
 */
#ifndef RAVE_PLUGIN_H
#define RAVE_PLUGIN_H

#include <stddef.h>
#include <stdint.h>

#include "rave/version.h"

#ifdef __cplusplus
extern "C" {
#endif

/* The one symbol a plugin library exports (see rave_plugin_entry_fn). */
#define RAVE_PLUGIN_ENTRY_SYMBOL "rave_plugin_entry"

/* True when a size-prefixed struct pointed to by PTR, of type TYPE, is large enough to contain
 * FIELD. Use it before reading an appended field of a struct that the other side allocated. */
#define RAVE_STRUCT_HAS_FIELD(PTR, TYPE, FIELD) \
  ((PTR)->struct_size >= offsetof(TYPE, FIELD) + sizeof(((TYPE*)0)->FIELD))

/* ---------------------------------------------------------------------------------------------
 * Status codes
 * ------------------------------------------------------------------------------------------- */
typedef int32_t rave_status;
#define RAVE_STATUS_OK 0
/* An argument violates this contract (NULL where a pointer is required, dimensions not 2 or 3,
 * a struct_size too small, a capacity smaller than the detection count). A host bug. */
#define RAVE_STATUS_INVALID_ARGUMENT 1
/* A configuration entry is unknown, has the wrong type or is out of range. */
#define RAVE_STATUS_INVALID_CONFIG 2
/* Fewer (inlier) detections than the plugin needs for this dimensionality. */
#define RAVE_STATUS_TOO_FEW_DETECTIONS 3
/* The detection directions do not span the velocity space (all collinear in 2-D, coplanar in
 * 3-D, or a normal matrix too badly conditioned to trust). */
#define RAVE_STATUS_DEGENERATE 4
/* Input data the plugin cannot use: NaN or infinite values, a detection at the origin. */
#define RAVE_STATUS_INVALID_DATA 5
/* An iterative method failed to produce a usable answer. */
#define RAVE_STATUS_NOT_CONVERGED 6
/* Anything else, including a C++ exception caught at the boundary. */
#define RAVE_STATUS_INTERNAL_ERROR 7

/* ---------------------------------------------------------------------------------------------
 * Enumerations (all cross as fixed-width integers)
 * ------------------------------------------------------------------------------------------- */
typedef uint32_t rave_plugin_kind;
#define RAVE_PLUGIN_KIND_OUTLIER_REJECTOR 1u
#define RAVE_PLUGIN_KIND_SOLVER 2u

/* Why an estimator stopped. Reported in statistics; informative only, never a failure by
 * itself (failures are reported through rave_status). */
typedef uint32_t rave_termination;
#define RAVE_TERMINATION_UNKNOWN 0u
#define RAVE_TERMINATION_CLOSED_FORM 1u /* solved directly, no iteration */
#define RAVE_TERMINATION_CONVERGED 2u   /* a tolerance on cost, gradient or step was met */
/* sampling: enough hypotheses for the confidence */
#define RAVE_TERMINATION_CONFIDENCE_REACHED 3u
#define RAVE_TERMINATION_MAX_ITERATIONS 4u /* the iteration cap was hit */
#define RAVE_TERMINATION_NO_PROGRESS 5u    /* e.g. the line search could not decrease the cost */
#define RAVE_TERMINATION_ALL_INLIERS 6u    /* a rejector that keeps every detection */

/* What a descriptor understands beyond ABI 1.0 (bit flags; see "ABI 1.1" above). */
typedef uint32_t rave_capabilities;
#define RAVE_CAPABILITY_LINEAR_MODEL 1u /* reads rave_linear_model rows (ABI 1.1) */
#define RAVE_CAPABILITY_ROW_SCALE 2u    /* uses the per-row noise scale row_scale (ABI 1.1) */
#define RAVE_CAPABILITY_HYPOTHESES 4u   /* a rejector that may write several hypotheses (1.1) */

typedef uint32_t rave_value_type;
#define RAVE_VALUE_BOOL 1u
#define RAVE_VALUE_INT 2u
#define RAVE_VALUE_DOUBLE 3u
#define RAVE_VALUE_STRING 4u

/* ---------------------------------------------------------------------------------------------
 * Configuration: typed key/value pairs
 *
 * The host turns the plugin's table of the TOML config (e.g. `[rejector]` minus the `plugin` key)
 * into entries. The plugin must reject a key it does not know, a wrong type or a value out of
 * range with RAVE_STATUS_INVALID_CONFIG, a message naming the key, what it expected and what it
 * found, and the index of the offending entry (see rave_create_error), so that the host can point
 * the user at the file and line. A key that is absent takes the plugin's default.
 *
 * An integer written in TOML is passed as RAVE_VALUE_INT; a plugin expecting a double should
 * accept an int as well (the SDK does).
 * ------------------------------------------------------------------------------------------- */
typedef struct rave_config_entry {
  uint32_t struct_size;
  rave_value_type type;
  const char* key;          /* NUL-terminated, borrowed */
  int64_t int_value;        /* RAVE_VALUE_INT, or RAVE_VALUE_BOOL as 0 / 1 */
  double double_value;      /* RAVE_VALUE_DOUBLE */
  const char* string_value; /* RAVE_VALUE_STRING: NUL-terminated, borrowed; else NULL */
} rave_config_entry;

typedef struct rave_config {
  uint32_t struct_size;
  uint32_t entry_count;
  const rave_config_entry* entries; /* entry_count entries, borrowed; NULL when entry_count == 0 */
} rave_config;

/* Describes one option a plugin accepts, for `rave plugins --options`, the conformance checker
 * and generated docs. Optional: a descriptor may list none. */
typedef struct rave_option_info {
  uint32_t struct_size;
  rave_value_type type;
  const char* key;           /* static */
  const char* default_value; /* static, as TOML text, e.g. "0.15" or "\"cauchy\"" */
  const char* help;          /* static, one sentence: meaning, unit and allowed range */
} rave_option_info;

/* Where `create` reports why it failed. Host-owned; the plugin writes a NUL-terminated message of
 * at most `message_capacity` bytes (truncating) and, when one config entry is to blame, its index
 * into rave_config.entries (else leaves -1). */
typedef struct rave_create_error {
  uint32_t struct_size;
  uint32_t message_capacity;
  char* message;       /* output, host-owned buffer of message_capacity bytes */
  int32_t entry_index; /* output, -1 when no single entry is to blame */
} rave_create_error;

/* ---------------------------------------------------------------------------------------------
 * Detections: one scan as struct-of-arrays, borrowed for one call
 * ------------------------------------------------------------------------------------------- */
typedef struct rave_detections {
  uint32_t struct_size;
  uint32_t count;        /* number of detections; may be 0 */
  const double* x;       /* count positions [m], radar frame, x = boresight */
  const double* y;       /* count values */
  const double* z;       /* count values; all 0 for a 2-D radar */
  const double* doppler; /* count range rates [m/s], positive when receding */
  const double* snr;     /* count signal-to-noise ratios [dB], or NULL when the data has none */
} rave_detections;

/* ---------------------------------------------------------------------------------------------
 * A linear measurement model (ABI 1.1, RAVE_CAPABILITY_LINEAR_MODEL), borrowed for one call
 *
 * n unknowns x and one row per detection: residual r_i = b_i + a_i . x. For a single radar the
 * host does not pass a model (NULL): the detections' Doppler model is meant, exactly as in 1.0.
 * ------------------------------------------------------------------------------------------- */
#define RAVE_MAX_UNKNOWNS 6

typedef struct rave_linear_model {
  uint32_t struct_size;
  uint32_t unknowns;          /* n, 1..RAVE_MAX_UNKNOWNS */
  uint32_t count;             /* rows; equals the detection count of the call */
  const double* rows;         /* count x n, row-major: a_i */
  const double* measurements; /* count values b_i [m/s] */
} rave_linear_model;

/* ---------------------------------------------------------------------------------------------
 * Outlier rejector
 * ------------------------------------------------------------------------------------------- */
typedef struct rave_rejector_input {
  uint32_t struct_size;
  uint32_t dimensions;        /* 2 (solve vx, vy) or 3 */
  rave_detections detections; /* borrowed for the call */
  uint32_t has_prior;         /* 1 when prior_velocity (or prior_solution) holds a prediction */
  double prior_velocity[3];   /* the last accepted estimate (warm start), vz = 0 in 2-D */
  uint64_t seed;              /* the only source of randomness for this call */
  /* ABI 1.1 */
  const rave_linear_model* model; /* NULL: the Doppler model of the detections (as in 1.0) */
  const double* row_scale;        /* count noise scales s_i > 0 [m/s], or NULL: none given */
  double prior_solution[RAVE_MAX_UNKNOWNS]; /* with a model and has_prior: the prior's n values */
} rave_rejector_input;

/* One mode of the consensus (ABI 1.1). Host-owned array, written by the plugin. Its layout is
 * fixed and never grows (it is indexed as an array, so its size is part of the contract); a
 * later minor that needs more per mode adds a parallel array instead. */
typedef struct rave_hypothesis {
  uint32_t inliers;                   /* detections consistent with this mode */
  uint32_t reserved;                  /* 0 */
  double solution[RAVE_MAX_UNKNOWNS]; /* the mode's unknowns: the velocity (vz = 0 in 2-D), or
                                         the model's n values */
  double covariance[RAVE_MAX_UNKNOWNS * RAVE_MAX_UNKNOWNS]; /* row-major n x n (n = 3 without a
                                         model, NaN where z is involved in 2-D); all NaN when
                                         unknown */
  double score;          /* in the plugin's own units, as rave_rejector_stats.score */
  double log_likelihood; /* of the detections under this mode, comparable between the modes
                            of one call (differences are log-likelihood ratios); NaN: unknown */
} rave_hypothesis;

typedef struct rave_rejector_output {
  uint32_t struct_size;
  uint32_t mask_capacity; /* input: size of inlier_mask, >= detections.count */
  uint8_t* inlier_mask;   /* output, host-owned: 1 = inlier, 0 = outlier, for each detection */
  double velocity[3];     /* output: first estimate from the inliers (vz = 0 in 2-D) */
  /* ABI 1.1 */
  double solution[RAVE_MAX_UNKNOWNS]; /* output with a model: the best mode's n values */
  uint32_t hypothesis_capacity;       /* input: entries of `hypotheses` (0: the host wants none) */
  uint32_t hypothesis_count;          /* output: modes written, best first; 0 = none written,
                                         the 1.0 fields are then the only mode */
  rave_hypothesis* hypotheses;        /* host-owned, hypothesis_capacity entries, or NULL */
  uint8_t* hypothesis_masks; /* host-owned, hypothesis_capacity x mask_capacity flags (mode k's
                                mask at k * mask_capacity), or NULL: masks not wanted */
} rave_rejector_output;

typedef struct rave_rejector_stats {
  uint32_t struct_size;
  uint32_t iterations;         /* hypotheses or iterations evaluated */
  uint32_t inliers;            /* number of 1s written to the mask */
  uint32_t degenerate_samples; /* minimal samples skipped as degenerate */
  rave_termination termination;
  uint32_t prior_used; /* 1 when the prior changed the result (see issue "prior") */
  double score;        /* the best score, in the plugin's own units (documented) */
} rave_rejector_stats;

/* ---------------------------------------------------------------------------------------------
 * Solver
 * ------------------------------------------------------------------------------------------- */
typedef struct rave_solver_input {
  uint32_t struct_size;
  uint32_t dimensions;        /* 2 or 3 */
  rave_detections detections; /* borrowed for the call */
  const uint8_t* inlier_mask; /* count flags, or NULL = every detection is used */
  const double* weights;      /* count non-negative weights, or NULL = the solver's own (1, or
                                 from SNR when configured so) */
  double initial_velocity[3]; /* starting point for iterative solvers */
  /* ABI 1.1 */
  const rave_linear_model* model; /* NULL: the Doppler model of the detections (as in 1.0) */
  const double* row_scale;        /* count noise scales s_i > 0 [m/s], or NULL: none given */
  double initial_solution[RAVE_MAX_UNKNOWNS]; /* with a model: the starting point's n values */
} rave_solver_input;

typedef struct rave_solver_output {
  uint32_t struct_size;
  double velocity[3];   /* output; vz = 0 in 2-D */
  double covariance[9]; /* output, row-major 3x3 [m^2/s^2]; NaN where z is involved in
                           2-D */
  /* ABI 1.1, written only when the input has a model */
  double solution[RAVE_MAX_UNKNOWNS];                                /* the n values */
  double solution_covariance[RAVE_MAX_UNKNOWNS * RAVE_MAX_UNKNOWNS]; /* row-major n x n */
} rave_solver_output;

typedef struct rave_solver_stats {
  uint32_t struct_size;
  uint32_t iterations;
  rave_termination termination;
  double final_cost; /* the objective at the solution: sum_i w_i rho(r_i) */
} rave_solver_stats;

/* ---------------------------------------------------------------------------------------------
 * Instances and descriptors
 * ------------------------------------------------------------------------------------------- */
typedef struct rave_plugin_instance rave_plugin_instance;

struct rave_plugin_instance {
  uint32_t struct_size;
  void* self; /* the plugin's own state; the host never looks inside */

  /* The message of the last failed call on this instance, NUL-terminated, never NULL ("" when
   * none). Owned by the instance, valid until the next call on it. */
  const char* (*last_error)(const rave_plugin_instance* instance);

  /* Frees the instance and everything it owns. `instance` is invalid afterwards. */
  void (*destroy)(rave_plugin_instance* instance);

  /* RAVE_PLUGIN_KIND_OUTLIER_REJECTOR only (NULL otherwise). Writes mask_capacity >= count flags,
   * the velocity and the stats. On failure the outputs are unspecified. */
  rave_status (*reject)(rave_plugin_instance* instance, const rave_rejector_input* input,
                        rave_rejector_output* output, rave_rejector_stats* stats);

  /* RAVE_PLUGIN_KIND_SOLVER only (NULL otherwise). On failure the outputs are unspecified. */
  rave_status (*solve)(rave_plugin_instance* instance, const rave_solver_input* input,
                       rave_solver_output* output, rave_solver_stats* stats);
};

typedef struct rave_plugin_descriptor {
  uint32_t struct_size;
  rave_plugin_kind kind;
  const char* id;          /* static, unique, [a-z0-9_]+, what configs name, e.g. "ransac" */
  const char* version;     /* static, the plugin's own version, e.g. "1.0.0" */
  const char* description; /* static, one line */
  uint32_t option_count;
  const rave_option_info* options; /* static, option_count entries (may be NULL when 0) */

  /* Makes an instance configured by `config` (borrowed; NULL means all defaults). On success
   * writes *out and returns RAVE_STATUS_OK; on failure writes `error` (which may be NULL) and
   * leaves *out NULL. Thread-safe. */
  rave_status (*create)(const rave_config* config, rave_plugin_instance** out,
                        rave_create_error* error);
  /* ABI 1.1 */
  rave_capabilities capabilities; /* RAVE_CAPABILITY_* bits; 0 for a 1.0 descriptor */
} rave_plugin_descriptor;

typedef struct rave_library {
  rave_version abi_version; /* first, and never moves: RAVE_ABI_VERSION_* at build time */
  uint32_t struct_size;
  uint32_t plugin_count;
  /* static, plugin_count descriptors, at a stride of plugins[0].struct_size (this library's
   * sizeof(rave_plugin_descriptor)): a host of a later minor steps by it, not by its own sizeof,
   * to read a 1.0 library's shorter descriptors. */
  const rave_plugin_descriptor* plugins;
} rave_library;

/* The type of the exported entry. Returns a static table, never NULL; thread-safe. */
typedef const rave_library* (*rave_plugin_entry_fn)(void);

#if defined(_WIN32)
#define RAVE_PLUGIN_EXPORT __declspec(dllexport)
#else
#define RAVE_PLUGIN_EXPORT __attribute__((visibility("default")))
#endif

#ifdef __cplusplus
}
#endif

#endif /* RAVE_PLUGIN_H */
