#pragma once
// Compiled vector kernels for SUNDIALS serial vectors. Debian 12's SUNDIALS 6.4.1 library is built
// without optimisation: its serial vector kernels (loops of a few elements here) cost about three
// quarters of a trajectory's instructions (valgrind --tool=callgrind on `pararom bench
// trajectories`). These functions do the same arithmetic, compiled with the project's flags, and
// are installed in a serial vector's operation table; the vectors CVODE clones from it inherit
// them. The fused and vector-array operations are installed too (CVODE then takes one call where
// it would take a loop of single operations). Private to the dynamics module.

#include <nvector/nvector_serial.h>

namespace dynamics::cvode {

/// Replaces the operations of a serial vector (made by N_VNew_Serial) with the compiled kernels.
void install_fast_serial_ops(N_Vector v);

}  // namespace dynamics::cvode
