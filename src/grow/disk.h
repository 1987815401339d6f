/* disk: gas properties of the minimum-mass solar nebula at one heliocentric
 * distance, and the aerodynamics of a particle in it (physics.md §6).
 *
 * MMSN (Hayashi 1981): Sigma = Sigma_1 (r/AU)^-p, T = T_1 (r/AU)^-q with
 * Sigma_1 = 1700 g/cm^2, p = 1.5, T_1 = 280 K, q = 0.5 (config keys);
 * c_s^2 = k_B T / (mu m_p), Omega = sqrt(G M_sun / r^3), H = c_s / Omega,
 * rho_g = Sigma / (sqrt(2 pi) H) (midplane), v_th = sqrt(8/pi) c_s,
 * lambda = mu m_p / (rho_g sigma_mol), nu_m = v_th lambda / 2 (the paper's
 * c_g lambda / 2, Cuzzi et al. 1993).
 * Epstein drag (the particle is far smaller than lambda):
 * t_s = 3 m / (4 rho_g v_th A), A the projected area; a compact sphere of
 * radius a and density rho_s gives t_s = rho_s a / (rho_g v_th).
 * St = t_s Omega (t_L = 1 / Omega, the paper's section 4).
 * SI units throughout. */
#ifndef DUSTRIM_DISK_H
#define DUSTRIM_DISK_H

#include "err.h"

/* Physical constants (CODATA 2018; IAU 2012 au; IAU 2015 nominal solar GM). */
#define DISK_KB 1.380649e-23        /* J/K, Boltzmann constant */
#define DISK_MP 1.67262192369e-27   /* kg, proton mass */
#define DISK_AU 1.495978707e11      /* m, astronomical unit */
#define DISK_GM_SUN 1.3271244e20    /* m^3/s^2, G M_sun */

typedef struct {
    double r_au;          /* AU, heliocentric distance */
    double sigma_1au;     /* kg/m^2, gas surface density at 1 AU (MMSN: 17000 = 1700 g/cm^2) */
    double sigma_slope;   /* 1, p in Sigma ~ r^-p (MMSN: 1.5) */
    double temp_1au;      /* K, midplane temperature at 1 AU (MMSN: 280) */
    double temp_slope;    /* 1, q in T ~ r^-q (MMSN: 0.5) */
    double mu;            /* 1, mean molecular weight (2.34) */
    double sigma_mol;     /* m^2, molecular collision cross-section (2e-19 = 2e-15 cm^2) */
} disk_params;

typedef struct {
    double r;             /* m, heliocentric distance */
    double sigma;         /* kg/m^2, gas surface density */
    double temp;          /* K, temperature */
    double cs;            /* m/s, isothermal sound speed */
    double omega;         /* 1/s, Keplerian angular speed */
    double h;             /* m, gas scale height */
    double rho_g;         /* kg/m^3, midplane gas density */
    double v_th;          /* m/s, mean thermal speed sqrt(8/pi) c_s */
    double mfp;           /* m, mean free path */
    double nu_m;          /* m^2/s, molecular kinematic viscosity */
} disk_state;

/* Gas properties at p->r_au; ERR_INPUT for non-positive inputs. */
int disk_at(const disk_params *p, disk_state *d, err_t *e);

/* Epstein stopping time (s) of a particle of mass m (kg) and projected area
 * area (m^2); with area = pi R_sigma^2 for aggregates. */
double disk_stopping_time(const disk_state *d, double m, double area);

/* Stokes number t_s Omega of the same particle. */
double disk_stokes(const disk_state *d, double m, double area);

#endif
