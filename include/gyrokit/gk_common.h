/**
 * @file gk_common.h
 * @brief gyrokit common definitions: the real type, status codes, version.
 *
 * gyrokit is a fixed-allocation C99 library for gyroscope firmware. Every public
 * function returns a ::gk_status; 0 (GK_OK) means success, negative values are
 * errors, positive values are warnings whose outputs are valid but flagged.
 *
 * The real type ::gk_real is double unless the library is built with
 * GK_REAL_FLOAT defined (make GK_REAL=float), in which case it is float.
 * Headers and library must agree: link the float library only with code
 * compiled with -DGK_REAL_FLOAT.
 */
#ifndef GYROKIT_GK_COMMON_H
#define GYROKIT_GK_COMMON_H

#ifdef __cplusplus
extern "C" {
#endif

#define GK_VERSION_MAJOR 0        /**< major version of the headers */
#define GK_VERSION_MINOR 1        /**< minor version of the headers */
#define GK_VERSION_PATCH 0        /**< patch version of the headers */
#define GK_VERSION_STRING "0.1.0" /**< version of the headers as a string (gk_version()) */

#ifdef GK_REAL_FLOAT
/** The library's real type: float (built with GK_REAL_FLOAT) or double. */
typedef float gk_real;
/** Literal of type gk_real: GK_R(1.5) is 1.5f in the float build. */
#define GK_R(x) (x##f)
#define GK_REAL_IS_FLOAT 1             /**< 1 in the float build, 0 in the double build */
#define GK_REAL_EPSILON 1.19209290e-7f /**< machine epsilon of gk_real */
#define GK_REAL_MAX 3.40282347e+38f    /**< largest finite gk_real */
#define GK_REAL_NAME "float"           /**< name of gk_real (gk_real_name()) */
#else
/** The library's real type: float (built with GK_REAL_FLOAT) or double. */
typedef double gk_real;
/** Literal of type gk_real: GK_R(1.5) is 1.5f in the float build. */
#define GK_R(x) (x)
#define GK_REAL_IS_FLOAT 0                     /**< 1 in the float build, 0 in the double build */
#define GK_REAL_EPSILON 2.2204460492503131e-16 /**< machine epsilon of gk_real */
#define GK_REAL_MAX 1.7976931348623157e+308    /**< largest finite gk_real */
#define GK_REAL_NAME "double"                  /**< name of gk_real (gk_real_name()) */
#endif

/** Status codes. 0 is success, negative is an error, positive a warning.
 *
 *  One contract in every module:
 *  - GK_E_NULL: a required pointer is NULL.
 *  - GK_E_ALIAS: an input or output overlaps storage it must not (e.g. a config inside the
 *    instance being initialised, an output array overlapping the instance).
 *  - GK_E_CONFIG: only from an init call (or a configuration query): the configuration was
 *    rejected (any field NaN/Inf, out of range or inconsistent). The instance is unchanged.
 *  - GK_E_NOT_INIT: the instance was never initialised, or its fields no longer pass the
 *    checks init made (corruption).
 *  - GK_E_INVALID: a run-time real argument (or sample) is NaN or Inf.
 *  - GK_E_RANGE: a run-time argument is finite but outside its documented range, or an
 *    integer/enum argument is not one of its documented values.
 *  Errors leave the instance as it was (a documented partial consumption aside). */
typedef enum gk_status {
    GK_OK = 0,
    /* warnings: outputs written, but the caller should look at them */
    GK_W_DEAD_ZONE = 1,   /**< estimate inside a sensitivity dead zone */
    GK_W_SATURATED = 2,   /**< an output was clamped to its range */
    GK_W_NOT_SETTLED = 3, /**< a filter has not yet settled after init/reset */
    /* errors: outputs not written (or set to NaN where documented) */
    GK_E_NULL = -1,        /**< a required pointer argument is NULL */
    GK_E_INVALID = -2,     /**< a run-time argument is NaN or Inf */
    GK_E_RANGE = -3,       /**< a run-time argument is outside its valid range or set */
    GK_E_CONFIG = -4,      /**< init: the configuration is impossible or inconsistent */
    GK_E_NOT_INIT = -5,    /**< the instance was not initialised (or was corrupted) */
    GK_E_NUMERIC = -6,     /**< numerical failure (no convergence, loss of accuracy) */
    GK_E_OVERFLOW = -7,    /**< the exact result overflows the real type */
    GK_E_NO_SOLUTION = -8, /**< the measurements are explained by no admissible input */
    GK_E_CRITICAL = -9,    /**< beyond a critical point of the model */
    GK_E_DLC = -10,        /**< a frame has the wrong data length */
    GK_E_CRC = -11,        /**< a frame's CRC does not match */
    GK_E_COUNTER = -12,    /**< a frame's alive counter is out of sequence */
    GK_E_ID = -13,         /**< a frame has an unexpected identifier */
    GK_E_BUFFER = -14,     /**< an output buffer is too small */
    GK_E_ALIAS = -15       /**< an argument overlaps storage it must not overlap */
} gk_status;

/** Human-readable, static, never-NULL description of a status code. */
const char *gk_status_str(gk_status status);

/** Version string of the library as built ("0.1.0"). */
const char *gk_version(void);

/** Name of the real type the library was built with: "float" or "double". */
const char *gk_real_name(void);

/** sizeof(gk_real) of the library as built; lets bindings check the match. */
int gk_real_size(void);

#ifdef __cplusplus
}
#endif

#endif /* GYROKIT_GK_COMMON_H */
