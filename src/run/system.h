/* A model with its excitation appended, as one SDE for the stepper:
 * state rows [model states | excitation filter states]. */
#ifndef PG_SYSTEM_H
#define PG_SYSTEM_H

#include "core/srk.h"
#include "excite/excitation.h"
#include "models/model.h"

typedef struct pg_system {
    const pg_model *model;
    const pg_excitation *ex;
    double *acc;      /* [stride] ground acceleration of each lane (per-thread buffer) */
    double *scratch;  /* [model->scratch_rows * stride] for the model */
} pg_system;

int pg_system_n_state(const pg_model *m, const pg_excitation *ex);

/* Fill sde so that its drift evaluates sys (which must outlive it). */
void pg_system_sde(const pg_system *sys, pg_sde *sde);

#endif
