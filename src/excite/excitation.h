/* Ground motion as filter states appended to a model's state vector.
 *
 * Kanai-Tajimi: the bedrock white noise n(t), <n(t) n(t')> = 2 pi S0 delta(t - t')
 * (S0 the two-sided PSD), drives  x_f'' + 2 zeta_g omega_g x_f' + omega_g^2 x_f = -n,
 * and the ground acceleration is a = e(t) (2 zeta_g omega_g x_f' + omega_g^2 x_f),
 * whose PSD is S0 (omega_g^4 + 4 zeta_g^2 omega_g^2 w^2)/((omega_g^2 - w^2)^2
 * + 4 zeta_g^2 omega_g^2 w^2) times e^2 (thesis Eqs. 2.2, 3.2-3.3). */
#ifndef PG_EXCITATION_H
#define PG_EXCITATION_H

#include "excite/envelope.h"

typedef enum { PG_EXCITATION_NONE = 0, PG_EXCITATION_KANAI_TAJIMI } pg_excitation_kind;

typedef struct pg_excitation {
    pg_excitation_kind kind;
    double S0;        /* two-sided PSD of the bedrock noise */
    double omega_g;   /* ground filter frequency */
    double zeta_g;    /* ground filter damping ratio */
    pg_envelope envelope;
} pg_excitation;

/* Filter states this excitation adds (0 or 2) and independent noises it needs. */
int pg_excitation_n_state(const pg_excitation *ex);
int pg_excitation_n_noise(const pg_excitation *ex);

/* Intensity Q of its white noise, <n n'> = Q delta: 2 pi S0. */
double pg_excitation_noise_intensity(const pg_excitation *ex);

/* State row (within the excitation's states) and gain of its noise. */
int pg_excitation_noise_row(const pg_excitation *ex);
double pg_excitation_noise_gain(const pg_excitation *ex);

/* Restate an excitation given in physical time for tau = omega t, where the model sees
 * the acceleration divided by accel_unit (e.g. L omega^2): the PSD of a(tau/omega)/u is
 * omega S(omega w)/u^2, so S0 -> S0 omega / u^2, omega_g -> omega_g/omega. */
void pg_excitation_rescale(pg_excitation *ex, double omega, double accel_unit);

/* acc[l] = e(t) * a(filter state of lane l); xe points at the first filter row. */
void pg_excitation_acceleration(const pg_excitation *ex, double t, const double *xe,
                                double *acc, int lanes, int stride);

/* Filter drift (without the noise, which the stepper adds). */
void pg_excitation_drift(const pg_excitation *ex, const double *xe, double *dxe, int lanes,
                         int stride);

#endif
