/* rotor.fmu's blade flapping (fmu_rotor_flap.c): the hub parameters' checks and the flap outputs. */
#ifndef FMU_ROTOR_FLAP_H
#define FMU_ROTOR_FLAP_H

#include "fmu_core.h"

/* the hub's flapping parameters within HubFlap's domain (physics/flapping.py); AR_EINPUT naming one */
int fmu_rotor_flap_parameters(FmuInstance *fi, char *err, size_t n_err);
/* the flap outputs at the current state and inputs, the air density rho (kg/m3) the loads use */
int fmu_rotor_flap_outputs(FmuInstance *fi, double rho, char *err, size_t n_err);
/* flapped_loads: (H_x, H_y, thrust N, torque N m, BET moment x, y N m) of the flapped blades, hub axes,
 * at rotor speed omega, induced velocity v_i, axial air speed V_c (m/s, up the shaft), density rho */
int fmu_rotor_flapped_loads(FmuInstance *fi, double omega, double v_i, double V_c, double rho, double loads[6],
                            char *err, size_t n_err);
#endif
