/* Deterministic time-modulating envelopes of non-stationary ground motion. */
#ifndef PG_ENVELOPE_H
#define PG_ENVELOPE_H

typedef enum { PG_ENVELOPE_NONE = 0, PG_ENVELOPE_SHINOZUKA_SATO } pg_envelope_kind;

typedef struct pg_envelope {
    pg_envelope_kind kind;
    double beta1, beta2; /* rates, in the integration time unit; 0 < beta1 < beta2 */
    double e0;           /* normalisation making max e = 1 */
    double t_max;        /* where the maximum is */
} pg_envelope;

/* Shinozuka-Sato e(t) = e0 (exp(-beta1 t) - exp(-beta2 t)) (thesis Eq. 2.4),
 * with t_max = ln(beta2/beta1)/(beta2 - beta1) (Eq. 2.5) and e0 = 1/e_raw(t_max). */
void pg_envelope_shinozuka_sato(pg_envelope *env, double beta1, double beta2);
void pg_envelope_none(pg_envelope *env);

/* Rescale the envelope's time: rates in 1/s become rates per unit tau = omega t. */
void pg_envelope_rescale_time(pg_envelope *env, double omega);

double pg_envelope_value(const pg_envelope *env, double t);

#endif
