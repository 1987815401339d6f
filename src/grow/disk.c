/* disk: MMSN gas and Epstein drag (formulas in disk.h, physics.md §6). */
#include <math.h>

#include "disk.h"

int disk_at(const disk_params *p, disk_state *d, err_t *e)
{
    if (!(p->r_au > 0 && p->sigma_1au > 0 && p->temp_1au > 0 && p->mu > 0 && p->sigma_mol > 0))
        return err_set(e, ERR_INPUT, "disk: distance, surface density, temperature, molecular "
                                     "weight and cross-section must be positive");
    double x = p->r_au;
    d->r = x * DISK_AU;
    d->sigma = p->sigma_1au * pow(x, -p->sigma_slope);  /* Hayashi 1981 */
    d->temp = p->temp_1au * pow(x, -p->temp_slope);     /* Hayashi 1981 */
    double m_mol = p->mu * DISK_MP;
    d->cs = sqrt(DISK_KB * d->temp / m_mol);
    d->omega = sqrt(DISK_GM_SUN / (d->r * d->r * d->r));
    d->h = d->cs / d->omega;
    d->rho_g = d->sigma / (sqrt(2.0 * M_PI) * d->h);    /* Gaussian midplane density */
    d->v_th = sqrt(8.0 / M_PI) * d->cs;                 /* mean molecular speed */
    d->mfp = m_mol / (d->rho_g * p->sigma_mol);
    d->nu_m = 0.5 * d->v_th * d->mfp;                   /* paper sec. 4, Cuzzi et al. 1993 */
    return ERR_OK;
}

double disk_stopping_time(const disk_state *d, double m, double area)
{
    return 3.0 * m / (4.0 * d->rho_g * d->v_th * area);  /* Epstein: paper sec. 4 tau_i */
}

double disk_stokes(const disk_state *d, double m, double area)
{
    return disk_stopping_time(d, m, area) * d->omega;     /* St = tau / t_L, t_L = 1/Omega */
}
