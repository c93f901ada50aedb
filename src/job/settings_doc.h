/* `pagoda settings` and docs/settings.md, generated from the schema tables. */
#ifndef PG_SETTINGS_DOC_H
#define PG_SETTINGS_DOC_H

#include <stdio.h>

#include "core/error.h"

/* Every component (name NULL) or one model, excitation, envelope or section by name. */
int pg_settings_print(FILE *out, const char *name, pg_error *err);
int pg_settings_markdown(FILE *out, pg_error *err);

#endif
