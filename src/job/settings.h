/* Typed, range-checked access to libconfig settings, with messages that name the file,
 * line and dotted path of the offending setting ("job.cfg:12: job.dt: must be > 0"). */
#ifndef PG_SETTINGS_H
#define PG_SETTINGS_H

#include <stdint.h>
#include <libconfig.h>

#include "core/error.h"

typedef struct pg_cfg {
    config_t cfg;
    const char *file;
} pg_cfg;

/* "file:line: path" for a setting from the file, "--set path" for one from the command
 * line, "file: path" for a missing setting (parent given). */
void pg_setting_where(const pg_cfg *c, const config_setting_t *s, char *buf, size_t n);
int pg_setting_fail(const pg_cfg *c, const config_setting_t *s, pg_error *err, const char *fmt, ...)
    __attribute__((format(printf, 4, 5)));
int pg_setting_missing(const pg_cfg *c, const config_setting_t *group, const char *key, pg_error *err);

/* Every member of group must be in allowed (NULL-terminated). */
int pg_settings_only(const pg_cfg *c, const config_setting_t *group, const char *const *allowed,
                     pg_error *err);

/* Numbers: ints accepted where a float is wanted. *out keeps fallback when the key is
 * absent and not required. Bounds: lo < v (lo_open) or lo <= v; NAN disables. */
int pg_get_double(const pg_cfg *c, const config_setting_t *g, const char *key, int required,
                  double lo, int lo_open, double hi, double *out, pg_error *err);
int pg_get_long(const pg_cfg *c, const config_setting_t *g, const char *key, int required,
                long lo, long hi, long *out, pg_error *err);
int pg_get_bool(const pg_cfg *c, const config_setting_t *g, const char *key, int *out, pg_error *err);
/* One of choices (NULL-terminated), copied into out. */
int pg_get_choice(const pg_cfg *c, const config_setting_t *g, const char *key, int required,
                  const char *const *choices, char *out, size_t n, pg_error *err);
int pg_get_string(const pg_cfg *c, const config_setting_t *g, const char *key, int required,
                  char *out, size_t n, pg_error *err);
/* A numeric array (or a single number) of at most max values. */
int pg_get_numbers(const pg_cfg *c, const config_setting_t *s, double *v, int max, int *n,
                   pg_error *err);

/* Apply "path=value" to the configuration (value in libconfig syntax). */
int pg_settings_override(pg_cfg *c, const char *assignment, pg_error *err);

/* The whole configuration as text. Caller frees. */
char *pg_settings_text(const pg_cfg *c, pg_error *err);

#endif
